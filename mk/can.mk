# CAN: the SocketCAN transport (src/linux/can.c, rtd/linux/can.h) on top of the core's MIT codec
# (src/core/mit.c, tested by tests/test_mit.c with the unit tests), its seam tests on the host
# (tests/can/), the tests on real vcan (tests/vcan/, run by tools/vcan-run: in a network
# namespace where the kernel has vcan, otherwise in a QEMU guest), and the DBC (tools/rtd-dbc)
# checked by Python's cantools against a candump log of the vcan run.
#
#   make test-can    all of it (one step of `make test`)
#   make dbc         build/can/mit-example.dbc, the DBC of an example joint table
#   make bench-can   what a system call, a frame pair and a control period's exchange cost on
#                    vcan, and the system calls per period (tools/bench-can; a report, no
#                    thresholds): through tools/vcan-run, so RTD_VCAN_MODE=uml|vm|direct picks
#                    where; RTD_BENCH_STRACE=1 adds a run under strace -c -f

CAN_OBJ := $(B)/obj/src/linux/can.o
CAN_TEST_BIN := $(patsubst tests/can/%.c,$(B)/tests/can/%,$(wildcard tests/can/test_*.c))
VCAN_TEST_BIN := $(patsubst tests/vcan/%.c,$(B)/tests/vcan/%,$(wildcard tests/vcan/test_*.c))
CAN_VENV := build/venv-can
# (mk/unit.mk is read after this file: its SUPPORT_OBJ is not set yet)
CAN_SUPPORT_OBJ := $(patsubst %.c,$(B)/obj/%.o,$(wildcard tests/support/*.c))
CANTOOLS_VERSION := 45.1.0
CAN_EXAMPLE_JOINTS := --joint 1:AK80_9:0:8 --joint 2:AK80_9:0:8 --joint 3:AK80_9:0:8

ALL_TARGETS += $(CAN_LIB)

$(CAN_OBJ): src/linux/can.c
	$(call compile,$(APP_CFLAGS) -Wconversion)

$(CAN_LIB): $(CAN_OBJ)
	$(archive)

-include $(CAN_OBJ:.o=.d)

# Test programs in subfolders link the transport too (the stem is shorter than unit.mk's, so
# these rules win for tests/can/ and tests/vcan/).
$(B)/tests/can/%: $(B)/obj/tests/can/%.o $(CAN_SUPPORT_OBJ) $(CAN_LIB) $(LIB)
	@mkdir -p $(dir $@)
	@echo '  LD      $@'
	$(Q)$(CC) $(SAN_FLAGS) $^ -o $@ -lcmocka $(LDLIBS)
$(B)/tests/vcan/%: $(B)/obj/tests/vcan/%.o $(CAN_SUPPORT_OBJ) $(CAN_LIB) $(LIB)
	@mkdir -p $(dir $@)
	@echo '  LD      $@'
	$(Q)$(CC) $(SAN_FLAGS) $^ -o $@ -lcmocka $(LDLIBS)

-include $(patsubst $(B)/tests/%,$(B)/obj/tests/%.d,$(CAN_TEST_BIN) $(VCAN_TEST_BIN))

$(CAN_VENV)/.ok: | deps
	$(call venv_recipe,$(CAN_VENV),cantools==$(CANTOOLS_VERSION))

build/can/mit-example.dbc: tools/rtd-dbc include/rtd/mit.h
	@mkdir -p $(dir $@)
	$(PYTHON) tools/rtd-dbc $(CAN_EXAMPLE_JOINTS) -o $@

.PHONY: dbc test-can bench-can
dbc: build/can/mit-example.dbc ## the DBC of an example joint table (build/can/mit-example.dbc)

CAN_BENCH := $(B)/bench/bench-can
$(CAN_BENCH): tools/bench-can/bench-can.c $(CTL_HOST_LIB) $(CAN_LIB) $(LIB)
	@mkdir -p $(dir $@)
	@echo '  LD      $@'
	$(Q)$(CC) $(APP_CFLAGS) $< $(CTL_HOST_LIB) $(CAN_LIB) $(LIB) -o $@ $(LDLIBS)

bench-can: $(CAN_BENCH) ## system calls and frame costs on vcan (a report)
	@$(if $(filter 1,$(RTD_BENCH_STRACE)),tools/ensure-deps strace)
	@tools/vcan-run --exec tools/bench-can/inside.sh $(CAN_BENCH) $(BENCH_CAN_ARGS)

# The steps of test-can, each a step of make test: the host seam tests, plain and under the
# sanitizers; the vcan tests, plain and sanitized in one run of tools/vcan-run (a network
# namespace, or a VM); the DBC checks of that run's candump log. Each writes its counts into
# build/test-results/.
CAN_SAN_BIN = $(CAN_TEST_BIN:build/$(VARIANT)/%=build/$(VARIANT)-san/%)
VCAN_SAN_BIN = $(VCAN_TEST_BIN:build/$(VARIANT)/%=build/$(VARIANT)-san/%)
.PHONY: test-can-seam test-can-seam-san test-vcan test-can-dbc
test-can-seam: $(CAN_TEST_BIN) ## the SocketCAN transport's seam tests on the host
	@tools/run-tests can $(CAN_TEST_BIN)
test-can-seam-san: ## the same under ASan and UBSan
	@$(SUBMAKE) SAN=1 $(CAN_SAN_BIN)
	@tools/run-tests can-san $(CAN_SAN_BIN)
test-vcan: $(VCAN_TEST_BIN) | deps ## the SocketCAN transport on real vcan (plain and sanitized)
	@rm -f build/vcan/candump.log build/vcan/expected.jsonl
	@$(SUBMAKE) SAN=1 $(VCAN_SAN_BIN)
	@tools/vcan-run $(VCAN_TEST_BIN) $(VCAN_SAN_BIN)
test-can-dbc: test-vcan $(CAN_VENV)/.ok build/can/mit-example.dbc ## the DBC against the vcan run's candump log (cantools)
	@$(CAN_VENV)/bin/python tools/check-dbc-log --example build/can/mit-example.dbc \
	    --results build/test-results/can-dbc build/vcan/expected.jsonl build/vcan/candump.log
test-can: test-can-seam test-can-seam-san test-vcan test-can-dbc ## all of CAN's tests

TEST_STEPS += test-can-seam test-can-seam-san test-vcan test-can-dbc
