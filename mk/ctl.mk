# The control loop: rtd-ctl (src/app, src/linux), its coverage report and its benchmark.
#
#   make coverage    branch coverage of the control files by the unit tests (gcc --coverage,
#                    gcov -b): every test runs against one set of instrumented objects, so the
#                    counts add up; annotated sources in build/coverage/*.gcov
#   make bench-ctl   compute time per period of the control step (p50, p99): a report

COV_DIR := build/coverage
COV_FILES := src/core/supervisor.c src/core/control.c src/core/limits.c src/core/traj.c src/core/tstats.c
COV_OTHER := src/core/dynamics.c src/core/model.c src/core/inertia.c $(wildcard src/models/*.c)
COV_TESTS := $(wildcard $(patsubst %,tests/test_%.c,supervisor ctl limits traj tstats))

.PHONY: coverage
coverage: deps
	@rm -rf $(COV_DIR) && mkdir -p $(COV_DIR)/obj
	@for f in $(COV_FILES); do \
	  $(CC) -std=gnu11 -O0 -g --coverage -DRTD_SCALAR_F64=1 -Iinclude -c $$f -o $(COV_DIR)/obj/$$(basename $$f .c).o || exit 1; \
	done
	@for t in $(COV_TESTS); do \
	  n=$$(basename $$t .c); \
	  $(CC) -std=gnu11 -O0 -g --coverage -DRTD_SCALAR_F64=1 -Iinclude -Itests/support $$t tests/support/rtd_test.c \
	    $(COV_DIR)/obj/*.o $(COV_OTHER) -o $(COV_DIR)/$$n -lcmocka -lm || exit 1; \
	  CMOCKA_MESSAGE_OUTPUT=stdout RTD_SEED=1 $(COV_DIR)/$$n >$(COV_DIR)/$$n.log 2>&1 || { cat $(COV_DIR)/$$n.log; exit 1; }; \
	done
	@cd $(COV_DIR) && for f in $(COV_FILES); do \
	  (cd ../.. && gcov -b -o $(COV_DIR)/obj $$f) 2>/dev/null | \
	  awk -v f="$$f" '/^File/ { on = index($$0, f) > 0 } on && /executed|Taken/ { print "  " f ": " $$0 }'; \
	  mv ../../*.gcov . 2>/dev/null; \
	done
