# The quantisation check (tools/rtd-quantcheck on C tables; the same rule in the URDF reader, run by
# rtd-urdf2c --q-frac F, which mk/urdf.mk passes for SCALAR=q16 builds): its tests.
.PHONY: test-quantcheck
test-quantcheck: build/f64/rtd-urdf2c
	@mkdir -p build/test-results
	@$(PYTHON) tests/quantcheck/run_tests.py build/test-results/quantcheck
TEST_STEPS += test-quantcheck
