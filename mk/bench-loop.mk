# Issue 14, item 4: the loop's highest sustained rate and the simulator's real-time factor.
# Reports, never tests (not in TEST_STEPS): they measure this machine's wall clock, which on a
# shared 2-vCPU VM says as much about the other work on it as about the code; every line carries
# the load average it was measured under.
#
#   make bench-sim    rtd-sim's real-time factor (simulated s per wall s) for UR5 at a 10 kHz
#                     integration step, the plant alone and with the drives and frames
#                     (tools/bench-sim/bench-sim.c; BENCH_SIM_ARGS, e.g. --seconds 5)
#   make bench-loop   bench-sim, then tools/bench-loop: the highest rate rtd-ctl holds with zero
#                     overruns (its own count) and the arm running, over vcan against rtd-sim
#                     (tools/vcan-run's harness) and over LCM against rtd-sim-lcm (a namespace of
#                     its own), a ladder of short runs then the best confirmed for 60 s
#                     (BENCH_LOOP_ARGS, e.g. '--short 3 --confirm 10' for a quick run)

SIM_BENCH := $(B)/bench/bench-sim
$(SIM_BENCH): tools/bench-sim/bench-sim.c $(B)/obj/sim/sim_config.o $(SIM_LIB) $(B)/ctl/models.o $(CTL_MODEL_OBJS) $(CTL_HOST_LIB) $(CTL_URDF_LIB) $(CAN_LIB) $(LIB)
	@mkdir -p $(dir $@)
	@echo '  LD      $@'
	$(Q)$(CC) $(APP_CFLAGS) -I. $(filter %.c %.o %.a,$^) -o $@ $(CTL_URDF_LDLIBS) $(LDLIBS)

.PHONY: bench-sim bench-loop
bench-sim: $(SIM_BENCH) | build/robots ## rtd-sim's real-time factor for UR5 (a report)
	@echo "command: $(SIM_BENCH) $(BENCH_SIM_ARGS)"
	@$(SIM_BENCH) $(BENCH_SIM_ARGS)

bench-loop: bench-sim $(CTL_BIN) $(SIM_BIN) $(SIM_LCM) | deps ## the highest rate rtd-ctl holds, over vcan and LCM (a report)
	@echo "command: B=$(B) tools/bench-loop/bench-loop $(BENCH_LOOP_ARGS)"
	@B=$(B) tools/bench-loop/bench-loop $(BENCH_LOOP_ARGS)
