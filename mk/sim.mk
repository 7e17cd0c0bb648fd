# The host simulator (sim/): plant, drive emulation, fault injection; hosted C.
SIM_SRC := $(wildcard sim/*.c)
SIM_LIB_SRC := $(filter-out sim/main.c sim/sim_config.c,$(SIM_SRC))
SIM_OBJ := $(SIM_LIB_SRC:%.c=$(B)/obj/%.o)

$(B)/obj/sim/%.o: sim/%.c
	$(call compile,$(APP_CFLAGS) -I.)

$(SIM_LIB): $(SIM_OBJ)
	$(archive)

-include $(SIM_SRC:%.c=$(B)/obj/%.d) # the program's two objects too

# Unit tests of the simulator link it.
$(patsubst tests/%.c,$(B)/tests/%,$(wildcard tests/test_sim_*.c)): $(SIM_LIB)

# The program: the simulator behind SocketCAN, configured by the controller's own file (its
# parser and its table of linked models come from mk/ctl.mk).
SIM_BIN := $(B)/rtd-sim
$(SIM_BIN): | build/robots # mk/ctl.mk: the shipped configurations' URDF files
ALL_TARGETS += $(SIM_BIN)
$(SIM_BIN): $(B)/obj/sim/main.o $(B)/obj/sim/sim_config.o $(SIM_LIB) $(B)/ctl/models.o $(CTL_MODEL_OBJS) $(CTL_HOST_LIB) $(CTL_URDF_LIB) $(CAN_LIB) $(LIB)
	@echo '  LD      $@'
	$(Q)$(CC) $(SAN_FLAGS) $^ -o $@ $(CTL_URDF_LDLIBS) $(LDLIBS)

.PHONY: rtd-sim
rtd-sim: $(SIM_BIN) ## the simulator behind SocketCAN alone
