# rtdyn - one non-recursive Makefile; each part of the project has its fragment in mk/*.mk,
# read in the order of FRAGMENTS below (each uses only what is defined before it).
#
# `make help` lists every target with its line of help (the `## ` comment on its rule) and the
# variables that pick a build. Variants build into separate folders (build/<variant>/), so f64,
# f32, fixed-point, clang and sanitizer builds never mix.

##var SCALAR=f64|f32|q16|struct  the scalar: double (default), float, fixed point Q16.16, or the struct that rejects raw operators
SCALAR ?= f64
##var SAN=1                       AddressSanitizer and UndefinedBehaviorSanitizer (build/<variant>-san/)
SAN ?= 0
##var CC=clang                    another compiler (build/<variant>-clang/)
CC := $(if $(filter default,$(origin CC)),gcc,$(CC))
PYTHON ?= python3
##var V=1                         show every command
Q := $(if $(V),,@)

ifeq ($(filter $(SCALAR),f64 f32 struct q16),)
$(error SCALAR must be f64, f32, struct or q16, not '$(SCALAR)')
endif

CC_NAME := $(notdir $(firstword $(CC)))
IS_CLANG := $(if $(findstring clang,$(CC_NAME)),1,)
##var QFRAC=20                    SCALAR=q16's fractional bits (16 default: Q16.16; 20: Q12.20, build/q16-f20/)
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

# The libraries, by layer; every fragment may name any of them. The core (portable C, no heap,
# no OS) is librtd.a; the rest are hosted.
LIB := $(B)/librtd.a                # src/core, src/models: dynamics, control, supervisor, MIT codec
URDF_LIB := $(B)/librtd-urdf.a      # src/urdf: the URDF reader (stdio, malloc, expat)  mk/urdf.mk
CAN_LIB := $(B)/librtd-can.a        # src/linux/can.c: SocketCAN                       mk/can.mk
CTL_HOST_LIB := $(B)/librtd-ctl.a   # the configuration, the loop, the MIT transport   mk/ctl.mk
LCM_LIB := $(B)/librtd-lcm.a        # LCM: monitor, commands, joint transport          mk/lcm.mk
SIM_LIB := $(B)/libsim.a            # sim/: plant, drives, fault injection             mk/sim.mk

.PHONY: all lib test test-unit check-core check-layers check-style check-struct check-heap check-recursion stack bench deps clean help
.DEFAULT_GOAL := all
.SECONDARY:

# Fragments add programs to ALL_TARGETS and test steps to TEST_STEPS.
ALL_TARGETS := $(LIB)
TEST_STEPS :=

# The recipe of an object, $(call compile,FLAGS[,NOTE[,COMPILER]]): $< into $@ with its
# dependency file, by $(CC) or the COMPILER given (the Cortex-M builds').
define compile
	@mkdir -p $(@D)
	@echo '  CC      $<$(if $(2), ($(2)))'
	$(Q)$(or $(3),$(CC)) $(1) -MMD -MP -c $< -o $@
endef
# The recipe of a static library, $(call archive[,AR]): $^ into $@.
define archive
	@mkdir -p $(@D)
	@rm -f $@
	@echo '  AR      $@'
	$(Q)$(or $(1),ar) rcs $@ $^
endef
# A git-ignored Python virtual environment with pinned packages, as the recipe of its stamp file
# (python3-venv comes with deps):
#   STAMP: | deps
#   	$(call venv_recipe,FOLDER,PACKAGES)
define venv_recipe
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
# The fragments, each after what it uses: the bench's model list (which URDF models join), the
# URDF reader and its models, CAN, the controller, the simulator, LCM, the unit tests, the closed
# loop, the demo, the reports, then the check of every program's command line.
FRAGMENTS := bench urdf can ctl sim lcm unit hil demo accuracy mcu quantcheck compare bench-compare bench-loop help tools
include $(FRAGMENTS:%=mk/%.mk)
ifneq ($(sort $(FRAGMENTS:%=mk/%.mk)),$(sort $(wildcard mk/*.mk)))
$(error FRAGMENTS does not list every mk/*.mk: $(filter-out $(FRAGMENTS:%=mk/%.mk),$(wildcard mk/*.mk)))
endif

all: $(ALL_TARGETS) ## the core library and every program (build/<variant>/)
lib: $(LIB) ## the core library alone

$(B)/obj/%.o: %.c
	$(call compile,$(CORE_CFLAGS) $(SAN_FLAGS))

# Set-up code computes the table's derived constants (rtd_link_derive) in a fixed order, so a
# generated table (rtd-urdf2c, mk/urdf.mk, built without contraction) and the same file loaded at
# run time hold the same bits.
$(B)/obj/src/core/model.o: CORE_CFLAGS += -ffp-contract=off
$(B)/obj/src/core/dynamics.o: CORE_CFLAGS += -O3

$(LIB): $(CORE_OBJ)
	$(archive)

-include $(CORE_OBJ:.o=.d)

# ---------------------------------------------------------------- checks of the core
# The struct scalar: any raw arithmetic operator on a real fails to compile.
check-struct: ## the core compiles with a struct scalar: no raw arithmetic operator on a real
	@$(SUBMAKE) SCALAR=struct CC=$(CC) build/struct/.syntax-ok
build/struct/.syntax-ok: $(CORE_SRC) $(wildcard src/core/*.h include/rtd/*.h) tests/struct/raw_operator.c
	@mkdir -p $(dir $@)
	@for f in $(CORE_SRC); do $(CC) $(filter-out -fstack-usage -fcallgraph-info%,$(CORE_CFLAGS)) -fsyntax-only $$f || exit 1; done
	@if $(CC) $(filter-out -fstack-usage -fcallgraph-info%,$(CORE_CFLAGS)) -fsyntax-only tests/struct/raw_operator.c 2>/dev/null; then \
	  echo "check-struct: tests/struct/raw_operator.c compiled: the struct scalar no longer catches raw operators"; exit 1; fi
	@echo "check-struct: $(words $(CORE_SRC)) core files compile with a struct scalar: no raw operator on a real (and a file with one is rejected)"
	@touch $@

# The layers: every portable header (include/rtd/*.h) compiles alone for a Cortex-M0 (newlib: no
# sockets, no threads, no OS), and no core file or portable header includes a Linux one
# (include/rtd/linux/). The Linux layer's and the programs' folders are not on each other's
# include paths: src/app's headers are the programs' own.
check-layers: | deps ## portable headers compile alone for a Cortex-M0; the core includes no Linux header
	@for h in $(wildcard include/rtd/*.h); do printf "#include \"%s\"\ntypedef int rtd_check_layers_;\n" "$${h#include/}" | \
	  $(MCU_CC) -std=c11 $(mcu_cpu_m0) $(WARN) -DRTD_SCALAR_Q16=1 -Iinclude -fsyntax-only -x c - || \
	  { echo "check-layers: $$h does not compile alone for a Cortex-M0"; exit 1; }; done
	@if grep -l '"rtd/linux/' $(CORE_SRC) $(wildcard include/rtd/*.h); then \
	  echo "check-layers: these core files include a Linux header (include/rtd/linux/)"; exit 1; fi
	@echo "check-layers: $(words $(wildcard include/rtd/*.h)) portable headers compile alone for a Cortex-M0; no core file includes a Linux header"

# The tree's written style (README, "Style"), what a machine can check of it.
check-style: ## the C files follow the tree's style (tools/check-style)
	@tools/check-style

# Both compilers build the core with -Werror.
check-core: deps $(LIB) ## gcc and clang build the core with -Werror
	@$(SUBMAKE) CC=clang SCALAR=$(SCALAR) lib
	@echo "check-core: gcc and clang build the core with $(WARN)"

# No heap: the core's objects may reference only these external symbols.
CORE_ALLOWED_SYMS := sin cos sincos sqrt sinf cosf sincosf sqrtf memcpy memset
# UR5's reference table carries kernels (the core compiled for it, rtd/kernels.h): checked with it.
KERNEL_REF_OBJ = build/models/ur5/$(VARIANT)/rtd_model_ur5.o
check-heap: $(LIB) $(KERNEL_REF_OBJ) ## the core's objects reference no heap and no OS
	@$(PYTHON) tools/check-core-symbols $(LIB) $(CORE_ALLOWED_SYMS)
	@$(PYTHON) tools/check-core-symbols $(KERNEL_REF_OBJ)+$(LIB) $(CORE_ALLOWED_SYMS)

# No recursion, direct or indirect, from gcc's call graph of every core file.
# The entry points call a table's kernels through its pointer: resolved to the kernels of UR5's table.
check-recursion: $(LIB) $(KERNEL_REF_OBJ) ## no recursion in the core (gcc's call graph)
	@$(PYTHON) tools/check-callgraph --no-recursion $(CORE_OBJ:.o=.ci) --kernels $(KERNEL_REF_OBJ:.o=.ci)

# ... and the workspace bytes for models of n = 6, 7, 29 (and 64) links (tools/ws-bytes).
stack: $(LIB) $(B)/tools/ws-bytes $(KERNEL_REF_OBJ) ## worst stack bytes per core function, workspace bytes
	@$(PYTHON) tools/check-callgraph --stack $(CORE_OBJ:.o=.ci) --kernels $(KERNEL_REF_OBJ:.o=.ci)
	@$(B)/tools/ws-bytes

# ws-bytes reads its command line by the programs' shared reader, compiled in from its source.
$(B)/tools/ws-bytes: tools/ws-bytes/ws-bytes.c src/linux/opts.c include/rtd/linux/opts.h $(LIB)
	@mkdir -p $(dir $@)
	@echo '  LD      $@'
	$(Q)$(CC) $(APP_CFLAGS) $(filter %.c,$^) $(LIB) -o $@ $(LDLIBS)

# ---------------------------------------------------------------- what the project needs
# Every Debian package a build or test step uses, installed in one place (tools/ensure-deps: what
# is present is only probed; apt-get's package lists are refreshed when older than a day). make
# test and make demo call it once; so do the targets below that need one of them. The Python
# tools' packages live in git-ignored virtual environments (venv_recipe), pinned.
DEPS := cmocka clang expat lcm glib pkg-config venv iproute2 can-utils arm-gcc qemu-arm java javac lcm-java jchart2d
deps: ## install the Debian packages every step needs (what is missing only)
	@$(if $(RTD_DEPS_DONE),:,tools/ensure-deps $(DEPS))

# ---------------------------------------------------------------- the test command
# One command for everything: the core checks and the unit tests in every scalar and under the
# sanitizers (TEST_CORE: the first that fails stops the run, as every later step builds on the
# core), then every fragment's steps (TEST_STEPS, in the order the fragments are read), all of
# them run (make -k) so that one failure hides no other. Each step writes its counts into
# build/test-results/, which tools/test-summary adds up.
SUBMAKE = RTD_DEPS_DONE=1 $(MAKE) --no-print-directory
TEST_CORE := check-struct check-layers check-style "SCALAR=f64 check-core check-heap check-recursion stack" "SCALAR=f64 test-unit" \
  "SCALAR=f32 test-unit" "SCALAR=q16 check-core check-heap check-recursion test-unit" "SCALAR=q16 SAN=1 test-unit" \
  "SCALAR=f64 SAN=1 test-unit"
test: deps ## build and run every test (the README's test command)
	@rm -rf build/test-results
	@for step in $(TEST_CORE); do $(SUBMAKE) $$step || exit 1; done
	@$(SUBMAKE) -k SCALAR=f64 $(TEST_STEPS); status=$$?; $(PYTHON) tools/test-summary build/test-results && exit $$status

help: ## this list
	@echo 'usage: make [TARGET...] [VARIABLE=VALUE...]'
	@echo; echo 'targets:'
	@sed -n 's/^\([a-zA-Z0-9_.-]*\):.*## \(.*\)/\1\t\2/p' Makefile $(FRAGMENTS:%=mk/%.mk) | \
	  awk -F'\t' '!seen[$$1]++ { printf "  %-18s %s\n", $$1, $$2 }'
	@echo; echo 'variables:'
	@sed -n 's/^##var \([^ ]*\) *\(.*\)/\1\t\2/p' Makefile $(FRAGMENTS:%=mk/%.mk) | \
	  awk -F'\t' '{ printf "  %-32s %s\n", $$1, $$2 }'

clean: ## remove build/
	rm -rf build
