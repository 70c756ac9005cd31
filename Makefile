# suspbench: every target works on a fresh clone; the venv is created on demand.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install test lint format bench fuzz reproduce search bound roadtest-evidence clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev,plot,dask]'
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

reproduce: $(STAMP)
	$(BIN)/suspbench optimise configs/paper.yaml --workers 2
	$(BIN)/suspbench optimise configs/paper_de.yaml --workers 2 --quiet
	$(BIN)/suspbench report reproduction results/paper --crosscheck results/paper_de --search results/search --search-recheck results/search_recheck --search-recheck results/search_recheck2 --search-crosscheck results/search_de --search-crosscheck results/search_de_recheck --search-crosscheck results/search_de_recheck2 --search-bound results/pr_bound --search-bound results/pr_bound_seeds --search-bound results/pr_bound_budget --search-bound results/pr_bound_multistart --search-bound results/pr_bound_nested --search-bound results/pr_bound_network_seeds --search-bound results/pr_bound_network_nested --search-bound results/pr_bound_network_nested_budget --search-bound results/pr_bound_network_resonance --search-bound results/pr_bound_network_guarded --search-bound results/pr_bound_network_seeds_guarded --out REPRODUCTION.md

search: $(STAMP)
	$(BIN)/suspbench optimise configs/search.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/search_de.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/search_recheck.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/search_de_recheck.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/search_recheck2.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/search_de_recheck2.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/search_multistart.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/search_multistart2.yaml --workers 2 --quiet
	$(BIN)/suspbench report search results/search --recheck results/search_recheck --recheck results/search_recheck2 --crosscheck results/search_de --crosscheck results/search_de_recheck --crosscheck results/search_de_recheck2 --third results/search_multistart --third results/search_multistart2 --bound results/pr_bound --bound results/pr_bound_seeds --bound results/pr_bound_budget --bound results/pr_bound_multistart --bound results/pr_bound_nested --bound results/pr_bound_network_seeds --bound results/pr_bound_network_nested --bound results/pr_bound_network_nested_budget --bound results/pr_bound_network_resonance --bound results/pr_bound_network_guarded --bound results/pr_bound_network_seeds_guarded --out SEARCH.md

bound: $(STAMP)   # the positive-real bound (results/pr_bound and its other seeds, read by `make search`)
	$(BIN)/suspbench optimise configs/pr_bound.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/pr_bound_seeds.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/pr_bound_budget.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/pr_bound_multistart.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/pr_bound_nested.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/pr_bound_network_seeds.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/pr_bound_network_nested.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/pr_bound_network_nested_budget.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/pr_bound_network_resonance.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/pr_bound_network_guarded.yaml --workers 2 --quiet
	$(BIN)/suspbench optimise configs/pr_bound_network_seeds_guarded.yaml --workers 2 --quiet

roadtest-evidence: $(STAMP)   # src/suspbench/data/roadtest_evidence.csv (3 x 400 virtual road tests)
	$(BIN)/python -c "from suspbench.report.roadtest import write_evidence; print(write_evidence())"

clean:
	rm -rf $(VENV) .pytest_cache build src/*.egg-info
