# make accuracy: torque errors of f32 and fixed point against f64 over random states (a report,
# no thresholds), and the golden vectors (f64 results, generated at build time) that the q16
# unit test and the Cortex-M test images check against (tests/support/golden.h).
#
# Models: every entry of BENCH_MODELS (mk/bench.mk), NAME:SYMBOL:HEADER:SOURCE, so a model
# generated from URDF that adds itself there (mk/urdf.mk) is measured and tested here too.

ACC_STATES ?= 10000
ACC_SEED ?= 1
GOLDEN_STATES ?= 24
GOLDEN_SEED ?= 7
GOLDEN_C := build/golden/golden.c

model_names = $(foreach m,$(BENCH_MODELS),$(word 1,$(subst :, ,$(m))))
model_field = $(word $(2),$(subst :, ,$(filter $(1):%,$(BENCH_MODELS))))
model_sources = $(foreach n,$(model_names),$(call model_field,$(n),4))
EVAL_CFLAGS = -std=gnu11 $(OPT) -Wall -Wextra -Werror $(SCALAR_DEF) -Iinclude

.PHONY: accuracy accuracy-bins golden
# Per model: its evaluator, and its table compiled alone for the golden library. The evaluator
# reads its command line by the programs' shared reader, compiled in from its source
# (src/linux/opts.c, rtd/linux/opts.h: scalar-free, so every scalar's build takes it as it is).
EVAL_OPTS_SRC := src/linux/opts.c include/rtd/linux/opts.h
define accuracy_rules
$(B)/accuracy/eval-$(1): tools/accuracy/eval.c $(EVAL_OPTS_SRC) $(LIB) $(call table_obj,$(call model_field,$(1),4))
	@mkdir -p $$(@D)
	@echo '  LD      $$@'
	$(Q)$(CC) $(EVAL_CFLAGS) $(BENCH_EXTRA_CFLAGS_$(1)) -DEVAL_MODEL=$(call model_field,$(1),2) \
	  '-DEVAL_HEADER="$(call model_field,$(1),3)"' $$(filter %.c %.o,$$^) $(LIB) -o $$@ $(LDLIBS)
$(B)/golden/model-$(1).o: $(call model_field,$(1),4)
	$$(call compile,$(CORE_CFLAGS) $(BENCH_EXTRA_CFLAGS_$(1)))
endef
$(foreach n,$(model_names),$(eval $(call accuracy_rules,$(n))))

accuracy-bins: $(foreach n,$(model_names),$(B)/accuracy/eval-$(n))

acc_spec = $(1)=build/f64/accuracy/eval-$(1),f32:build/f32/accuracy/eval-$(1),q16:build/q16/accuracy/eval-$(1),q12.20:build/q16-f20/accuracy/eval-$(1)
accuracy: ## f32 and fixed-point torque errors against f64 (a report)
	@$(MAKE) --no-print-directory SCALAR=f64 SAN=0 QFRAC=16 CC=gcc accuracy-bins
	@$(MAKE) --no-print-directory SCALAR=f32 SAN=0 QFRAC=16 CC=gcc accuracy-bins
	@$(MAKE) --no-print-directory SCALAR=q16 SAN=0 QFRAC=16 CC=gcc accuracy-bins
	@$(MAKE) --no-print-directory SCALAR=q16 SAN=0 QFRAC=20 CC=gcc accuracy-bins
	@$(PYTHON) tools/accuracy/report accuracy $(ACC_STATES) $(ACC_SEED) $(foreach n,$(model_names),$(call acc_spec,$(n)))

# The golden vectors come from the f64 build, whatever the variant that asks for them.
golden: $(GOLDEN_C)
$(GOLDEN_C): tools/accuracy/report tools/accuracy/eval.c $(EVAL_OPTS_SRC) $(CORE_SRC) $(wildcard src/core/*.h include/rtd/*.h) $(model_sources)
	@$(MAKE) --no-print-directory SCALAR=f64 SAN=0 QFRAC=16 CC=gcc accuracy-bins
	@mkdir -p $(dir $@)
	@echo '  GEN     $@'
	$(Q)$(PYTHON) tools/accuracy/report golden $(GOLDEN_STATES) $(GOLDEN_SEED) $@ \
	  $(foreach n,$(model_names),$(n):$(call model_field,$(n),2):$(call model_field,$(n),3)=build/f64/accuracy/eval-$(n))

# The golden vectors and the tables of generated models, in this variant's scalar.
GOLDEN_LIB := $(B)/golden/libgolden.a
$(B)/golden/golden.o: $(GOLDEN_C)
	$(call compile,$(APP_CFLAGS) -Itests/support $(foreach n,$(model_names),$(BENCH_EXTRA_CFLAGS_$(n))))
$(GOLDEN_LIB): $(B)/golden/golden.o $(foreach n,$(model_names),$(if $(call model_field,$(n),4),$(B)/golden/model-$(n).o))
	$(archive)

# The fixed-point build's golden test links them.
$(B)/tests/test_q16_golden: $(GOLDEN_LIB)
