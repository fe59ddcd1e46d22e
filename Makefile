# tetrast — the two user entry points. Each does the whole set-up on a fresh machine:
# install missing Debian packages, configure, build Release, then run.
BUILD_DIR ?= build/release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: demo test build build-demo deps configure

deps:
	@bash scripts/install-deps.sh

# Ninja for a new build tree; an existing tree keeps the generator it was made with.
GENERATOR := $(if $(wildcard $(BUILD_DIR)/CMakeCache.txt),,-G Ninja)

configure: deps
	@cmake -S . -B $(BUILD_DIR) $(GENERATOR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

# Everything: the CLI, the test suites and the benchmarks.
build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# Only what the demo runs: the tetrast CLI and the libraries it links.
build-demo: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target tetrast

demo: build-demo
	@bash scripts/demo.sh $(BUILD_DIR)

test: build
	@bash scripts/function-lengths.sh
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

fuzz:  # libFuzzer targets in build/fuzz, bounded run: make fuzz FUZZ_ARGS="--seconds 600"
	@bash scripts/fuzz.sh $(FUZZ_ARGS)
