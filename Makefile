# tetrast — the two user entry points. Each does the whole set-up on a fresh machine:
# install missing Debian packages, configure, build Release, then run.
BUILD_DIR ?= build/release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: demo test build deps configure

deps:
	@bash scripts/install-deps.sh

# Ninja for a new build tree; an existing tree keeps the generator it was made with.
GENERATOR := $(if $(wildcard $(BUILD_DIR)/CMakeCache.txt),,-G Ninja)

configure: deps
	@cmake -S . -B $(BUILD_DIR) $(GENERATOR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	@bash scripts/demo.sh $(BUILD_DIR)

test: build
	@bash scripts/function-lengths.sh
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

fuzz:  # libFuzzer targets in build/fuzz, bounded run: make fuzz FUZZ_ARGS="--seconds 600"
	@bash scripts/fuzz.sh $(FUZZ_ARGS)
