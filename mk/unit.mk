# Unit tests of the core: one cmocka executable per tests/test_*.c, built and run per variant.
# Shared test helpers (tests/support/*.c) link into every test.

# tests/test_q16*.c test the fixed-point scalar itself and build only for SCALAR=q16; the q16
# build runs them and every other test that opts in with the line "rtd-test: q16" (its
# tolerances written with TOLQ).
ifeq ($(SCALAR),q16)
UNIT_SRC := $(sort $(wildcard tests/test_q16*.c) $(shell grep -l 'rtd-test: q16' tests/test_*.c))
else
UNIT_SRC := $(filter-out tests/test_q16%.c,$(wildcard tests/test_*.c))
endif
UNIT_BIN := $(UNIT_SRC:tests/%.c=$(B)/tests/%)
SUPPORT_SRC := $(wildcard tests/support/*.c)
SUPPORT_OBJ := $(SUPPORT_SRC:%.c=$(B)/obj/%.o)
TEST_CFLAGS := $(APP_CFLAGS) -Itests/support -I.

$(B)/obj/tests/%.o: tests/%.c
	@mkdir -p $(dir $@)
	@echo '  CC      $<'
	$(Q)$(CC) $(TEST_CFLAGS) -MMD -MP -c $< -o $@

$(B)/tests/%: $(B)/obj/tests/%.o $(SUPPORT_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	@echo '  LD      $@'
	$(Q)$(CC) $(SAN_FLAGS) $(filter-out $(LIB),$^) $(LIB) -o $@ -lcmocka $(LDLIBS)

-include $(UNIT_SRC:tests/%.c=$(B)/obj/tests/%.d) $(SUPPORT_OBJ:.o=.d)

.PHONY: test-unit
test-unit: $(UNIT_BIN)
	@tools/run-tests $(VARIANT) $(UNIT_BIN)
