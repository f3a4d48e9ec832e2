# svg360 — top-level entry points. Every target installs what it needs first.
#   make demo    install deps, build Release, run svg360 on examples/dolphin.svg into out/demo/
#   make test    install deps, build, run every test (ctest, output on failure)
#   make bench   install deps, build, run the benchmarks over ../shared/data/dev
JOBS ?= $(shell nproc)
BUILD ?= build
CMAKE_FLAGS ?=

.PHONY: deps configure build demo test bench clean

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(BUILD)/svg360 run examples/dolphin.svg -o out/demo --force -v

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/svg360 bench ../shared/data/dev

clean:
	rm -rf $(BUILD) out
