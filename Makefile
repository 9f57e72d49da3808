# vdwgran: build, test and rebuild the paper's figures.
#   make demo    install what is missing, build, rebuild one figure at the default scale
#   make test    install what is missing, build, run the whole CTest suite
#   make help    everything else
PYTHON ?= /usr/bin/python3
BUILD  ?= build
JOBS   ?= $(shell nproc 2>/dev/null || echo 2)
SCALE  ?= quick
LAUNCH ?=
VDWGRAN := $(BUILD)/vdwgran

DEBIAN_PACKAGES := cmake g++ make git pkg-config libeigen3-dev libhdf5-dev libgsl-dev libtomlplusplus-dev \
  libcli11-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev python3-h5py python3-matplotlib \
  python3-numpy python3-scipy hdf5-tools clang-14 libclang-rt-14-dev python3-ase python3-mdanalysis

# What `make test` needs beyond the build: a one-node Slurm for slurm.smoke (tests/slurm/),
# clang-format for style.clang_format (tests/style/).
TEST_PACKAGES := slurm-wlm munge clang-format-14

.PHONY: all deps test-deps build test demo help clean bench bench-peer peer-deps speed-vs-error
all: build

# $(call install_missing,PACKAGES): installs those of the Debian packages that are missing
# (needs root or sudo); does nothing when all are there.
define install_missing
@missing=$$(for p in $(1); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed' || echo $$p; done); \
if [ -n "$$missing" ]; then \
  echo "installing:$$missing"; \
  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
fi
endef

deps:
	$(call install_missing,$(DEBIAN_PACKAGES))

test-deps:
	$(call install_missing,$(TEST_PACKAGES))

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j$(JOBS)

test: build test-deps
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

clean:
	rm -rf $(BUILD)

# ns per particle-step of the benchmark scenes, 1 and 2 threads (medians of BENCH_REPS runs).
BENCH_REPS ?= 5
BENCH_ONLY ?=
bench: build
	$(PYTHON) bench/report.py $(BUILD)/bench/bench_step $(BENCH_REPS) '$(BENCH_ONLY)'

# The bench scenes (the two dilute gases and the coexistence state) in vdwgran and in Debian's
# LAMMPS with the same model, one core (BENCH_CORE), medians of BENCH_REPS runs, and the ratio;
# PEER_CHECK=1 first compares the two models (restitutions, 200 steps of the coexistence state).
BENCH_CORE ?= 0
PEER_CHECK ?=
peer-deps:
	$(call install_missing,lammps)
bench-peer: build peer-deps
	$(PYTHON) bench/peer.py --build $(BUILD) --reps $(BENCH_REPS) --core $(BENCH_CORE) $(if $(PEER_CHECK),--check)

# Error against cost for dt = 5e-7 .. 2e-5 s and both vdW laws (about 15 minutes here).
speed-vs-error: build
	$(PYTHON) bench/speed_vs_error.py --build $(BUILD)

# ParaView (Debian's, headless under Xvfb) opens the XDMF sidecar of a short run, analysed, and
# saves a picture coloured by q6: $(BUILD)/paraview-run/snapshot.png. Not part of make test
# (ParaView is a large install); docs/INTERFACE.md shows one such picture of a PC-gas plug.
PARAVIEW_PACKAGES := paraview xvfb xauth
PARAVIEW_RUN := $(BUILD)/paraview-run
.PHONY: paraview-check
paraview-check: build
	$(call install_missing,$(PARAVIEW_PACKAGES))
	rm -rf $(PARAVIEW_RUN)
	$(VDWGRAN) run sim/scenes/demo.toml -o $(PARAVIEW_RUN) -q --set run.steps=4000 --set run.snapshot_every=1000
	$(VDWGRAN) analyze $(PARAVIEW_RUN) -q --frames 0:
	$(VDWGRAN) export $(PARAVIEW_RUN) --format xdmf
	@for try in 1 2 3; do \
	  xvfb-run -a -s "-screen 0 1280x800x24" pvpython tests/interface/paraview_snapshot.py \
	    $(PARAVIEW_RUN)/traj.xdmf $(PARAVIEW_RUN)/snapshot.png > $(PARAVIEW_RUN)/paraview.log 2>&1 \
	    && { grep '^paraview_snapshot: ' $(PARAVIEW_RUN)/paraview.log; exit 0; }; \
	  grep -q 'bad X server connection' $(PARAVIEW_RUN)/paraview.log || break; \
	  echo "paraview-check: Xvfb was not ready (try $$try of 3)"; \
	done; cat $(PARAVIEW_RUN)/paraview.log; exit 1

help:
	@echo "make demo                 install, build, rebuild one figure at the default scale"
	@echo "make test                 install, build, run all tests (CTest)"
	@echo "make bench                ns per particle-step of the benchmark scenes, 1 and 2 threads"
	@echo "make bench-peer           the bench scenes in vdwgran and LAMMPS (same model), one core, and the ratio"
	@echo "make speed-vs-error       error against cost for dt 5e-7 .. 2e-5 s -> paper/figures/speed_vs_error.png"
	@echo "make paraview-check       ParaView (headless) opens a short run's XDMF sidecar -> $(BUILD)/paraview-run/snapshot.png"
	@echo "make build | deps | test-deps | clean"
	@echo "variables: PYTHON, BUILD, JOBS, BENCH_REPS, BENCH_ONLY (make bench), BENCH_CORE, PEER_CHECK=1 (make bench-peer)"
	@$(MAKE) --no-print-directory pipeline-help
	@$(MAKE) --no-print-directory slurm-help

# The figure pipeline (fig1..fig7, figures, check, log, estimate) and the demo live in paper/.
include paper/pipeline.mk
# Slurm: LAUNCH=slurm, make slurm-test, make slurm-help (cluster/README.md).
include cluster/cluster.mk
