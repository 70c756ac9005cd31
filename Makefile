# suspbench: every target works on a fresh clone; the venv is created on demand.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install test lint format bench fuzz reproduce search bound pareto roadtest-evidence clean

$(STAMP): pyproject.toml constraints.txt
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -c constraints.txt -e '.[dev,plot,dask]'  # constraints.txt: the versions the committed results were made with
	$(BIN)/python -c "from suspbench.physics.exact import warm_up; warm_up()"  # compile the kernel once
	touch $(STAMP)

install: $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 --dist loadfile

lint: $(STAMP)
	$(BIN)/ruff check src tests
	$(BIN)/ruff format --check src tests

format: $(STAMP)
	$(BIN)/ruff format src tests
	$(BIN)/ruff check --fix src tests

fuzz: $(STAMP)
	SUSPBENCH_FUZZ_EXAMPLES=1000 $(BIN)/python -m pytest -m fuzz tests

bench: $(STAMP)
	$(BIN)/suspbench bench

reproduce: $(STAMP)   # the paper's six networks by PSO and by DE (one study), then REPRODUCTION.md
	$(BIN)/suspbench optimise configs/paper.yaml --workers 2
	$(BIN)/suspbench report reproduction results/paper --out REPRODUCTION.md

search: $(STAMP)   # every network of the class, PSO and DE, their rechecks and the referee (one study)
	$(BIN)/suspbench optimise configs/search.yaml --workers 2 --quiet
	$(BIN)/suspbench report search results/search --out SEARCH.md

bound: $(STAMP)   # the positive-real bound over every passive network of a degree (one study), then BOUND.md
	$(BIN)/suspbench optimise configs/bound.yaml --workers 2 --quiet
	$(BIN)/suspbench report bound results/bound --out BOUND.md

pareto: $(STAMP)   # two-objective fronts of every strut against the tuned damper (one study), then PARETO.md
	$(BIN)/suspbench optimise configs/pareto.yaml --workers 2 --quiet
	$(BIN)/suspbench report pareto results/pareto --out PARETO.md

roadtest-evidence: $(STAMP)   # src/suspbench/data/roadtest_evidence.csv (3 x 400 virtual road tests)
	$(BIN)/python -c "from suspbench.roadtest import write_evidence; print(write_evidence())"

clean:
	rm -rf $(VENV) .pytest_cache build src/*.egg-info
