# The quantisation check (tools/rtd-quantcheck, also run by tools/rtd-urdf2c): its tests.
.PHONY: test-quantcheck
test-quantcheck:
	@mkdir -p build/test-results
	@$(PYTHON) tests/quantcheck/run_tests.py build/test-results/quantcheck
TEST_STEPS += test-quantcheck
