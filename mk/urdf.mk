# URDF models: the URDF reader (src/urdf/urdf.c, rtd/urdf.h, the one implementation of URDF
# semantics; src/urdf/quant.c, rtd/quant.h, the quantisation rule it applies when asked), the
# generator build/f64/rtd-urdf2c (tools/urdf2c/rtd-urdf2c.c on that reader), `make model`, rtd-dyn
# (a run-time loader: $(B)/rtd-dyn --urdf FILE; and one evaluator per generated model), and the
# reference tests against Pinocchio.
#
# The reader is hosted C (stdio, malloc, expat): it goes into $(B)/librtd-urdf.a, which only
# Linux programs link; the core library $(B)/librtd.a stays free of heap and OS. The generator
# always runs on the host in double, whatever SCALAR is being built. In SCALAR=q16 builds each
# model is also checked for what quantisation to Q(32-QFRAC).QFRAC loses (--q-frac $(QFRAC)).
#
#   make model URDF=path [NAME=name] [TIP=link] [LOCK=joint[=value],...] [KERNELS=1] [URDF2C_FLAGS=...]
#   make test-urdf    the reference tests (a step of make test)
#
# KERNELS=1: the table carries the core's dynamics compiled for it (rtd-urdf2c --kernels,
# rtd/kernels.h), two to four times faster than the general code on the same table.
#
# generates build/models/NAME/rtd_model_NAME.c and .h (NAME defaults to the file's base name,
# made a C identifier) and builds build/models/NAME/rtd-dyn (other variants:
# build/models/NAME/VARIANT/rtd-dyn; SCALAR=struct only syntax-checks the table).
#
# Linking a generated model into another program (the bench does): compile
# build/models/NAME/rtd_model_NAME.c with the program, add -Ibuild/models/NAME, include
# "rtd_model_NAME.h", and use the const rtd_model_t rtd_model_NAME (validate it once with
# rtd_model_check). Several models link into one program: each has its own symbol.
#
# The reference tests (test-urdf, part of `make test`) install PyPI's pin (Pinocchio) and
# example-robot-data in a git-ignored venv under build/ (once; the stamp file caches it), build
# rtd-dyn for example-robot-data's UR5 and double pendulum, and run tests/urdf/run_tests.py:
# Pinocchio comparisons, the URDF corpus tests/urdf/*.urdf, rejections, rtd-dyn's input handling.

URDF2C := build/f64/rtd-urdf2c
URDF_SRC := src/urdf/urdf.c src/urdf/quant.c
# The generator reads its command line by the programs' shared reader (src/linux/opts.c), compiled in
# with the rest (it is built in f64 whatever the variant; the variant's librtd-ctl.a is not).
URDF2C_SRC := tools/urdf2c/rtd-urdf2c.c $(URDF_SRC) src/core/model.c src/linux/opts.c
URDF_HDRS := include/rtd/urdf.h include/rtd/quant.h include/rtd/model.h include/rtd/real.h include/rtd/q16.h include/rtd/vec.h include/rtd/err.h
URDF2C_HDRS := $(URDF_HDRS) include/rtd/linux/opts.h
# The reader computes in double in a fixed order (the tables must not depend on the compiler).
URDF_CFLAGS := -ffp-contract=off
URDF_LDLIBS := -lexpat
RTD_DYN := $(B)/rtd-dyn

$(URDF2C): $(URDF2C_SRC) $(URDF2C_HDRS) | deps
	@mkdir -p $(@D)
	@echo '  LD      $@'
	$(Q)$(CC) -std=gnu11 -O2 -g -Wall -Wextra -Werror -Wshadow -DRTD_SCALAR_F64=1 -Iinclude $(URDF_CFLAGS) \
	  $(URDF2C_SRC) -o $@.tmp$$$$ $(URDF_LDLIBS) -lm && mv -f $@.tmp$$$$ $@

URDF_OBJ := $(URDF_SRC:%.c=$(B)/obj/%.o)
$(URDF_OBJ): $(B)/obj/%.o: %.c | deps
	$(call compile,$(APP_CFLAGS) $(URDF_CFLAGS))
-include $(URDF_OBJ:.o=.d)
$(URDF_LIB): $(URDF_OBJ)
	$(archive)
# rtd-dyn reads its command line by the shared reader (src/linux/opts.c, in $(CTL_HOST_LIB): mk/ctl.mk).
$(RTD_DYN): src/app/rtd-dyn.c $(URDF_LIB) $(CTL_HOST_LIB) $(LIB)
	@echo '  LD      $@'
	$(Q)$(CC) $(APP_CFLAGS) -DRTD_DYN_URDF $< $(URDF_LIB) $(CTL_HOST_LIB) $(LIB) -o $@ $(URDF_LDLIBS) $(LDLIBS)
ifneq ($(SCALAR),struct)
ALL_TARGETS += $(URDF2C) $(URDF_LIB) $(RTD_DYN)
endif
# The reader's unit test (tests/test_urdf.c, part of test-unit) links it.
$(B)/tests/test_urdf: $(URDF_LIB)
$(B)/tests/test_urdf: LDLIBS += $(URDF_LDLIBS)
# Under SAN=1 (f64) the generator is built once more with the sanitizers, for the mutation test.
URDF2C_SAN := $(if $(and $(filter 1,$(SAN)),$(filter f64,$(SCALAR))),$(B)/rtd-urdf2c)
ifneq ($(URDF2C_SAN),)
$(URDF2C_SAN): $(URDF2C_SRC) $(URDF2C_HDRS) | deps
	@mkdir -p $(@D)
	@echo '  LD      $@'
	$(Q)$(CC) -std=gnu11 -O1 -g -Wall -Wextra -Werror -Wshadow -DRTD_SCALAR_F64=1 -Iinclude $(URDF_CFLAGS) $(SAN_FLAGS) \
	  $(URDF2C_SRC) -o $@ $(URDF_LDLIBS) -lm
endif
URDF_VENV := build/venv-pin
URDF_VENV_OK := $(URDF_VENV)/.installed
URDF_VENV_PY := $(URDF_VENV)/bin/python
URDF_PIP_PKGS := pin==4.1.0 example-robot-data==6.0.0
URDF_PYVER := $(shell $(PYTHON) -c 'import sys; print("%d.%d" % sys.version_info[:2])')
ERD_ROBOTS := $(URDF_VENV)/lib/python$(URDF_PYVER)/site-packages/cmeel.prefix/share/example-robot-data/robots
UR5_URDF := $(ERD_ROBOTS)/ur_description/urdf/ur5_robot.urdf
DP_URDF := $(ERD_ROBOTS)/double_pendulum_description/urdf/double_pendulum.urdf
# The tip of each: UR5's tool flange. The pendulum's exporter wrote 0 for every limit: they are
# stored as unknown (with a warning each).
# UR5's table carries kernels (rtd/kernels.h: the core's dynamics compiled for it), the
# pendulum's is a plain table: the reference tests and the programs run both kinds.
UR5_OPTS := --tip tool0 --kernels
DP_OPTS := --tip link2

$(URDF_VENV_OK): | deps
	$(call venv_recipe,$(URDF_VENV),$(URDF_PIP_PKGS))
$(UR5_URDF) $(DP_URDF): | $(URDF_VENV_OK)

# The evaluator of model $(1) in this variant (the struct variant: a syntax-check stamp).
urdf_dyn = build/models/$(1)/$(if $(filter f64,$(VARIANT)),,$(VARIANT)/)$(if $(filter struct,$(SCALAR)),.syntax-ok,rtd-dyn)
# A table with kernels includes src/core/dynamics.c: the flags of the core's dynamics.o (KERNEL_CFLAGS).
URDF_MODEL_CFLAGS = $(KERNEL_CFLAGS) $(SAN_FLAGS)

# $(1) model name, $(2) URDF path, $(3) the name of a variable holding the generator's options.
define urdf_model_rules
build/models/$(1)/options: urdf-force
	@mkdir -p $$(@D)
	@echo '$(2) $$($(3))' | cmp -s - $$@ || echo '$(2) $$($(3))' > $$@
build/models/$(1)/rtd_model_$(1).c: $(2) $(URDF2C) build/models/$(1)/options
	@echo '  URDF2C  $(2) -> $$@'
	$(Q)$(URDF2C) $(2) --name $(1) -o $$@ $$($(3))
build/models/$(1)/rtd_model_$(1).h: build/models/$(1)/rtd_model_$(1).c
	@test -f $$@
# q16: what quantisation loses (the table is the same; the check writes a copy it then ignores).
build/models/$(1)/$(VARIANT)/quantcheck.ok: $(2) $(URDF2C) build/models/$(1)/options
	@mkdir -p $$(@D)
	@echo '  QCHECK  $(2) (--q-frac $(QFRAC))'
	$(Q)$(URDF2C) $(2) --name $(1) -o $$(@D)/quantcheck/rtd_model_$(1).c $$($(3)) --q-frac $(QFRAC)
	@touch $$@
build/models/$(1)/$(VARIANT)/rtd_model_$(1).o: build/models/$(1)/rtd_model_$(1).c build/models/$(1)/rtd_model_$(1).h \
  $(if $(filter q16,$(SCALAR)),build/models/$(1)/$(VARIANT)/quantcheck.ok)
	$$(call compile,$(URDF_MODEL_CFLAGS))
-include build/models/$(1)/$(VARIANT)/rtd_model_$(1).d
ifeq ($(SCALAR),struct)
$(call urdf_dyn,$(1)): build/models/$(1)/rtd_model_$(1).c build/models/$(1)/rtd_model_$(1).h
	@mkdir -p $$(@D)
	$(Q)$(CC) $(URDF_MODEL_CFLAGS) -fsyntax-only $$<
	@touch $$@
else
$(call urdf_dyn,$(1)): src/app/rtd-dyn.c build/models/$(1)/$(VARIANT)/rtd_model_$(1).o $(CTL_HOST_LIB) $(LIB)
	@mkdir -p $$(@D)
	@echo '  LD      $$@'
	$(Q)$(CC) $(APP_CFLAGS) -Ibuild/models/$(1) '-DRTD_MODEL_HEADER="rtd_model_$(1).h"' \
	  -DRTD_MODEL_SYM=rtd_model_$(1) $$< build/models/$(1)/$(VARIANT)/rtd_model_$(1).o $(CTL_HOST_LIB) $(LIB) -o $$@ $(LDLIBS)
endif
endef

.PHONY: model urdf-force test-urdf
urdf-force:

# URDF= also names the file of `make compare` (mk/compare.mk), which needs no C name for it.
ifneq ($(URDF),)
ifeq ($(wildcard $(URDF)),)
$(error URDF=$(URDF): no such file)
endif
endif
ifneq ($(and $(URDF),$(filter model,$(MAKECMDGOALS))),)
NAME ?= $(subst -,_,$(subst .,_,$(basename $(notdir $(URDF)))))
ifeq ($(shell echo '$(NAME)' | grep -E '^[A-Za-z_][A-Za-z0-9_]*$$'),)
$(error NAME='$(NAME)' must be a C identifier (letters, digits, _))
endif
MODEL_OPTS := $(if $(TIP),--tip $(TIP)) $(if $(LOCK),--lock $(LOCK)) $(if $(filter 1,$(KERNELS)),--kernels) $(URDF2C_FLAGS)
$(eval $(call urdf_model_rules,$(NAME),$(URDF),MODEL_OPTS))
model: $(call urdf_dyn,$(NAME)) ## a table and its rtd-dyn from URDF=FILE [NAME= TIP= LOCK= KERNELS=1]
	@echo "model: $(call urdf_dyn,$(NAME)) (symbol rtd_model_$(NAME) in build/models/$(NAME)/rtd_model_$(NAME).c)"
else
model: ## a table and its rtd-dyn from URDF=FILE [NAME= TIP= LOCK= KERNELS=1]
	@echo "usage: make model URDF=path [NAME=name] [TIP=link] [LOCK=joint[=value],...] [KERNELS=1] [URDF2C_FLAGS=...]" >&2
	@exit 2
endif

# The two reference robots (skipped when `make model` builds one of the same name).
ifneq ($(NAME),ur5)
$(eval $(call urdf_model_rules,ur5,$(UR5_URDF),UR5_OPTS))
endif
ifneq ($(NAME),double_pendulum)
$(eval $(call urdf_model_rules,double_pendulum,$(DP_URDF),DP_OPTS))
endif

TEST_STEPS += test-urdf
test-urdf: $(URDF_VENV_OK) $(LIB) $(URDF2C) $(URDF2C_SAN) $(RTD_DYN) $(call urdf_dyn,ur5) $(call urdf_dyn,double_pendulum)
	$(Q)$(URDF_VENV_PY) tests/urdf/run_tests.py --make '$(MAKE)' --robots $(ERD_ROBOTS) \
	  --variant-suffix='$(patsubst $(SCALAR)%,%,$(VARIANT))' --cc '$(CC)' --cflags='$(SAN_FLAGS)' --lib $(LIB) \
	  --urdf2c $(URDF2C) $(if $(URDF2C_SAN),--urdf2c-san $(URDF2C_SAN)) --dyn-urdf $(RTD_DYN) \
	  --results build/test-results/urdf

# make bench: the bench harness (mk/bench.mk, tools/bench/bench.c) runs on both reference robots.
URDF_BENCH_MODELS := ur5:rtd_model_ur5:rtd_model_ur5.h:build/models/ur5/rtd_model_ur5.c \
  double_pendulum:rtd_model_double_pendulum:rtd_model_double_pendulum.h:build/models/double_pendulum/rtd_model_double_pendulum.c
BENCH_EXTRA_CFLAGS_ur5 := -Ibuild/models/ur5 -Isrc/core
BENCH_EXTRA_CFLAGS_double_pendulum := -Ibuild/models/double_pendulum
ifneq ($(wildcard tools/bench/bench.c),)
BENCH_MODELS += $(URDF_BENCH_MODELS)
# mk/bench.mk is read before this file and has made its rules already: make ours the same way.
$(foreach m,$(URDF_BENCH_MODELS),$(eval $(call bench_rule,$(m))))
$(foreach m,$(URDF_BENCH_MODELS),$(eval $(call opcount_rule,$(m))))
bench: $(foreach m,$(URDF_BENCH_MODELS),$(B)/bench/bench-$(call bench_field,$(m),1))
bench opcount: $(foreach m,$(URDF_BENCH_MODELS),$(B)/bench/opcount-$(call bench_field,$(m),1))
endif
