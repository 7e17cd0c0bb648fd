# The Python tools' package (tools/rtdtools/: one module per tool, the commands in tools/ are thin
# wrappers) tested by unittest (tests/tools/), with the standard library alone.
#
#   make test-tools   one step of `make test`

.PHONY: test-tools
test-tools: ## the Python tools' modules, by unittest
	@mkdir -p build/test-results
	@$(PYTHON) -W error::ResourceWarning tests/tools/test_rtdtools.py build/test-results/tools
TEST_STEPS += test-tools
