# The neuromuscular loop: two commands do everything on a fresh clone.
#   make demo   set up (venv, pinned packages, colcon build) and run the five forearm cases
#   make test   set up and run the whole test suite (what .ci/run calls)
#   make test-fast  the unit tests only (no node processes), about 2 minutes
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST

OPENSIM_VENV := .venv-opensim

.PHONY: setup build demo test test-fast bench bench-arm bench-wrap bench-cyl bench-floor bench-inprocess bench-xstep lock clean opensim-env

setup: $(STAMP) build

$(STAMP): requirements.lock
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.lock
	touch $(STAMP)

# from scratch every time (a few seconds): colcon never deletes an installed file whose source
# was moved or removed, and a stale body or scenario in install/ would shadow the new one
build: $(STAMP)
	rm -rf ros2_ws/build ros2_ws/install
	cd ros2_ws && source ../$(VENV)/bin/activate && \
	  colcon build --event-handlers console_cohesion- summary- 2>&1 | grep -v -i "deprecat\|^  \*\*\|^\s*$$\|setuptools\|easy_install\|SetuptoolsDeprecationWarning\|!!\|\*\*\*\*\*\*\*\*" || true
	@test -x ros2_ws/install/neuromuscular_bringup/lib/neuromuscular_bringup/nmloop || \
	  { echo "colcon build failed: see ros2_ws/log/latest_build"; exit 1; }
	@# the workspace's byte code, as pip writes the venv's: where PYTHONDONTWRITEBYTECODE is set
	@# (CI machines), every node process would otherwise compile its modules at each start
	@$(PY) -m compileall -q -j 0 ros2_ws/install ros2_ws/src > /dev/null
	@# the compiled kernels' on-disk cache, for the installed packages (nodes, nmloop) and the
	@# source tree (the unit tests): a first run pays no compile
	@source ros2_ws/install/setup.bash && $(PY) -m neuromuscular_common.kernels
	@PYTHONPATH=$$(ls -d $(CURDIR)/ros2_ws/src/*/ | tr '\n' ':') $(PY) -m neuromuscular_common.kernels

demo: setup
	scripts/demo

# both cores: a lock-step graph keeps about one busy at a time, so two test files run at once
# (pytest-xdist, whole files per worker: a file's shared runs stay in one process)
TEST_JOBS ?= 2
test: setup
	$(PY) -m pytest -q -n $(TEST_JOBS) --dist loadfile --durations=25 $(PYTEST_ARGS)

test-fast: setup
	$(PY) -m pytest -q -n $(TEST_JOBS) --dist loadfile -m "not graph" $(PYTEST_ARGS)

# every figure of benchmarks/README.md: the forearm at the issue's 1 ms step (graph, its floor,
# in process, relay rings), then each part's own target (run one alone with make bench-<part>)
bench: setup
	scripts/nmloop bench forearm --set arm_dynamics.step_size=0.001 \
	  --out benchmarks/results/forearm-1ms-$$(date +%Y%m%d).json > /dev/null
	$(MAKE) bench-xstep bench-inprocess bench-pace bench-growth bench-arm bench-wrap bench-cyl

# issue 7's arm benchmark: 1 s of 39 elastic-tendon MTUs, Thelen (case 1) and Millard (case 2)
bench-arm: setup
	for c in 1 2; do scripts/nmloop bench arm-bench --case $$c --duration 1 --repeats 3 --no-ring \
	  --out benchmarks/results/arm-bench-case$$c-$$(date +%Y%m%d).json > /dev/null || exit 1; done

# issue 9 part 5: cost per step against the number of muscles (2, 6, 39, a synthetic 100) and
# of node processes (benchmarks/README.md, "How cost grows"); ~3 min on a quiet 2-core machine
.PHONY: bench-growth
bench-growth: setup
	source ros2_ws/install/setup.bash && $(PY) benchmarks/cost_growth.py \
	  --out benchmarks/results/cost-growth-$$(date +%Y%m%d).json

# issue 9 part 3: paced lock-step, forearm case 1 unpaced and at --pace 1.0 and 0.25 (lag max/p99)
.PHONY: bench-pace
bench-pace: setup
	source $(VENV)/bin/activate && source ros2_ws/install/setup.bash && \
	  python benchmarks/paced_lag.py --out benchmarks/results/paced-lag-$$(date +%Y%m%d).json > /dev/null

# issue 7's exact shoulder wraps: path surrogate CPU time per call against the format-3 fit
# (polynomial + straight segments, commit e5dd7e9), interleaved
WRAP_BASELINE := e5dd7e9
bench-wrap: setup
	source ros2_ws/install/setup.bash && for m in macaque-arm limblab-monkey-arm; do \
	  git show $(WRAP_BASELINE):ros2_ws/src/muscle_model/muscle_model/data/paths/$$m.json > /tmp/nmloop-$$m-format3.json && \
	  $(PY) benchmarks/path_wraps.py --model $$m --baseline /tmp/nmloop-$$m-format3.json \
	  --out benchmarks/results/path-wraps-$$m-$$(date +%Y%m%d).json > /dev/null || exit 1; done

# issue 9: the forearm graph against its floor (the same message pattern, no model work),
# recorded and unrecorded: graph_over_floor_{recorded,unrecorded} in the JSON
bench-floor: setup
	scripts/nmloop bench forearm --floor-only --set arm_dynamics.step_size=0.001 \
	  --out benchmarks/results/floor-forearm-$$(date +%Y%m%d).json

# issue 9 item 4, the library path: run_inprocess of forearm case 1 (vs OpenSim's 0.039 s), the
# torso scenarios, arm-bench case 1 and arm-excitation (1 s) against the clock
bench-inprocess: setup
	source ros2_ws/install/setup.bash && $(PY) benchmarks/inprocess_speed.py \
	  --out benchmarks/results/inprocess-$$(date +%Y%m%d).json

# issue 9 part 2: every forearm and torso scenario's acceptance tests at each exchange step (in
# process) → results/exchange-step-<date>.json, then the graphs' real-time factor at the defaults
bench-xstep: setup
	source ros2_ws/install/setup.bash && \
	  $(PY) benchmarks/exchange_step.py --out benchmarks/results/exchange-step-$$(date +%Y%m%d).json
	scripts/nmloop bench forearm --no-ring --no-floor --duration 10 --out benchmarks/results/forearm-default-step-10s-$$(date +%Y%m%d).json > /dev/null
	for s in torso-3d torso-lyapunov; do scripts/nmloop bench $$s --no-ring --no-floor --duration 10 \
	  --out benchmarks/results/$$s-default-step-10s-$$(date +%Y%m%d).json > /dev/null || exit 1; done

# limblab's path surrogate with the biceps over all three wrap objects (path_multiwrap)
# against the fit before them (006817f: the biceps polynomial + their straight segments)
CYL_BASELINE := 006817f
bench-cyl: setup
	source ros2_ws/install/setup.bash && \
	  git show $(CYL_BASELINE):ros2_ws/src/muscle_model/muscle_model/data/paths/limblab-monkey-arm.json > /tmp/nmloop-limblab-before-multiwrap.json && \
	  $(PY) benchmarks/path_wraps.py --model limblab-monkey-arm --baseline /tmp/nmloop-limblab-before-multiwrap.json \
	  --out benchmarks/results/path-multiwrap-limblab-monkey-arm-$$(date +%Y%m%d).json > /dev/null

lock:
	$(PY) -m pip install --quiet --dry-run --ignore-installed --report /tmp/nmloop-lock.json -r requirements.in
	$(PY) scripts/write-lock /tmp/nmloop-lock.json requirements.lock

clean:
	rm -rf ros2_ws/build ros2_ws/install ros2_ws/log out

# OpenSim 4.6 in its own venv, only to generate reference data and fits that are committed
# (never a run-time or test-time dependency).
opensim-env: $(OPENSIM_VENV)/.installed

$(OPENSIM_VENV)/.installed:
	test -x $(OPENSIM_VENV)/bin/python || $(PYTHON) -m venv $(OPENSIM_VENV)
	$(OPENSIM_VENV)/bin/python -m pip install --quiet --disable-pip-version-check opensim==4.6 numpy
	touch $@

# issue 8's replay benchmark: the full replay of the 4.5 s generated task and of the real Vicon
# recording on the arm scaled to its subject (--body macaque-arm-pyomeca), in process (per
# stage) and as the graph (end to end, the plant's run, CPU per node): the task at the
# scenario's step (1 ms), the recording on the subject at 5 ms and the task at 5 ms (their
# accurate steps, bench-replay-xstep); ~10 min
.PHONY: bench-replay bench-replay-xstep
bench-replay: setup
	source ros2_ws/install/setup.bash && $(PY) benchmarks/replay_stages.py \
	  --bags macaque-reach-grasp-return --out benchmarks/results/replay-stages-$$(date +%Y%m%d).json
	source ros2_ws/install/setup.bash && $(PY) benchmarks/replay_stages.py \
	  --bags pyomeca-arm --body macaque-arm-pyomeca --set arm_dynamics.step_size=0.005 \
	  --out benchmarks/results/replay-stages-pyomeca-subject-5ms-$$(date +%Y%m%d).json
	source ros2_ws/install/setup.bash && $(PY) benchmarks/replay_stages.py \
	  --bags macaque-reach-grasp-return --set arm_dynamics.step_size=0.005 \
	  --out benchmarks/results/replay-stages-5ms-$$(date +%Y%m%d).json

# the replays' exchange step by accuracy (every marker bag at 0.5-20 ms, in process; ~15 min
# on 2 quiet cores)
bench-replay-xstep: setup
	source ros2_ws/install/setup.bash && $(PY) benchmarks/replay_exchange_step.py --jobs 2 \
	  --out benchmarks/results/replay-exchange-step-$$(date +%Y%m%d).json
	source ros2_ws/install/setup.bash && $(PY) benchmarks/replay_exchange_step.py --jobs 2 \
	  --bags pyomeca-arm --body macaque-arm-pyomeca --steps 0.5 1 2 5 10 \
	  --out benchmarks/results/replay-exchange-step-pyomeca-subject-$$(date +%Y%m%d).json

# issue 16: what carrying and checking the run id costs per message and per forearm step
.PHONY: bench-runid
bench-runid: setup
	source ros2_ws/install/setup.bash && $(PY) benchmarks/run_id_cost.py \
	  --out benchmarks/results/run-id-cost-$$(date +%Y%m%d).json
