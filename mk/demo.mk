# The main job, the README's first command: rtd-ctl driving the simulated arm (tools/rtd-demo,
# see its header) over vcan, recorded on LCM and plotted with the matplotlib venv of mk/lcm.mk.
#
#   make demo [DEMO_ARGS=...]   builds what is missing, installs what the machine lacks

.PHONY: demo
demo: deps $(SIM_BIN) $(CTL_BIN) $(LCM_VENV)/.ok $(SIM_LCM) $(LCM_GEN)/python/.ok ## the controller driving the simulated arm (the main job)
	@tools/rtd-demo --python $(LCM_VENV)/bin/python $(DEMO_ARGS)
