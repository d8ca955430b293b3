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

WHEEL_DIR := build-wheel
# Debian 12's glibc (2.36): the oldest system the wheel is built for is the one it is built on.
WHEEL_PLAT := manylinux_2_36_x86_64

.PHONY: all deps deps-deploy build venv wheel test test-cpp test-python test-http-coverage test-container test-deploy serve bench lint format clean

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

# A binary wheel of this tree for the venv's CPython (3.11 on Debian 12): built by pip through scikit-build-core in its
# own build tree, then repaired and checked by auditwheel (patchelf) as $(WHEEL_PLAT):
# $(WHEEL_DIR)/wheelhouse/ppj-<version>-cp311-cp311-$(WHEEL_PLAT).whl. The core (and the benchmark program in the
# wheel) open the Vulkan loader at run time, so nothing of Vulkan is linked and the wheel needs no library beyond the
# manylinux set (auditwheel show says which it uses).
wheel: venv
	rm -rf $(WHEEL_DIR)/dist $(WHEEL_DIR)/wheelhouse
	$(VPY) -m pip wheel --no-deps -w $(WHEEL_DIR)/dist -C build-dir=$(WHEEL_DIR)/build .
	$(VENV)/bin/auditwheel repair --plat $(WHEEL_PLAT) --only-plat -w $(WHEEL_DIR)/wheelhouse $(WHEEL_DIR)/dist/ppj-*.whl
	$(VENV)/bin/auditwheel show $(WHEEL_DIR)/wheelhouse/ppj-*.whl
	@ls -l $(WHEEL_DIR)/wheelhouse/

test: lint test-cpp test-python test-container

test-cpp: build
	cd $(BUILD) && ctest --output-on-failure -j 1

# PPJ_REQUIRE_BROWSER: the explorer page's test fails, rather than skips, without chromium (the test group has it).
test-python: venv deps-deploy test-http-coverage
	PPJ_REQUIRE_BROWSER=1 $(VPY) -m pytest

# The HTTP layer's in-process tests (fake transport and clock, and the short fuzz run) under coverage.py: the branch
# coverage of protocol.py and exchange.py by these alone must be at least 95% (serving.py is the live tests').
HTTP_UNIT_TESTS = tests/service/test_http_unit.py tests/service/test_http_exchange.py \
	tests/service/test_http_musts.py tests/service/test_http_fuzz.py
test-http-coverage: venv
	mkdir -p $(BUILD)
	$(VPY) -m coverage run --branch --data-file=$(BUILD)/.coverage-http \
		--include='*/ppj_service/protocol.py,*/ppj_service/exchange.py' -m pytest -q -p no:cacheprovider $(HTTP_UNIT_TESTS)
	$(VPY) -m coverage report --data-file=$(BUILD)/.coverage-http --show-missing --fail-under=95

# install-deps.sh in a fresh Debian 12 container (under a minute once the base image exists), then the Dockerfile
# built with buildah and run with podman and runc (minutes: it compiles the core in the image), then the binary wheel
# in a fresh Debian 12 with python3 alone, without and with Vulkan (tests/deploy/test_wheel_install.py).
test-container: venv deps-deploy wheel
	PPJ_TEST_CONTAINER=1 $(VPY) -m pytest tests/deploy/test_fresh_install.py tests/deploy/test_container.py \
		tests/deploy/test_wheel_install.py
	@cat build-deploy/container-build.json build-deploy/wheel-install.json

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
	rm -rf $(BUILD) $(VENV) $(WHEEL_DIR)
