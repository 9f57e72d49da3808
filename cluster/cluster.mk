# Slurm, included by the top-level Makefile. `LAUNCH=slurm` is short for
# LAUNCH=cluster/slurm-run: every stale state point becomes one Slurm job (cluster/README.md).
#   make -j64 fig2 SCALE=paper LAUNCH=slurm VDWGRAN_PARTITION=compute VDWGRAN_ACCOUNT=proj42
ifeq ($(strip $(LAUNCH)),slurm)
override LAUNCH := cluster/slurm-run
endif
# The launcher reads these from the environment; make passes command-line variables on.
export VDWGRAN_PARTITION VDWGRAN_ACCOUNT VDWGRAN_QOS VDWGRAN_TIME VDWGRAN_TIME_MAX VDWGRAN_NS \
  VDWGRAN_MEM VDWGRAN_SBATCH_ARGS VDWGRAN_SLURM_TEMPLATE VDWGRAN_SLURM_POLL

.PHONY: slurm-test slurm-help

# The `slurm` CTest test alone: a one-node Slurm on this machine (root), smoke figure through it.
slurm-test: build test-deps
	cd $(BUILD) && ctest --output-on-failure -L slurm

slurm-help:
	@echo "Slurm (cluster/README.md):"
	@echo "  make -j64 figN SCALE=paper LAUNCH=slurm   one Slurm job per stale state point;"
	@echo "      VDWGRAN_PARTITION=, VDWGRAN_ACCOUNT=, VDWGRAN_QOS=, VDWGRAN_TIME_MAX=1-00:00:00"
	@echo "  make estimate SCALE=paper                 core-hours of every figure"
	@echo "  make slurm-test                           the slurm test (one-node Slurm on localhost)"
