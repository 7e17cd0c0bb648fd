# make mcu: the core and the model tables built for a Cortex-M4F (hard float: f32 and q16) and a
# Cortex-M0 (q16 and soft-float f32) with arm-none-eabi-gcc; code size, stack per algorithm and
# instruction counts per call measured under QEMU (tools/mcu/report; a report, no thresholds).
# mcu-test (a step of make test): the golden test image of each target runs under
# qemu-system-arm through semihosting, and the core objects are checked for floating point they
# must not use. Platform layer: src/mcu (startup, linker scripts, semihosting).
#
# Machines: M4F = mps2-an386 (Cortex-M4 with FPU); M0 = microbit (nRF51, a real Cortex-M0 core:
# QEMU then rejects any ARMv7-M instruction, so the test proves the code is M0 code).

MCU_TARGETS := m4f-f32 m4f-q16 m0-q16 m0-f32
MCU_CC := arm-none-eabi-gcc
MCU_PREFIX := arm-none-eabi-
MCU_TIMEOUT ?= 120
mcu_cpu_m4f := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
mcu_cpu_m0 := -mcpu=cortex-m0 -mthumb -mfloat-abi=soft
mcu_machine_m4f := mps2-an386
mcu_machine_m0 := microbit
mcu_ld_m4f := src/mcu/mps2-an386.ld
mcu_ld_m0 := src/mcu/microbit.ld
QEMU_ARM = qemu-system-arm -M $(1) -nographic -monitor none -serial none \
           -semihosting-config enable=on,target=native

mcu_chip = $(word 1,$(subst -, ,$(1)))
mcu_scalar = $(word 2,$(subst -, ,$(1)))
# The core: the host's strict flags, plus sections for --gc-sections; -fno-math-errno lets the
# M4F use its vsqrt instruction (the core never reads errno).
# -O2 on the M4F (speed); -Os on the M0: its parts have 16-32 KB of RAM and 128-256 KB of flash,
# and -O2's inlining of the fixed-point operations costs 7x the code (dynamics.o 79 KB) and 3x the stack
# (3.4 KB for rtd_rnea) for 15 % fewer instructions (README, "Cortex-M").
mcu_opt_m4f ?= -O2
mcu_opt_m0 ?= -Os
# A table generated with kernels (rtd/kernels.h) is compiled here as the table alone
# (RTD_TABLE_ONLY): unrolled for every variant its kernels are tens of KB (UR5, x86: 44 KB in f64,
# 390 KB in Q16.16), beyond these parts' flash next to the rest.
# The M4F's FPU has a fused multiply-add (vfma.f32): f32 contracts a*b + c into it, as the host does.
MCU_CORE_CFLAGS = -std=c11 $(mcu_opt_$(call mcu_chip,$(1))) $(if $(filter m4f-f32,$(1)),-ffp-contract=fast) -g $(WARN) -DRTD_SCALAR_$(shell echo $(call mcu_scalar,$(1)) | tr a-z A-Z)=1 \
                  $(mcu_cpu_$(call mcu_chip,$(1))) -Iinclude -ffunction-sections -fdata-sections \
                  -fno-math-errno -fstack-usage -fcallgraph-info=su -DRTD_TABLE_ONLY
MCU_APP_CFLAGS = -std=gnu11 -O2 -g -Wall -Wextra -Werror -DRTD_SCALAR_$(shell echo $(call mcu_scalar,$(1)) | tr a-z A-Z)=1 \
                 $(mcu_cpu_$(call mcu_chip,$(1))) -Iinclude -Isrc/mcu -Itests/support -ffunction-sections \
                 -fdata-sections '-DRTD_MCU_TARGET="$(1)"' $(foreach n,$(model_names),$(BENCH_EXTRA_CFLAGS_$(n)))
MCU_LDFLAGS = $(mcu_cpu_$(call mcu_chip,$(1))) -nostartfiles --specs=nano.specs -Wl,--gc-sections \
              -Lsrc/mcu -T $(mcu_ld_$(call mcu_chip,$(1)))
MCU_LDLIBS := -Wl,--start-group -lm -lc -lgcc -Wl,--end-group
MCU_FLOAT_EXEMPT :=
MCU_PLATFORM_SRC := src/mcu/startup.c src/mcu/semihost.c tests/support/golden_check.c

mcu_imgdeps = $(MCU_PLATFORM_SRC:%.c=build/mcu/$(1)/obj/%.o) build/mcu/$(1)/obj/golden.o build/mcu/$(1)/librtd.a \
              $(mcu_ld_$(call mcu_chip,$(1))) src/mcu/sections.ld
define mcu_target
build/mcu/$(1)/obj/%.o: %.c | deps
	$$(call compile,$$(if $$(filter src/core/% src/models/% $$(model_sources),$$<),$$(call MCU_CORE_CFLAGS,$(1)),$$(call MCU_APP_CFLAGS,$(1)) \
	  $$(if $$(filter src/mcu/startup.c,$$<),-fno-tree-loop-distribute-patterns)),$(1),$$(MCU_CC))
build/mcu/$(1)/obj/golden.o: $$(GOLDEN_C) | deps
	$$(call compile,$$(call MCU_APP_CFLAGS,$(1)),$(1),$$(MCU_CC))
build/mcu/$(1)/librtd.a: $$(patsubst %.c,build/mcu/$(1)/obj/%.o,$$(CORE_SRC) $$(model_sources))
	$$(call archive,$(MCU_PREFIX)ar)
build/mcu/$(1)/golden.elf: build/mcu/$(1)/obj/tests/mcu/golden_main.o $$(call mcu_imgdeps,$(1))
	@echo '  LD      $$@'
	$$(Q)$$(MCU_CC) $$(call MCU_LDFLAGS,$(1)) -Wl,-Map=$$(@:.elf=.map) $$(filter %.o %.a,$$^) $$(MCU_LDLIBS) -o $$@
build/mcu/$(1)/measure.elf: build/mcu/$(1)/obj/tools/mcu/measure.o $$(call mcu_imgdeps,$(1))
	@echo '  LD      $$@'
	$$(Q)$$(MCU_CC) $$(call MCU_LDFLAGS,$(1)) -Wl,-Map=$$(@:.elf=.map) $$(filter %.o %.a,$$^) $$(MCU_LDLIBS) -o $$@
-include $$(shell find build/mcu/$(1)/obj -name '*.d' 2>/dev/null)
endef
$(foreach t,$(MCU_TARGETS),$(eval $(call mcu_target,$(t))))

MCU_GOLDEN_ELF := $(MCU_TARGETS:%=build/mcu/%/golden.elf)
MCU_MEASURE_ELF := $(MCU_TARGETS:%=build/mcu/%/measure.elf)

.PHONY: mcu mcu-test mcu-images
mcu-images: $(MCU_GOLDEN_ELF) $(MCU_MEASURE_ELF) ## the Cortex-M test and measurement images

# Floating point the core must not use, checked on its objects for each target.
.PHONY: mcu-check-float $(MCU_TARGETS:%=mcu-test-%)
mcu-check-float: $(MCU_TARGETS:%=build/mcu/%/librtd.a) ## the core's objects use no floating point they must not
	@mkdir -p build/test-results
	@if $(PYTHON) tools/mcu/check-float $(MCU_FLOAT_EXEMPT) $(foreach t,$(MCU_TARGETS),$(t)=build/mcu/$(t)/librtd.a); \
	then echo "1 0" > build/test-results/mcu-check-float; else echo "0 1" > build/test-results/mcu-check-float; exit 1; fi

# One target's golden test image under qemu-system-arm (semihosting: QEMU's exit status is the test's).
define mcu_test_rule
mcu-test-$(1): build/mcu/$(1)/golden.elf | deps
	@mkdir -p build/test-results
	@log=build/mcu/$(1)/golden.log; mach=$(mcu_machine_$(call mcu_chip,$(1))); \
	timeout $(MCU_TIMEOUT) $(call QEMU_ARM,$$$$mach) -kernel $$< >$$$$log 2>&1; rc=$$$$?; \
	if [ $$$$rc = 0 ]; then echo "1 0" > build/test-results/mcu-$(1); \
	  echo "ok    mcu $(1) on $$$$mach: $$$$(grep -c '^  ok' $$$$log) models match the host f64 golden vectors"; \
	else echo "0 1" > build/test-results/mcu-$(1); \
	  echo "FAIL  mcu $(1) on $$$$mach (exit $$$$rc$$$$( [ $$$$rc = 124 ] && echo ', timeout')):"; sed 's/^/    /' $$$$log; exit 1; fi
endef
$(foreach t,$(MCU_TARGETS),$(eval $(call mcu_test_rule,$(t))))
mcu-test: $(MCU_TARGETS:%=mcu-test-%) mcu-check-float ## the golden tests on the Cortex-M4F and M0 under QEMU
TEST_STEPS += $(MCU_TARGETS:%=mcu-test-%) mcu-check-float

mcu: mcu-images | deps ## Cortex-M builds: sizes, stack, instruction counts under QEMU (a report)
	@$(PYTHON) tools/mcu/report --timeout $(MCU_TIMEOUT) \
	  $(foreach t,$(MCU_TARGETS),$(t):$(if $(filter m4f,$(call mcu_chip,$(t))),$(mcu_machine_m4f),$(mcu_machine_m0))) 
