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

$(B)/obj/tests/%.o: tests/%.c | deps
	$(call compile,$(TEST_CFLAGS))

$(B)/tests/%: $(B)/obj/tests/%.o $(SUPPORT_OBJ) $(LIB)
	@mkdir -p $(dir $@)
	@echo '  LD      $@'
	$(Q)$(CC) $(SAN_FLAGS) $(filter-out $(LIB),$^) $(LIB) -o $@ -lcmocka $(LDLIBS)

-include $(UNIT_SRC:tests/%.c=$(B)/obj/tests/%.d) $(SUPPORT_OBJ:.o=.d)

.PHONY: test-unit
test-unit: $(UNIT_BIN) ## the unit tests of this variant (SCALAR=, SAN=)
	@tools/run-tests $(VARIANT) $(UNIT_BIN)

# tests/test_kernels.c: tables generated with kernels (rtd-urdf2c --kernels) from files of the
# URDF corpus and xArm7's (example-robot-data: joint frames turned 1.5708 about x, not a signed
# permutation), and UR5's (mk/urdf.mk), against the general code on copies of them.
KT_DIR := build/kernels-test
KT_URDFS := feature_tree feature_axes feature_prismatic xarm7
KT_OPTS_xarm7 :=
KT_OPTS_feature_tree := --tip left_hand --armature torso=0.1,a_right_elbow=0.02
KT_OPTS_feature_axes := --armature j2=0.05
KT_OPTS_feature_prismatic := --tip link3
KT_OBJS := $(KT_URDFS:%=$(B)/obj/$(KT_DIR)/rtd_model_k_%.o)
KT_SOURCE = $(if $(filter xarm7,$(1)),build/robots/xarm_description/urdf/xarm7.urdf,tests/urdf/$(1).urdf)
define kt_rule
$(KT_DIR)/rtd_model_k_$(1).c: $(call KT_SOURCE,$(1)) $(URDF2C) mk/unit.mk | $(if $(filter xarm7,$(1)),build/robots)
	@mkdir -p $$(@D)
	@echo '  URDF2C  $$< -> $$@ (kernels)'
	$(Q)$(URDF2C) $$< --name k_$(1) --kernels $(KT_OPTS_$(1)) -o $$@
endef
$(foreach u,$(KT_URDFS),$(eval $(call kt_rule,$(u))))
$(KT_DIR)/rtd_model_k_%.h: $(KT_DIR)/rtd_model_k_%.c
	@test -f $@
$(B)/obj/$(KT_DIR)/%.o: $(KT_DIR)/%.c
	$(call compile,$(KERNEL_CFLAGS) $(SAN_FLAGS),kernels)
-include $(KT_OBJS:.o=.d)
$(B)/obj/tests/test_kernels.o: TEST_CFLAGS += -I$(KT_DIR) -Ibuild/models/ur5
$(B)/obj/tests/test_kernels.o: $(KT_URDFS:%=$(KT_DIR)/rtd_model_k_%.h) build/models/ur5/rtd_model_ur5.h
$(B)/tests/test_kernels: $(KT_OBJS) build/models/ur5/$(VARIANT)/rtd_model_ur5.o
