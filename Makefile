# Two commands on a fresh machine: `make demo` renders the bundled face saying a sentence,
# `make test` runs the tests. Both install what they need into .venv first.
PYTHON ?= python3
VENV := .venv
TEXT ?= Welcome to here. I am the default face of snhc-gl, speaking the paper's sentence.

# The main job's needs and the natural voice (`demo`); everything the tests use (`install`).
$(VENV)/.natural: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet ".[natural]"
	touch $@

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet ".[test]"
	touch $(VENV)/.natural $@

install: $(VENV)/.installed

demo: $(VENV)/.natural
	$(VENV)/bin/snhc-gl say "$(TEXT)" -o welcome.mp4 --trace welcome.json
	@echo "wrote welcome.mp4 and welcome.json"

test: install
	$(VENV)/bin/pip install --quiet --no-deps --force-reinstall .
	# not `python -m`: the installed wheel is what is tested; two workers, a test file each
	$(VENV)/bin/pytest -q -n 2 --dist loadfile --durations=15

# The fast subset for the edit-test loop (no browser, cluster, process per case, window or
# long run): at most a minute on 2 cores. `make test` runs everything.
check: install
	# the source tree itself, not a reinstalled wheel: nothing to wait for between edits
	PYTHONPATH=. $(VENV)/bin/pytest -q -n 2 -m "not (browser or cluster or process or window or long)" \
		--durations=5

bench: install
	$(VENV)/bin/python bench/render_bench.py
	$(VENV)/bin/python bench/say_bench.py
	$(VENV)/bin/python bench/ttp_eval.py
	$(VENV)/bin/python bench/stream_bench.py
	$(VENV)/bin/python bench/preview_bench.py
	$(VENV)/bin/python bench/soak_bench.py
	$(VENV)/bin/python bench/align_bench.py
	$(VENV)/bin/python bench/batch_bench.py
	$(VENV)/bin/python bench/head_bench.py
	$(VENV)/bin/python bench/lips_bench.py
	$(VENV)/bin/python bench/prosody_bench.py
	$(VENV)/bin/python bench/voice_bench.py
	$(VENV)/bin/python bench/studio_bench.py

.PHONY: install demo check test bench
