# Every program's command line from the outside (issue 15, item 6): --help and -h print a usage
# text on stdout and exit 0, an unknown option is one line on stderr and exit status 2, and none
# of it builds, boots or installs anything (tools/test-help: the built programs and every tool in
# tools/; bench-compare and RtdLogDecode only when built, make bench-compare, make lcm-jar).
#
#   make test-help   build the programs, run the check (one step of `make test`)

# Every fragment before this one (FRAGMENTS) has named its programs.
HELP_BINS = $(CTL_BIN) $(CTL_FI_BIN) $(SIM_BIN) $(SIM_LCM) $(LCM_SEND) $(RTD_DYN) $(URDF2C) $(QUANTCHECK) \
  $(B)/tools/ws-bytes $(CAN_BENCH) $(CTL_BENCH) $(SIM_BENCH) $(BENCH_BINS) $(OPCOUNT_BINS) \
  $(foreach n,$(model_names),$(B)/accuracy/eval-$(n)) $(call urdf_dyn,ur5) $(call urdf_dyn,double_pendulum) $(LCM_JAR)

.PHONY: test-help
test-help: $(HELP_BINS) ## every program's --help, -h and an unknown option, from the outside
	@tools/test-help $(B)
TEST_STEPS += test-help
