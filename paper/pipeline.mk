# The figure pipeline, included by the top-level Makefile (which sets PYTHON, BUILD, SCALE,
# LAUNCH, RERUN, REANALYSE, VDWGRAN). Each figure target expands its sweep into state points
# keyed by the simulator's scene hash, writes make rules for them ($(PIPE_DIR)/TARGET.mk, or
# fig7+fig2.mk for `make fig7 fig2`) and runs those: only stale state points are simulated,
# only stale figures are drawn, two at a time with -j2.
# paper/README.md explains the layout; paper/pipeline/generate.py the staleness rules.

PAPER_DIR ?= paper
DATA_DIR  ?= $(or $(VDWGRAN_DATA),data)
FIG_DIR   ?= $(PAPER_DIR)/figures
PIPE_DIR  ?= $(BUILD)/pipeline
HSHIFT    ?=
THREADS   ?= 1
RERUN     ?=
REANALYSE ?=
CHECK_JOBS ?= 2

FIGURE_TARGETS := fig1 fig2 fig3 fig4 fig5 fig6 fig7
# The crystallization search (paper/search/), the time step against it (paper/timestep/) and
# against the growth of a crystal from shared states (paper/growth/), the box width against it
# (paper/width/), the run length (paper/duration/): drawn like figures, never part of `figures`.
SEARCH_TARGETS := search timestep growth width duration
# They run at SCALE=long unless SCALE is given on the command line.
search timestep growth width duration: SCALE = long
PIPELINE = $(PYTHON) paper/pipeline/main.py --paper $(PAPER_DIR) --data $(DATA_DIR) \
  --figures $(FIG_DIR) --pipe $(PIPE_DIR) --vdwgran $(VDWGRAN) --launch '$(LAUNCH)' \
  --threads $(THREADS)
rerun_flag = $(if $(filter-out 0 no false,$(RERUN)),--rerun)
reanalyse_flag = $(if $(filter-out 0 no false,$(REANALYSE)),--reanalyse)

.PHONY: $(FIGURE_TARGETS) $(SEARCH_TARGETS) figures check log progress estimate demo pipeline-help

$(VDWGRAN):
	$(MAKE) build

# $(call figure_graph,NAME,FIGURES): the make rules of FIGURES in $(PIPE_DIR)/NAME.mk, then run.
define figure_graph
	@$(PIPELINE) generate --scale $(SCALE) --hshift '$(HSHIFT)' $(rerun_flag) $(reanalyse_flag) \
	  -o $(PIPE_DIR)/$(1).mk $(2)
	@+$(MAKE) --no-print-directory -f $(PIPE_DIR)/$(1).mk all
endef

# Two or more figures named at once (`make -j2 fig7 fig2`) are one make graph, as `figures` is:
# a state point they share is one job, so no job slot waits on a run that the other figure's
# make holds under its lock (a core idle for the length of that run).
FIGURE_GOALS := $(filter $(FIGURE_TARGETS),$(MAKECMDGOALS))
empty :=
GOALS_GRAPH := $(subst $(empty) $(empty),+,$(FIGURE_GOALS))

ifneq ($(filter estimate,$(MAKECMDGOALS)),)
# `make estimate SCALE=paper fig2`: the figure names only choose what to estimate.
$(FIGURE_TARGETS) $(SEARCH_TARGETS) figures: estimate ; @:
else ifneq ($(word 2,$(FIGURE_GOALS)),)
$(FIGURE_GOALS): figure-goals ; @:
.PHONY: figure-goals
figure-goals: $(VDWGRAN)
	$(call figure_graph,$(GOALS_GRAPH),$(FIGURE_GOALS))
$(filter-out $(FIGURE_GOALS),$(FIGURE_TARGETS)) $(SEARCH_TARGETS) figures: $(VDWGRAN)
	$(call figure_graph,$@,$(if $(filter figures,$@),$(FIGURE_TARGETS),$@))
else
$(FIGURE_TARGETS) $(SEARCH_TARGETS) figures: $(VDWGRAN)
	$(call figure_graph,$@,$(if $(filter figures,$@),$(FIGURE_TARGETS),$@))
endif

check: $(VDWGRAN)
	@$(PIPELINE) check --jobs $(CHECK_JOBS)

log:
	@$(PIPELINE) log $(if $(LAST),--last $(LAST))

# The runs under way or cut off in DATA_DIR/runs: last checkpoint, pace, ETA.
progress:
	@$(PIPELINE) progress

# Core-hours per figure at SCALE from N x steps x the median measured ns per particle-step.
estimate: $(VDWGRAN)
	@$(PIPELINE) estimate --scale $(SCALE) $(if $(NS),--ns $(NS)) $(filter $(FIGURE_TARGETS) $(SEARCH_TARGETS),$(MAKECMDGOALS))

# Fig. 1 at the default scale (quick), recomputed: three state points, two at a time.
demo: build
	$(MAKE) --no-print-directory -j2 fig1 RERUN=1

pipeline-help:
	@echo "Figures (paper/README.md says what each reproduces):"
	@echo "  make fig1 .. fig7        one figure -> paper/figures/figN.{pdf,png,prov.json}"
	@echo "  make figures             all seven (make -j2 figures: two simulations at a time)"
	@echo "  make -j2 search          the crystallization search (paper/search/): 30 s runs,"
	@echo "                           crystalline fraction and solid clusters over time"
	@echo "  make reproduction-checks the side claims of paper/checks/checks.toml -> paper/figures/checks.*"
	@echo "  make steadiness          observables over time of the Fig. 3/4 and checks runs"
	@echo "  make thresholds          phase sequence and thresholds along the Fig. 3/4 paths"
	@echo "  make demo                build, then recompute Fig. 1 at SCALE=quick"
	@echo "  make check               rerun the smoke state points, compare with data/results"
	@echo "  make log [LAST=20]       the event log data/events.jsonl, readable"
	@echo "  make progress            the runs under way or cut off: step, pace, ETA; their figures' time left"
	@echo "  make estimate [NS=60]    core-hours per figure at SCALE (paper: the full sweeps), and"
	@echo "                           of the points left to run (no committed result yet)"
	@echo "Variables:"
	@echo "  SCALE=smoke|quick|paper  sizes and lengths (paper/scales.toml); default quick"
	@echo "  RERUN=1                  recompute every state point instead of using data/results"
	@echo "  REANALYSE=1              analyse every run kept in DATA_DIR/runs again and remake"
	@echo "                           its result (after a change to the analysis)"
	@echo "  HSHIFT='energy 3.125e5 3.125e6 paper-printed'"
	@echo "                           sweep the H_shift readings too: one figure per value,"
	@echo "                           paper/figures/figN-hshift-VALUE.*"
	@echo "  LAUNCH='srun -n1 -c2'    prefix for every simulation command; THREADS=1 per run"
	@echo "  DATA_DIR=data (or VDWGRAN_DATA), PAPER_DIR=paper, FIG_DIR, PIPE_DIR=build/pipeline"

# The paper's side claims (paper/checks/checks.toml) at quick scale: stale runs only, two at a
# time; results in DATA_DIR/results/checks, figure FIG_DIR/checks.{png,pdf}.
.PHONY: reproduction-checks
reproduction-checks: $(VDWGRAN)
	@$(PYTHON) paper/checks/run.py --paper $(PAPER_DIR) --data $(DATA_DIR) --pipe $(PIPE_DIR) \
	  --figures $(FIG_DIR) --vdwgran $(VDWGRAN) --launch '$(LAUNCH)' --jobs $(CHECK_JOBS) --scale $(SCALE) \
	  $(rerun_flag)

# Observables over the whole of each Fig. 3 / Fig. 4 / checks run at SCALE (every frame, from
# the run directories present; committed in DATA_DIR/results/steadiness.json) -> FIG_DIR/steadiness.*
.PHONY: steadiness
steadiness: $(VDWGRAN)
	@$(PYTHON) paper/checks/steadiness.py --data $(DATA_DIR) --vdwgran $(VDWGRAN) --figures $(FIG_DIR) \
	  --scale $(SCALE)

# The phase sequence and thresholds along the Fig. 3 / Fig. 4 paths at SCALE, from the
# committed results -> DATA_DIR/results/thresholds.json and a table (paper/REPRODUCTION.md).
.PHONY: thresholds
thresholds: $(VDWGRAN)
	@$(PYTHON) paper/checks/thresholds.py --data $(DATA_DIR) --paper $(PAPER_DIR) --vdwgran $(VDWGRAN) \
	  --scale $(SCALE) --markdown
