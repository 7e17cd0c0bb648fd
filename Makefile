# rtdyn - one non-recursive Makefile; module fragments live in mk/*.mk.
#
#   make                  build the core library and programs (build/<variant>/)
#   make test             build and run every test (installs what it lacks)
#   make SCALAR=f32       the same sources with float (f64 default; struct for the operator check)
#   make CC=clang         the same with clang
#   make test SAN=1       the tests under AddressSanitizer and UndefinedBehaviorSanitizer
#   make bench            ns per call of each algorithm (a report, no thresholds)
#   make stack            worst stack bytes per core function (from -fstack-usage), workspace bytes
#   make V=1 ...          show every command
#   make SCALAR=q16       fixed point Q16.16; QFRAC=20 for Q12.20 (into build/q16-f20/)
#   make accuracy         f32 and fixed-point torque errors against f64 (a report)
#   make mcu              Cortex-M4F and Cortex-M0 builds: sizes, stack, instruction counts
#
# Variants build into separate folders, so f64, f32, clang and sanitizer builds never mix.

SCALAR ?= f64
SAN ?= 0
CC := $(if $(filter default,$(origin CC)),gcc,$(CC))
PYTHON ?= python3
Q := $(if $(V),,@)

ifeq ($(filter $(SCALAR),f64 f32 struct q16),)
$(error SCALAR must be f64, f32, struct or q16, not '$(SCALAR)')
endif

CC_NAME := $(notdir $(firstword $(CC)))
IS_CLANG := $(if $(findstring clang,$(CC_NAME)),1,)
# QFRAC: fractional bits of the fixed-point scalar (16 = Q16.16, the default; e.g. 20 = Q12.20).
QFRAC ?= 16
QFRAC_TAG := $(if $(and $(filter q16,$(SCALAR)),$(filter-out 16,$(QFRAC))),-f$(QFRAC),)
VARIANT := $(SCALAR)$(QFRAC_TAG)$(if $(IS_CLANG),-clang,)$(if $(filter 1,$(SAN)),-san,)
B := build/$(VARIANT)

SCALAR_DEF := -DRTD_SCALAR_$(shell echo $(SCALAR) | tr a-z A-Z)=1 $(if $(QFRAC_TAG),-DRTD_Q_FRAC=$(QFRAC))

# The core: portable C11, strictest warnings, no heap, no OS. -fstack-usage feeds `make stack`;
# gcc's call graph (-fcallgraph-info) feeds the no-recursion check.
WARN := -Wall -Wextra -Werror -pedantic -Wconversion -Wdouble-promotion -Wshadow \
        -Wstrict-prototypes -Wmissing-prototypes -Wcast-qual -Wundef -Wvla
OPT ?= -O2
# On an x86-64 host with AVX2 and FMA the build targets x86-64-v3 (Haswell, Zen and later: AVX2,
# FMA, BMI2) and contracts a*b + c into fused multiply-adds (-std=c11 alone forbids it; measured:
# UR5 RNEA -28 %). v3 rather than -march=native: the same code on every such machine, and code
# valgrind and QEMU's TCG (the vcan guest, tools/vcan-run: -cpu max) can run. ARCH= builds for
# any x86-64 (or set your own -march).
HOST_HAS_V3 := $(shell grep -m1 -w avx2 /proc/cpuinfo 2>/dev/null | grep -qw fma && echo 1)
ARCH ?= $(if $(and $(filter x86_64%,$(shell $(CC) -dumpmachine)),$(HOST_HAS_V3)),-march=x86-64-v3,)
FP_CONTRACT := -ffp-contract=fast
CORE_CFLAGS := -std=c11 $(OPT) $(ARCH) $(FP_CONTRACT) -g $(WARN) $(SCALAR_DEF) -Iinclude -fstack-usage \
               $(if $(IS_CLANG),,-fcallgraph-info=su)
SANITIZE := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
SAN_FLAGS := $(if $(filter 1,$(SAN)),$(SANITIZE))
# Programs and tests: hosted C, still strict, but tests compute in double by design.
APP_CFLAGS := -std=gnu11 $(OPT) $(ARCH) $(FP_CONTRACT) -g -Wall -Wextra -Werror -Wshadow $(SCALAR_DEF) -Iinclude $(SAN_FLAGS)
LDLIBS := -lm

CORE_SRC := $(wildcard src/core/*.c) $(wildcard src/models/*.c)
CORE_OBJ := $(CORE_SRC:%.c=$(B)/obj/%.o)
LIB := $(B)/librtd.a

.PHONY: all lib test test-unit check-core check-struct check-heap check-recursion stack bench deps clean help
.DEFAULT_GOAL := all
.SECONDARY:

# Fragments add programs to ALL_TARGETS and test steps to TEST_STEPS.
ALL_TARGETS := $(LIB)
TEST_STEPS :=
# A git-ignored Python virtual environment with pinned packages, as the recipe of its stamp file:
#   STAMP:
#   	$(call venv_recipe,FOLDER,PACKAGES)
define venv_recipe
	@tools/ensure-deps venv
	@echo '  VENV    $(1): $(2)'
	$(Q)rm -rf $(1) && $(PYTHON) -m venv $(1)
	$(Q)$(1)/bin/pip install --quiet --disable-pip-version-check $(2)
	$(Q)touch $@
endef

# A table generated with kernels (rtd-urdf2c --kernels, rtd/kernels.h) includes src/core/dynamics.c
# and is compiled as dynamics.o is, at -O3 (-O1 under the sanitizers, which check results, not
# speed). The fixed-point host build compiles such tables alone (RTD_TABLE_ONLY), as the
# Cortex-M builds do: with every Q16.16 operation inlined into the unrolled code, UR5's kernels
# are 390-510 KB of text and took gcc a minute or more a table (tests/test_kernels.c showed them
# bit-identical to the general code once; the floating builds test them on every run).
# KERNEL_ZERO_FLAGS let gcc fold x * 0 and x + 0 for the table's zeros that it learns only
# after unrolling (RTD_KNOWN_ZERO_ in rtd/real.h is decided before): Panda's mass matrix 1,275 ->
# 758 instructions. They assume finite values: kernels are specified for finite inputs only
# (rtd/kernels.h).
KERNEL_CFLAGS = $(CORE_CFLAGS) $(if $(filter 1,$(SAN)),-O1,-O3) -Isrc/core $(if $(filter q16,$(SCALAR)),-DRTD_TABLE_ONLY) \
  $(if $(filter f64 f32,$(SCALAR)),$(KERNEL_ZERO_FLAGS))
KERNEL_ZERO_FLAGS := -fno-signed-zeros -ffinite-math-only
# A generated table's object in this variant (its .c's folder/VARIANT/), compiled as programs link
# it (mk/urdf.mk: with kernels, KERNEL_CFLAGS); the bench and accuracy programs link it too.
table_obj = $(if $(1),$(dir $(1))$(VARIANT)/$(notdir $(1:.c=.o)))
include $(sort $(wildcard mk/*.mk))

all: $(ALL_TARGETS)
lib: $(LIB)

$(B)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	@echo '  CC      $<'
	$(Q)$(CC) $(CORE_CFLAGS) $(SAN_FLAGS) -MMD -MP -c $< -o $@

# Set-up code computes the table's derived constants (rtd_link_derive) in a fixed order, so a
# generated table (rtd-urdf2c, mk/urdf.mk, built without contraction) and the same file loaded at
# run time hold the same bits.
$(B)/obj/src/core/model.o: CORE_CFLAGS += -ffp-contract=off
$(B)/obj/src/core/dynamics.o: CORE_CFLAGS += -O3

$(LIB): $(CORE_OBJ)
	@rm -f $@
	@echo '  AR      $@'
	$(Q)ar rcs $@ $^

-include $(CORE_OBJ:.o=.d)

# ---------------------------------------------------------------- checks of the core
# The struct scalar: any raw arithmetic operator on a real fails to compile.
check-struct:
	@$(MAKE) --no-print-directory SCALAR=struct CC=$(CC) build/struct/.syntax-ok
build/struct/.syntax-ok: $(CORE_SRC) $(wildcard include/rtd/*.h) tests/struct/raw_operator.c
	@mkdir -p $(dir $@)
	@for f in $(CORE_SRC); do $(CC) $(filter-out -fstack-usage -fcallgraph-info%,$(CORE_CFLAGS)) -fsyntax-only $$f || exit 1; done
	@if $(CC) $(filter-out -fstack-usage -fcallgraph-info%,$(CORE_CFLAGS)) -fsyntax-only tests/struct/raw_operator.c 2>/dev/null; then \
	  echo "check-struct: tests/struct/raw_operator.c compiled: the struct scalar no longer catches raw operators"; exit 1; fi
	@echo "check-struct: $(words $(CORE_SRC)) core files compile with a struct scalar: no raw operator on a real (and a file with one is rejected)"
	@touch $@

# Both compilers build the core with -Werror.
check-core: $(LIB)
	@tools/ensure-deps clang
	@$(MAKE) --no-print-directory CC=clang SCALAR=$(SCALAR) lib
	@echo "check-core: gcc and clang build the core with $(WARN)"

# No heap: the core's objects may reference only these external symbols.
CORE_ALLOWED_SYMS := sin cos sincos sqrt sinf cosf sincosf sqrtf memcpy memset
# UR5's reference table carries kernels (the core compiled for it, rtd/kernels.h): checked with it.
KERNEL_REF_OBJ = build/models/ur5/$(VARIANT)/rtd_model_ur5.o
check-heap: $(LIB) $(KERNEL_REF_OBJ)
	@$(PYTHON) tools/check-core-symbols $(LIB) $(CORE_ALLOWED_SYMS)
	@$(PYTHON) tools/check-core-symbols $(KERNEL_REF_OBJ)+$(LIB) $(CORE_ALLOWED_SYMS)

# No recursion, direct or indirect, from gcc's call graph of every core file.
# The entry points call a table's kernels through its pointer: resolved to the kernels of UR5's table.
check-recursion: $(LIB) $(KERNEL_REF_OBJ)
	@$(PYTHON) tools/check-callgraph --no-recursion $(CORE_OBJ:.o=.ci) --kernels $(KERNEL_REF_OBJ:.o=.ci)

# ... and the workspace bytes for models of n = 6, 7, 29 (and 64) links (tools/ws-bytes).
stack: $(LIB) $(B)/tools/ws-bytes $(KERNEL_REF_OBJ)
	@$(PYTHON) tools/check-callgraph --stack $(CORE_OBJ:.o=.ci) --kernels $(KERNEL_REF_OBJ:.o=.ci)
	@$(B)/tools/ws-bytes

$(B)/tools/ws-bytes: tools/ws-bytes/ws-bytes.c $(LIB)
	@mkdir -p $(dir $@)
	@echo '  CC      $<'
	$(Q)$(CC) $(APP_CFLAGS) $< $(LIB) -o $@ $(LDLIBS)

deps:
	@tools/ensure-deps cmocka

# ---------------------------------------------------------------- the test command
# One command for everything: the core checks, the unit tests in every scalar and under the
# sanitizers, then each fragment's steps.
test: deps
	@rm -rf build/test-results
	@$(MAKE) --no-print-directory check-struct
	@$(MAKE) --no-print-directory SCALAR=f64 check-core check-heap check-recursion stack
	@$(MAKE) --no-print-directory SCALAR=f64 test-unit
	@$(MAKE) --no-print-directory SCALAR=f32 test-unit
	@$(MAKE) --no-print-directory SCALAR=q16 check-core check-heap check-recursion test-unit
	@$(MAKE) --no-print-directory SCALAR=q16 SAN=1 test-unit
	@$(MAKE) --no-print-directory SCALAR=f64 SAN=1 test-unit
	$(if $(TEST_STEPS),@$(MAKE) --no-print-directory SCALAR=f64 $(TEST_STEPS))
	@$(PYTHON) tools/test-summary build/test-results
	
clean:
	rm -rf build

help:
	@sed -n '2,15p' Makefile
