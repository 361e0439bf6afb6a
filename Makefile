# The two commands of the README: `make run` and `make test`. Each creates (or reuses) .venv and installs the
# pinned versions of requirements/all.txt (so tests run against the lock CI and the Docker image use).
# After changing a dependency in pyproject.toml, run `make lock` and commit requirements/.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
LOCK   := requirements/all.txt
UV     := uv==0.13.8
COMPILE = $(BIN)/uv pip compile pyproject.toml --universal --python-version 3.11 --quiet

.PHONY: run test chat bench lock clean

$(STAMP): pyproject.toml $(LOCK)
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r $(LOCK)
	$(BIN)/python -m pip install --quiet --no-deps -e .
	@touch $(STAMP)

run: $(STAMP)
	SOCIALDM_DEV=1 $(BIN)/socialdm serve

chat: $(STAMP)
	$(BIN)/socialdm chat

test: $(STAMP)
	$(BIN)/python -m pytest -q $(PYTEST_ARGS)

bench: $(STAMP)
	$(BIN)/python bench/turn.py

# requirements/all.txt: the dependencies, every extra and the dev tools (make test); requirements/server.txt: the
# dependencies alone, what the server needs (the Dockerfile), at the same versions. Both for any platform, CPython
# 3.11 and newer.
lock:
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet '$(UV)'
	$(COMPILE) --all-extras -o requirements/all.txt
	$(COMPILE) -c requirements/all.txt -o requirements/server.txt

clean:
	rm -rf $(VENV) build *.egg-info
