# ppj - make serve: set up, build and serve; make test: set up, build and run every test.
# Both start from a fresh Debian 12 machine: system packages through scripts/install-deps.sh,
# Python packages into .venv, which this Makefile makes and fills itself.

SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
BUILD := build
JOBS ?= $(shell nproc)
# Headless runs: the Vulkan loader's display code asks for a runtime directory.
export XDG_RUNTIME_DIR ?= /tmp

CORE_SOURCES := $(shell find core bindings cmake -type f -not -name '*.pyc' 2>/dev/null) CMakeLists.txt $(wildcard bench/core/*.cpp bench/core/*.hpp bench/CMakeLists.txt)
# The C++ sources that .clang-format governs (make lint checks them, make format rewrites them).
CPP_SOURCES := $(shell find core bindings tests bench examples -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) 2>/dev/null | sort)
PY_SOURCES := $(shell find bindings service -name '*.py' -o -name '*.pyi' -o -name 'py.typed' 2>/dev/null) pyproject.toml

.PHONY: all deps deps-deploy build venv test test-cpp test-python test-container test-deploy serve bench lint format clean

all: build venv

deps:
	@bash scripts/install-deps.sh build test

# nginx, buildah, podman, runc, catatonit, debootstrap: the cache-tier and container tests (tests/deploy).
deps-deploy:
	@bash scripts/install-deps.sh deploy

$(BUILD)/build.ninja: CMakeLists.txt | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

# The virtual environment with ppj installed from this tree (rebuilt when a source changes).
$(VENV)/.ppj-installed: $(CORE_SOURCES) $(PY_SOURCES) | deps
	test -x $(VPY) || $(PYTHON) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip
	$(VPY) -m pip install -q -e '.[dev]'
	touch $@

venv: $(VENV)/.ppj-installed

test: lint test-cpp test-python test-container

test-cpp: build
	cd $(BUILD) && ctest --output-on-failure -j 1

# PPJ_REQUIRE_BROWSER: the explorer page's test fails, rather than skips, without chromium (the test group has it).
test-python: venv deps-deploy
	PPJ_REQUIRE_BROWSER=1 $(VPY) -m pytest

# install-deps.sh in a fresh Debian 12 container (under a minute once the base image exists), then the Dockerfile
# built with buildah and run with podman and runc (minutes: it compiles the core in the image).
test-container: venv deps-deploy
	PPJ_TEST_CONTAINER=1 $(VPY) -m pytest tests/deploy/test_fresh_install.py tests/deploy/test_container.py
	@cat build-deploy/container-build.json

# Only the deployment and reliability tests (nginx cache tier, load, bad input, faults, security).
test-deploy: venv deps-deploy
	$(VPY) -m pytest tests/deploy

# ruff (lint and format check) over every Python file, mypy (strict) over the packages ([tool.mypy] in
# pyproject.toml); `make format` rewrites the files.
lint: venv
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	clang-format --dry-run --Werror $(CPP_SOURCES)
	$(VENV)/bin/mypy

format: venv
	$(VENV)/bin/ruff format .
	clang-format -i $(CPP_SOURCES)

serve: venv
	$(VENV)/bin/ppj serve

bench: build venv
	$(VENV)/bin/ppj bench

clean:
	rm -rf $(BUILD) $(VENV)
