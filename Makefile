# Every target creates the local virtualenv first if it is missing (or older than pyproject.toml).
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test test-slow bench lint clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	# torch first and pinned: this CPU build is on the project's machines; an unpinned torch pulls a multi-GB CUDA build.
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet -e ".[test,bench]"
	touch $(STAMP)

demo: $(STAMP)
	$(PY) examples/pendulum_demo.py --timesteps 4000 --seeds 0 1 2 --eval-episodes 10 --out runs/demo

test: $(STAMP)
	$(PY) -m pytest -q

test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow

bench: $(STAMP)
	$(PY) benchmarks/bench_planner.py --repeats 200
	$(PY) benchmarks/bench_mujoco.py --repeats 20
	$(PY) benchmarks/bench_mujoco.py --repeats 3 --rounds 3 --states 64
	$(PY) benchmarks/bench_mujoco.py --env MPQ/BallInCupSparse-v1 --samples 36 --horizon 4 --repeats 20
	$(PY) benchmarks/bench_mujoco.py --env MPQ/BallInCupSparse-v1 --samples 36 --horizon 4 --repeats 20 --dynamics true
	$(PY) benchmarks/bench_mujoco.py --env MPQ/BallInCupSparse-v1 --samples 36 --horizon 4 --states 64 --repeats 10
	$(PY) benchmarks/bench_mujoco.py --env MPQ/BallInCupSparse-v1 --samples 36 --horizon 4 --states 64 --repeats 10 --max-model-copies 256
	$(PY) benchmarks/bench_mujoco.py --env MPQ/BallInCupSparse-v1 --samples 36 --horizon 4 --repeats 20 --redraw-fraction 0.1
	$(PY) benchmarks/bench_mujoco.py --env MPQ/BallInCupSparse-v1 --samples 36 --horizon 4 --states 64 --repeats 10 --redraw-fraction 0.1
	$(PY) benchmarks/bench_mujoco.py --env MPQ/FetchPushBlock-v0 --samples 36 --horizon 10 --repeats 3
	$(PY) benchmarks/bench_mujoco.py --env MPQ/FetchPushBlock-v0 --samples 36 --horizon 10 --states 64 --repeats 1 --rounds 1
	$(PY) benchmarks/bench_mujoco.py --env MPQ/FrankaDrawerOpen-v1 --samples 36 --horizon 10 --repeats 10
	$(PY) benchmarks/bench_mujoco.py --env MPQ/FrankaDrawerOpen-v1 --samples 36 --horizon 10 --states 64 --repeats 1 --rounds 1

lint: $(STAMP)
	$(PY) -m ruff check sb3_mpq envs tests examples benchmarks
	$(PY) -m ruff format --check sb3_mpq envs tests examples benchmarks

clean:
	rm -rf $(VENV) runs .pytest_cache
