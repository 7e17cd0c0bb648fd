# A user's robot against Pinocchio (tools/rtd-compare), and every robot of example-robot-data
# (tools/rtd-survey). Reports, not tests: the figures are for the reader.
#
#   make compare URDF=FILE [LOCK=J[=V],...] [TIP=LINK] [STATES=N]
#       rnea, gravity, crba, aba and fk of the double build's rtd-dyn (loading FILE at run time)
#       against Pinocchio over random states within the limits, with the joint mapping it used
#   make compare-all [STATES=N]
#       every URDF of example-robot-data: loaded or refused (and why), the largest error per
#       algorithm; the table in build/compare/example-robot-data.md
#
# Both install Pinocchio in the project's virtual environment first (mk/urdf.mk), and always
# compare the f64 build, whatever SCALAR is.

COMPARE_DYN := build/f64/rtd-dyn
STATES ?= 200

.PHONY: compare compare-all compare-dyn
compare-dyn:
	$(Q)$(MAKE) --no-print-directory SCALAR=f64 SAN=0 CC=$(CC) $(COMPARE_DYN)

compare: build/venv-pin/.installed compare-dyn ## a robot against Pinocchio: URDF=FILE [LOCK= TIP= STATES=]
	$(if $(URDF),,@echo "usage: make compare URDF=FILE [LOCK=J[=V],...] [TIP=LINK] [STATES=N]" >&2; exit 2)
	$(Q)$(URDF_VENV_PY) tools/rtd-compare --dyn $(COMPARE_DYN) --states $(STATES) \
	  $(if $(LOCK),--lock '$(LOCK)') $(if $(TIP),--tip '$(TIP)') '$(URDF)'

compare-all: build/venv-pin/.installed compare-dyn ## every robot of example-robot-data against Pinocchio
	@mkdir -p build/compare
	$(Q)$(URDF_VENV_PY) tools/rtd-survey --dyn $(COMPARE_DYN) --states $(if $(filter command line,$(origin STATES)),$(STATES),50) \
	  --out build/compare/example-robot-data.md $(ERD_ROBOTS)
