# The quantisation check: one rule, rtd/quant.h (src/urdf/quant.c). The URDF reader applies it for
# rtd-urdf2c --q-frac F (mk/urdf.mk passes it for SCALAR=q16 builds); build/f64/rtd-quantcheck
# applies it to a URDF file (--urdf FILE) or to a compiled-in table (--model NAME: the ones
# rtd-ctl links, mk/ctl.mk's table of BENCH_MODELS, compiled here in f64 whatever SCALAR is).
#
#   build/f64/rtd-quantcheck [--frac F] --urdf FILE [--lock J[=V],...] [--tip LINK]
#   build/f64/rtd-quantcheck [--frac F] --model NAME
#
# It reads its command line by the programs' shared reader (src/linux/opts.c, rtd/linux/opts.h), compiled
# in with the rest: the variant's librtd-ctl.a is built with the variant's flags (SAN=1).
QUANTCHECK := build/f64/rtd-quantcheck
QUANTCHECK_SRC := tools/quantcheck/rtd-quantcheck.c src/urdf/urdf.c src/urdf/quant.c src/core/model.c src/linux/opts.c \
  $(wildcard src/models/*.c) build/f64/ctl/models.c
# The generated tables (field 4 of BENCH_MODELS; the hand-written ones are src/models/*.c).
QUANTCHECK_GEN = $(foreach m,$(BENCH_MODELS),$(call ctl_mfield,$(m),4))

$(QUANTCHECK): $(QUANTCHECK_SRC) $(QUANTCHECK_GEN) $(URDF_HDRS) include/rtd/models.h include/rtd/linux/config.h \
  include/rtd/linux/opts.h | deps
	@mkdir -p $(@D)
	@echo '  LD      $@'
	$(Q)$(CC) -std=gnu11 -O2 -g -Wall -Wextra -Werror -Wshadow -DRTD_SCALAR_F64=1 -Iinclude $(URDF_CFLAGS) \
	  $(CTL_MODEL_CFLAGS) $(QUANTCHECK_SRC) $(QUANTCHECK_GEN) -o $@.tmp$$$$ $(URDF_LDLIBS) -lm && mv -f $@.tmp$$$$ $@
ifneq ($(SCALAR),struct)
ALL_TARGETS += $(QUANTCHECK)
endif

.PHONY: test-quantcheck
test-quantcheck: $(QUANTCHECK) build/f64/rtd-urdf2c ## the quantisation check on URDF files and tables
	@mkdir -p build/test-results
	@$(PYTHON) tests/quantcheck/run_tests.py build/test-results/quantcheck
TEST_STEPS += test-quantcheck

# The rule's unit test (tests/test_quant.c, part of test-unit) links it from the URDF library.
$(B)/tests/test_quant: $(URDF_LIB)
$(B)/tests/test_quant: LDLIBS += -lexpat
