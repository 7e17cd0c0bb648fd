# make bench-compare: rtdyn against Pinocchio on the same URDF files and states, in one process
# (tools/bench-compare/bench-compare.cpp; the robots through build/robots, mk/ctl.mk). A report, never a test: no thresholds, not in TEST_STEPS.
#
#   make bench-compare [BENCH_COMPARE_ROUNDS=20]
#
# prints per algorithm (rnea, gravity, crba, aba, fk) and robot (UR5, Panda with its fingers
# locked, xArm7) "ratio ALGO ROBOT VALUE" (rtdyn time / Pinocchio time, the URDF read at run time),
# "ratio-kernels ALGO ROBOT VALUE" (the same robot as a table generated with kernels), each side's
# ns per call, the largest relative difference of their results and their heap calls.
# The rtdyn side is the f64 build as `make` builds it ($(B)/librtd.a, $(B)/librtd-urdf.a, the
# URDF read at run time); Pinocchio (PyPI pin 4.1.0's headers, the venv of mk/urdf.mk) is built
# header-only with g++ -O3 -march=native -DNDEBUG against Eigen from PyPI cmeel-eigen (its own
# git-ignored venv, build/venv-bench) and the boost headers pin's venv already has (cmeel-boost,
# the version pin was built with). Pinocchio's URDF reader is compiled code: tools/bench-compare/
# pin-export.py runs it in pin's venv and writes the model's numbers for the C++ side to rebuild.
# The Pinocchio object takes minutes to compile once (the time is printed and kept in
# build/bench-compare/build-time); it is cached like any target.

BC_DIR := build/bench-compare
BC_VENV := build/venv-bench
BC_VENV_OK := $(BC_VENV)/.installed
BC_PIP_PKGS := cmeel-eigen==3.4.1
BC_EIGEN_INC = $(BC_VENV)/lib/python$(URDF_PYVER)/site-packages/cmeel.prefix/include/eigen3
BC_PIN_INC = $(URDF_VENV)/lib/python$(URDF_PYVER)/site-packages/cmeel.prefix/include
BC_CXX ?= g++
# Pinocchio's own compile definitions (its CMake targets' INTERFACE_COMPILE_DEFINITIONS), without
# PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION: header-only, nothing linked from the wheel.
BC_CXXFLAGS = -std=c++17 -O3 -march=native -DNDEBUG -Wall -Wextra \
  -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
  -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -isystem $(BC_EIGEN_INC) -isystem $(BC_PIN_INC) -Itools/bench-compare
BC_PIN_OBJ := $(BC_DIR)/bench-compare.o
BC_RTD_OBJ := $(B)/bench-compare/rtd-side.o
BC_BIN := $(B)/bench-compare/bench-compare
BENCH_COMPARE_ROUNDS ?= 20

# NAME:URDF (under example-robot-data's robots):TIP:LOCKS ("-" for none)
BC_ROBOTS := ur5:ur_description/urdf/ur5_robot.urdf:tool0:- \
  panda:panda_description/urdf/panda.urdf:panda_hand:panda_finger_joint1,panda_finger_joint2 \
  xarm7:xarm_description/urdf/xarm7.urdf:-:-
bc_field = $(word $(2),$(subst :, ,$(1)))
BC_MODELS := $(foreach r,$(BC_ROBOTS),$(BC_DIR)/$(call bc_field,$(r),1).pinmodel)
BC_URDFS := $(foreach r,$(BC_ROBOTS),build/robots/$(call bc_field,$(r),2))
BC_KERNEL_OBJS := $(foreach r,$(BC_ROBOTS),$(B)/bench-compare/rtd_model_bc_$(call bc_field,$(r),1).o)

.PHONY: bench-compare
$(BC_VENV_OK): | deps
	$(call venv_recipe,$(BC_VENV),$(BC_PIP_PKGS))
$(BC_URDFS): | build/robots

$(BC_PIN_OBJ): tools/bench-compare/bench-compare.cpp tools/bench-compare/rtd-side.h | $(BC_VENV_OK) $(URDF_VENV_OK)
	@mkdir -p $(@D)
	@echo '  CXX     $< (Pinocchio header-only: minutes, once)'
	$(Q)t0=$$(date +%s); $(BC_CXX) $(BC_CXXFLAGS) -c $< -o $@.tmp && mv -f $@.tmp $@ && \
	  echo "$$(( $$(date +%s) - t0 )) s to compile the Pinocchio side ($(BC_CXX) $$(date -u +%F))" > $(BC_DIR)/build-time && \
	  echo "  bench-compare: $$(cat $(BC_DIR)/build-time)"
$(BC_RTD_OBJ): tools/bench-compare/rtd-side.c tools/bench-compare/rtd-side.h
	$(call compile,$(APP_CFLAGS) "-DRTDB_COMPILED=$(foreach r,$(BC_ROBOTS),X($(call bc_field,$(r),1)))")
-include $(BC_RTD_OBJ:.o=.d)
$(BC_BIN): $(BC_PIN_OBJ) $(BC_RTD_OBJ) $(BC_KERNEL_OBJS) $(URDF_LIB) $(LIB)
	@echo '  LD      $@'
	$(Q)$(BC_CXX) $^ -o $@ $(URDF_LDLIBS) $(LDLIBS)

# Each robot once more as a table generated with kernels (rtd/kernels.h), from the same file with
# the same tip and locks: rtd_model_bc_NAME, the "ratio-kernels" lines.
define bc_kernel_rule
$(BC_DIR)/kernels/rtd_model_bc_$(call bc_field,$(1),1).c: build/robots/$(call bc_field,$(1),2) $(URDF2C) mk/bench-compare.mk
	@mkdir -p $$(@D)
	@echo '  URDF2C  $$< -> $$@ (kernels)'
	$(Q)$$(URDF2C) $$< --name bc_$(call bc_field,$(1),1) --kernels -o $$@ $(if $(filter-out -,$(call bc_field,$(1),3)),--tip $(call bc_field,$(1),3)) $(if $(filter-out -,$(call bc_field,$(1),4)),--lock $(call bc_field,$(1),4))
$(B)/bench-compare/rtd_model_bc_$(call bc_field,$(1),1).o: $(BC_DIR)/kernels/rtd_model_bc_$(call bc_field,$(1),1).c
	$$(call compile,$$(KERNEL_CFLAGS),kernels)
endef
$(foreach r,$(BC_ROBOTS),$(eval $(call bc_kernel_rule,$(r))))
-include $(BC_KERNEL_OBJS:.o=.d)

# Pinocchio's model of each file (its URDF reader, its buildReducedModel for the locks).
define bc_model_rule
$(BC_DIR)/$(call bc_field,$(1),1).pinmodel: build/robots/$(call bc_field,$(1),2) tools/bench-compare/pin-export.py mk/bench-compare.mk | $(URDF_VENV_OK)
	@mkdir -p $$(@D)
	@echo '  PINEXP  $$@'
	$(Q)$$(URDF_VENV_PY) tools/bench-compare/pin-export.py $$< $$@ $(if $(filter-out -,$(call bc_field,$(1),4)),--lock $(call bc_field,$(1),4))
endef
$(foreach r,$(BC_ROBOTS),$(eval $(call bc_model_rule,$(r))))

ifeq ($(SCALAR)$(SAN),f640)
bench-compare: $(BC_BIN) $(BC_MODELS) | build/robots ## rtdyn against Pinocchio, same files and states (a report)
	@uname -srm; grep -m1 'model name' /proc/cpuinfo || true; echo "load: $$(cat /proc/loadavg)"
	@echo "rtdyn: $(CC) $$($(CC) --version | head -n 1 | sed 's/^[^ ]* //'), $(APP_CFLAGS) (rtd-side.c), librtd.a as make builds it"
	@echo "pinocchio: $(BC_CXX) $$($(BC_CXX) --version | head -n 1 | sed 's/^[^ ]* //'), -O3 -march=native -DNDEBUG; $$(cat $(BC_DIR)/build-time 2>/dev/null)"
	$(Q)$(BC_BIN) --rounds $(BENCH_COMPARE_ROUNDS) $(foreach r,$(BC_ROBOTS),$(call bc_field,$(r),1) \
	  build/robots/$(call bc_field,$(r),2) $(call bc_field,$(r),3) $(call bc_field,$(r),4) $(BC_DIR)/$(call bc_field,$(r),1).pinmodel)
else
bench-compare: ## rtdyn against Pinocchio, same files and states (a report)
	$(Q)$(MAKE) --no-print-directory SCALAR=f64 SAN=0 QFRAC=16 bench-compare
endif
