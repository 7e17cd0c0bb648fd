# make bench: ns per call of every core algorithm, one bench program per model (a report, never a
# test: no thresholds). Models generated from URDF add themselves through BENCH_MODELS in their
# own fragment as NAME:SYMBOL:HEADER:SOURCE (SOURCE empty for tables inside librtd.a).
BENCH_MODELS += arm5:rtd_model_arm5:rtd/models.h: lecture_2link:rtd_model_lecture_2link:rtd/models.h:
BENCH_CFLAGS := -std=gnu11 $(OPT) -Wall -Wextra -Werror $(SCALAR_DEF) -Iinclude

bench_field = $(word $(2),$(subst :, ,$(1)))
# bench and opcount read their command lines by the programs' shared reader, compiled in from its
# source (src/linux/opts.c, rtd/linux/opts.h: free of the scalar, the counting one's too).
BENCH_OPTS_SRC := src/linux/opts.c include/rtd/linux/opts.h
define bench_rule
$(B)/bench/bench-$(call bench_field,$(1),1): tools/bench/bench.c $(BENCH_OPTS_SRC) $(LIB) $(call table_obj,$(call bench_field,$(1),4))
	@mkdir -p $$(dir $$@)
	$$(CC) $$(BENCH_CFLAGS) $(BENCH_EXTRA_CFLAGS_$(call bench_field,$(1),1)) -DBENCH_MODEL=$(call bench_field,$(1),2) \
	  '-DBENCH_HEADER="$(call bench_field,$(1),3)"' $$(filter %.c %.o,$$^) $(LIB) -o $$@ $(LDLIBS)
endef
$(foreach m,$(BENCH_MODELS),$(eval $(call bench_rule,$(m))))
BENCH_BINS = $(foreach m,$(BENCH_MODELS),$(B)/bench/bench-$(call bench_field,$(m),1))

# Operation counts (tools/bench/opcount.c): the same algorithms and table compiled with the
# counting scalar (rtd/real.h, RTD_SCALAR_COUNT), one program per model. Exact, machine-free.
# -O2: a table's kernels drop their structural zeros only when optimised (rtd/real.h).
OPCOUNT_CFLAGS := -std=gnu11 -O2 -Wall -Wextra -Werror -DRTD_SCALAR_COUNT=1 -Iinclude
define opcount_rule
$(B)/bench/opcount-$(call bench_field,$(1),1): tools/bench/opcount.c $(BENCH_OPTS_SRC) src/core/dynamics.c src/core/model.c $(wildcard src/core/*.h) \
  $(or $(call bench_field,$(1),4),src/models/$(call bench_field,$(1),1).c) $(wildcard include/rtd/*.h)
	@mkdir -p $$(dir $$@)
	$$(CC) $$(OPCOUNT_CFLAGS) $(BENCH_EXTRA_CFLAGS_$(call bench_field,$(1),1)) -DBENCH_MODEL=$(call bench_field,$(1),2) \
	  '-DBENCH_HEADER="$(call bench_field,$(1),3)"' $$(filter %.c,$$^) -o $$@ -lm
endef
$(foreach m,$(BENCH_MODELS),$(eval $(call opcount_rule,$(m))))
OPCOUNT_BINS = $(foreach m,$(BENCH_MODELS),$(B)/bench/opcount-$(call bench_field,$(m),1))

.PHONY: bench opcount
opcount: $(OPCOUNT_BINS) ## operations per call of each algorithm (exact)
	@for b in $(OPCOUNT_BINS); do $$b || exit 1; done
bench: $(BENCH_BINS) $(OPCOUNT_BINS) ## ns per call of every core algorithm (a report)
	@uname -srm; grep -m1 'model name' /proc/cpuinfo || true; $(CC) --version | head -n 1
	@echo "flags: $(BENCH_CFLAGS)"
	@for b in $(BENCH_BINS); do $$b $(BENCH_ROUNDS) || exit 1; done
	@echo "operations per call, counted by the counting scalar (rtd/real.h, RTD_SCALAR_COUNT):"
	@for b in $(OPCOUNT_BINS); do $$b || exit 1; done
