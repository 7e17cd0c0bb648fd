# The host simulator (sim/): plant, drive emulation, fault injection; hosted C.
SIM_SRC := $(wildcard sim/*.c)
SIM_LIB_SRC := $(filter-out sim/main.c,$(SIM_SRC))
SIM_OBJ := $(SIM_LIB_SRC:%.c=$(B)/obj/%.o)
SIM_LIB := $(B)/libsim.a

$(B)/obj/sim/%.o: sim/%.c
	@mkdir -p $(dir $@)
	@echo '  CC      $<'
	$(Q)$(CC) $(APP_CFLAGS) -I. -MMD -MP -c $< -o $@

$(SIM_LIB): $(SIM_OBJ)
	@rm -f $@
	@echo '  AR      $@'
	$(Q)ar rcs $@ $^

-include $(SIM_OBJ:.o=.d)

# Unit tests of the simulator link it.
$(patsubst tests/%.c,$(B)/tests/%,$(wildcard tests/test_sim_*.c)): $(SIM_LIB)
