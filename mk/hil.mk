# Closed-loop tests over vcan (issue: simulator): rtd-ctl drives rtd-sim's UR5 through two real
# SocketCAN buses, in a network namespace where the kernel has vcan, else in tools/vcan-run's
# QEMU guest. Verdicts come from the simulator's frame log and state trace.
#
#   make test-hil    build both programs and the test, run it (one step of `make test`)

HIL_SRC := $(wildcard tests/hil/*.c)
HIL_OBJ := $(HIL_SRC:%.c=$(B)/obj/%.o)
HIL_BIN := $(B)/tests/hil/test_hil
HIL_SUPPORT_OBJ := $(patsubst %.c,$(B)/obj/%.o,$(wildcard tests/support/*.c))

$(B)/obj/tests/hil/%.o: tests/hil/%.c | deps
	$(call compile,$(APP_CFLAGS) -Itests/support)
-include $(HIL_OBJ:.o=.d)

$(HIL_BIN): $(HIL_OBJ) $(HIL_SUPPORT_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	@echo '  LD      $@'
	$(Q)$(CC) $(SAN_FLAGS) $^ -o $@ -lcmocka $(LDLIBS)

.PHONY: test-hil
TEST_STEPS += test-hil
test-hil: $(HIL_BIN) $(SIM_BIN) $(CTL_BIN) $(CTL_FI_BIN) $(LCM_SEND) | deps ## the closed-loop tests: rtd-ctl drives rtd-sim over vcan
	@RTD_BIN=$(B) tools/vcan-run $(HIL_BIN)
