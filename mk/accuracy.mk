# make accuracy: torque errors of f32 and fixed point against f64 over random states (a report,
# no thresholds), and the golden vectors (f64 results, generated at build time) that the q16
# unit test and the Cortex-M test images check against (tests/support/golden.h).
#
# Models: every entry of BENCH_MODELS (mk/bench.mk), NAME:SYMBOL:HEADER:SOURCE, so a model
# generated from URDF that adds itself there is measured and tested here too. Those entries may
# be added by fragments read after this one, hence the deferred lookups and .SECONDEXPANSION.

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
.SECONDEXPANSION:
$(B)/accuracy/eval-%: tools/accuracy/eval.c $(LIB) $$(call table_obj,$$(call model_field,$$*,4))
	@mkdir -p $(dir $@)
	@echo '  LD      $@'
	$(Q)$(CC) $(EVAL_CFLAGS) $(BENCH_EXTRA_CFLAGS_$*) -DEVAL_MODEL=$(call model_field,$*,2) \
	  '-DEVAL_HEADER="$(call model_field,$*,3)"' $(filter %.c %.o,$^) $(LIB) -o $@ $(LDLIBS)

accuracy-bins: $$(foreach n,$$(model_names),$(B)/accuracy/eval-$$(n))

acc_spec = $(1)=build/f64/accuracy/eval-$(1),f32:build/f32/accuracy/eval-$(1),q16:build/q16/accuracy/eval-$(1),q12.20:build/q16-f20/accuracy/eval-$(1)
accuracy:
	@$(MAKE) --no-print-directory SCALAR=f64 SAN=0 QFRAC=16 CC=gcc accuracy-bins
	@$(MAKE) --no-print-directory SCALAR=f32 SAN=0 QFRAC=16 CC=gcc accuracy-bins
	@$(MAKE) --no-print-directory SCALAR=q16 SAN=0 QFRAC=16 CC=gcc accuracy-bins
	@$(MAKE) --no-print-directory SCALAR=q16 SAN=0 QFRAC=20 CC=gcc accuracy-bins
	@$(PYTHON) tools/accuracy/report accuracy $(ACC_STATES) $(ACC_SEED) $(foreach n,$(model_names),$(call acc_spec,$(n)))

# The golden vectors come from the f64 build, whatever the variant that asks for them.
golden: $(GOLDEN_C)
$(GOLDEN_C): tools/accuracy/report tools/accuracy/eval.c $(CORE_SRC) $(wildcard include/rtd/*.h) $$(model_sources)
	@$(MAKE) --no-print-directory SCALAR=f64 SAN=0 QFRAC=16 CC=gcc accuracy-bins
	@mkdir -p $(dir $@)
	@echo '  GEN     $@'
	$(Q)$(PYTHON) tools/accuracy/report golden $(GOLDEN_STATES) $(GOLDEN_SEED) $@ \
	  $(foreach n,$(model_names),$(n):$(call model_field,$(n),2):$(call model_field,$(n),3)=build/f64/accuracy/eval-$(n))

# The golden vectors and the tables of generated models, in this variant's scalar.
GOLDEN_LIB := $(B)/golden/libgolden.a
$(B)/golden/golden.o: $(GOLDEN_C)
	@mkdir -p $(dir $@)
	@echo '  CC      $<'
	$(Q)$(CC) $(APP_CFLAGS) -Itests/support $(foreach n,$(model_names),$(BENCH_EXTRA_CFLAGS_$(n))) -c $< -o $@
$(B)/golden/model-%.o: $$(call model_field,$$*,4)
	@mkdir -p $(dir $@)
	@echo '  CC      $<'
	$(Q)$(CC) $(CORE_CFLAGS) $(BENCH_EXTRA_CFLAGS_$*) -c $< -o $@
$(GOLDEN_LIB): $(B)/golden/golden.o $$(foreach n,$$(model_names),$$(if $$(call model_field,$$(n),4),$(B)/golden/model-$$(n).o))
	@rm -f $@
	$(Q)ar rcs $@ $^

# The fixed-point build's golden test links them.
$(B)/tests/test_q16_golden: $(GOLDEN_LIB)
