# The two commands of the README: `make demo` and `make test`.
# Each sets up what it needs: system libraries (apt-get, where missing), a
# virtual environment in .venv and the Python packages.

PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup demo test api lint format bench agreement clean

setup: $(STAMP)

$(STAMP): pyproject.toml scripts/system-deps.sh
	bash scripts/system-deps.sh
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,dask]'
	touch $(STAMP)

demo: $(STAMP)
	mkdir -p out
	$(BIN)/glsl-fixedfunc render scenes/gold_sphere.toml -o out/gold_sphere.png
	@echo "wrote out/gold_sphere.png"

test: $(STAMP)
	$(BIN)/python -m pytest -q

# The API reference, from the docstrings (pdoc, in the test extra): build/api/index.html
api: $(STAMP)
	$(BIN)/python scripts/api_docs.py build/api

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

bench: $(STAMP)
	$(BIN)/glsl-fixedfunc bench --out bench-out

agreement: $(STAMP)
	$(BIN)/glsl-fixedfunc agreement --out docs/agreement.md

clean:
	rm -rf out build dist .pytest_cache
