# transcend_lab: every target sets itself up; only Python 3.11+ is needed.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: setup test reproduce smoke lab bench bench-quick lint data clean test-browser dashboard

setup: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip 2>$(VENV)/pip.log || (cat $(VENV)/pip.log; exit 1)
	$(BIN)/python -m pip install --quiet -e ".[notebooks,dev,evaluate,browser]" 2>$(VENV)/pip.log || (cat $(VENV)/pip.log; exit 1)
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

## Every test: the import layers, unit tests, doctests in the package, each notebook
## in smoke mode, and (when /usr/bin/chromium exists) the real-browser suite tests/browser.
## TEST_WORKERS: pytest-xdist workers (CI has 2 cores; the notebooks' kernels and the
## browser are processes of their own, so two workers keep both busy). 0: one process.
TEST_WORKERS ?= 2
test: setup
	$(BIN)/lint-imports --no-cache
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadgroup

## Run all notebooks in full and write reports/ (executed notebook, HTML, PNG, metrics.json).
## Notebook 09 needs the SKAB files: --download fetches them into the data cache
## ($TRANSCEND_LAB_DATA, else pooch's user cache); offline, 09 is skipped with the reason.
reproduce: setup
	$(BIN)/transcend-lab reproduce --download

smoke: setup
	$(BIN)/transcend-lab reproduce --smoke --download

# --- teaching (issue 13): JupyterLab, the browser suite, the Voila dashboard ------------
# As root (a container, CI) Jupyter refuses to start without --allow-root.
ROOT_FLAG := $(shell [ "$$(id -u)" = 0 ] && echo --allow-root)
DASHBOARD := notebooks/dashboard/leak_dashboard.ipynb

## Open the notebooks in JupyterLab for teaching.
lab: setup
	$(BIN)/jupyter lab $(ROOT_FLAG) notebooks/

## Only the real-browser suite: JupyterLab and Voila in chromium (tests/browser).
test-browser: setup
	$(BIN)/python -m pytest -q -p no:cacheprovider tests/browser

## The large-leak / small-leak explorer as a Voila dashboard (http://localhost:8866;
## Voila, unlike JupyterLab, starts as root without a flag).
dashboard: setup
	$(BIN)/voila --no-browser $(DASHBOARD)
# --- end teaching ---------------------------------------------------------------------

$(VENV)/.bench-installed: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[notebooks,dev,evaluate,browser,bench]" 2>$(VENV)/pip.log || (cat $(VENV)/pip.log; exit 1)
	touch $@

bench: $(VENV)/.bench-installed
	$(BIN)/python -m bench

bench-quick: $(VENV)/.bench-installed
	$(BIN)/python -m bench --quick

lint: setup
	$(BIN)/python -m ruff check transcend_lab tests bench
	$(BIN)/lint-imports --no-cache

## Regenerate the recordings shipped in data/.
data: setup
	$(BIN)/transcend-lab simulate nominal -o data/nominal.csv
	$(BIN)/transcend-lab simulate large_leak -o data/large_leak.csv
	$(BIN)/transcend-lab simulate small_leak -o data/small_leak.csv

clean:
	rm -rf $(VENV) reports/*/ reports/index.html .pytest_cache
