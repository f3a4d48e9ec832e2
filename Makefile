# svg360 — top-level entry points. Every target installs what it needs first.
#   make demo    install deps, build the program (Release), run it on examples/dolphin.svg into out/demo/
#   make test    install deps (with chromium + playwright-core for the viewer test), build, run
#                every test (ctest, output on failure)
#   make bench   install deps, build, run the benchmarks over ../shared/data/dev
#   make bench-3d   score the lift's views against the real 3D of ../shared/data/gt3d
#   make fidelity   view 0 against the drawing over every shared SVG and tests/constructs
#   make test-asan   build and run every test with AddressSanitizer + UndefinedBehaviorSanitizer
#   make fuzz SECONDS=N   build the libFuzzer targets with clang and run each for N seconds
#   make test-browser     drive OUT/index.html in headless Chromium (playwright-core from npm)
#   make test-editors     views converted by Inkscape match librsvg's rendering; the Inkscape
#                         extension run headless inserts the views with their part names
#   make test-slurm   a single-node Slurm cluster on localhost runs deploy/slurm/svg360-array.sh
#                     (needs root; installs slurmctld, slurmd, munge), then the Kubernetes Job
#                     check with kubectl (make test runs it too, without kubectl on a fresh machine)
#   make install  cmake --install into PREFIX (default ~/.local: bin/svg360, libsvg360, headers,
#                 CMake package, pkg-config file), the Inkscape extension into Inkscape's user folder
JOBS ?= $(shell nproc)
BUILD ?= build
CMAKE_FLAGS ?=

.PHONY: deps browser-deps configure build install demo test bench bench-splat bench-3d bench-serve corpus corpus-three-quarter corpus-list fit-depth-prior fidelity ablation compare-baselines test-asan test-asan-ci test-browser test-editors test-slurm fuzz clean
SECONDS ?= 60
# The full sanitized suite leaves out only the editors' tests (make test-editors installs Inkscape).
ASAN_CTEST_ARGS ?= -LE editors
FUZZ_TARGETS := svg grid ply gltf obj cameras

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# The demo builds the program alone (and the OpenCV module it loads), not the test binaries.
demo: configure
	@cmake --build $(BUILD) -j $(JOBS) --target svg360
	$(BUILD)/svg360 run examples/dolphin.svg -o out/demo --force -v

# The browser test's set-up: Debian's chromium and playwright-core from npm (no browser download).
browser-deps:
	@bash scripts/install-deps.sh --browser
	@mkdir -p $(BUILD)/browser && cp tests/browser/package.json $(BUILD)/browser/
	@cd $(BUILD)/browser && [ -d node_modules/playwright-core ] && [ -d node_modules/lottie-web ] || npm install --no-audit --no-fund --silent

# Every test but the editors' (labels: fast, slow, browser, editors; `ctest -L fast` for a quick
# run, `ctest -R NAME` for one test).
test: build browser-deps
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -LE editors

# The benchmark report: svg360 bench, the single-view comparison with VTracer, imagetracerjs and
# potrace, the multiview comparison; regenerates docs/benchmarks.md (about 25 minutes; 35 with build-baseline/).
bench: build
	bash scripts/benchmark-report.sh

# CPU splatting of ~500 000 Gaussians over 51 views at 512 px, against the mesh rasterizer.
bench-splat: build
	$(BUILD)/svg360 bench-splat examples/dolphin.svg --count 530000 --splat-filter reference --json bench/splat-reference.json
	$(BUILD)/svg360 bench-splat examples/dolphin.svg --count 530000 --splat-filter antialiased --no-single-thread --json bench/splat-antialiased.json

# The lift against real 3D: every gt3d model's views scored against the truth (docs/novel-views.md,
# its sheets in docs/novel-views/, bench/novel-views.json; about 10 minutes).
bench-3d: build
	$(BUILD)/svg360 bench-3d ../shared/data/gt3d --report docs/novel-views.md --json bench/novel-views.json --sheets docs/novel-views

# View 0 against the drawing for every SVG of ../shared/data (dev, stress, lines, the gt3d inputs)
# and the construct suite tests/constructs (docs/fidelity.md, bench/fidelity.json; about 5 minutes).
fidelity: build
	$(BUILD)/svg360 fidelity ../shared/data/dev ../shared/data/stress ../shared/data/lines $(wildcard ../shared/data/gt3d/*/input.svg) \
	  tests/constructs --known-failures tests/constructs/known-failures.tsv --report docs/fidelity.md --json bench/fidelity.json

# The lift's corpus (issue 36; docs/corpus.md): CLONE is a local clone of github
# trebeljahr/quaternius-showcase. `make corpus-list` checks every model and rewrites the committed
# case list bench/corpus/cases.tsv (about 5 minutes); `make corpus` writes the cases of the
# validation packs to $(CORPUS) and scores the lift on them (docs/corpus-validation.md, about 25 minutes).
CLONE ?= ../quaternius-showcase
CORPUS ?= $(BUILD)/corpus
VALIDATION_PACKS := dinosaurs_pack fish_pack buildings_pack_2 simple_nature_pack street_pack medieval_weapons_pack ships_pack survival_pack
corpus-list: build
	$(BUILD)/svg360 corpus $(CLONE) -o bench/corpus --list-only
corpus: build
	$(BUILD)/svg360 corpus $(CLONE) -o $(CORPUS) $(addprefix --packs ,$(VALIDATION_PACKS))
	$(BUILD)/svg360 bench-3d $(CORPUS) --rows default --rows no-depth-prior --rows inflate --rows round --rows card --rows oracle --report docs/corpus-validation.md --json bench/corpus-validation.json --sheets ''
# The validation packs' models drawn three-quarter (issue 36 §1: from yaw +30 and -45; ID__yaw+30,
# ID__yaw-45), scored as `corpus` scores their front drawings, by default and told the drawing's
# yaw (--drawing-yaw; about 12 minutes).
corpus-three-quarter: build
	$(BUILD)/svg360 corpus $(CLONE) -o $(CORPUS)-three-quarter --drawing-yaws 30,-45 $(addprefix --packs ,$(VALIDATION_PACKS))
	$(BUILD)/svg360 bench-3d $(CORPUS)-three-quarter --rows default --rows told-yaw --rows oracle --report docs/corpus-three-quarter.md --json bench/corpus-three-quarter.json --sheets ''

# The lift's depth prior (issue 36 §3; docs/corpus.md): PER_PACK cases of each train pack (0 = all),
# scored without the table, and scripts/fit-depth-prior.py fits the table on them (rewrites
# src/svg360/lift/inflate/depth_prior_table.inc and bench/corpus/depth-prior-fit.json; about 35
# minutes at PER_PACK=40). The validation packs are never fitted on: `make corpus` judges the result.
PER_PACK ?= 40
TRAIN_PACKS = $(shell awk -F'\t' '$$7 == "ok" && $$6 == "train" {print $$4}' bench/corpus/cases.tsv | sort -u)
fit-depth-prior: build
	$(BUILD)/svg360 corpus $(CLONE) -o $(CORPUS)-train --per-pack $(PER_PACK) $(addprefix --packs ,$(TRAIN_PACKS))
	$(BUILD)/svg360 bench-3d $(CORPUS)-train --rows no-depth-prior --rows depth:0.25 --rows depth:0.35 --rows depth:0.5 --rows depth:0.71 --rows depth:1.41 --rows depth:2 \
	  --report '' --json $(BUILD)/depth-prior-train.json --sheets ''
	/usr/bin/python3 scripts/fit-depth-prior.py --row no-depth-prior $(BUILD)/depth-prior-train.json

# svg360 serve as a designer waits on it: first views of each dev SVG dropped, new views after a
# thickness change (bench/serve.json; docs/serve.md; about a minute).
bench-serve: build
	/usr/bin/python3 bench/serve_bench.py --bin $(BUILD)/svg360 --out bench/serve.json ../shared/data/dev

# The propagation ablation over the dev set (docs/ablation.md, bench/ablation.json).
ablation: build
	$(BUILD)/svg360 ablation ../shared/data/dev --report docs/ablation.md --json bench/ablation.json

# Single-view comparison with VTracer, imagetracerjs and potrace (docs/single-view.md).
compare-baselines: build
	bash scripts/single-view-comparison.sh ../shared/data/dev docs/single-view.md

test-browser: build browser-deps
	bash tests/browser/run.sh $(BUILD)/svg360 $(CURDIR)/$(BUILD)/browser

test-editors: build
	@bash scripts/install-deps.sh --editors
	cd $(BUILD) && ctest --output-on-failure -L editors

# The program into ~/.local/bin and the Inkscape extension into Inkscape's user extensions
# folder (PREFIX= and INKSCAPE_EXTENSIONS= override them).
test-slurm: build
	@bash scripts/install-deps.sh --scale
	bash tests/slurm_test.sh $(BUILD)/svg360 ../shared/data
	bash tests/k8s_test.sh $(BUILD)/svg360 ../shared/data

install: build
	@bash scripts/install.sh $(BUILD)

test-asan: deps
	@cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSVG360_SANITIZE=ON >/dev/null
	@mkdir -p build-asan/browser && cp tests/browser/package.json build-asan/browser/
	@cd build-asan/browser && [ -d node_modules/playwright-core ] && [ -d node_modules/lottie-web ] || cp -r ../../$(BUILD)/browser/node_modules . 2>/dev/null || npm install --no-audit --no-fund --silent
	@cmake --build build-asan -j $(JOBS)
	cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/asan/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS) $(ASAN_CTEST_ARGS)

# CI's representative subset under the sanitizers: the tests labelled fast (the sweeps over whole
# data sets and the longest whole-family checks are labelled slow in cmake/test_labels.cmake and
# run unsanitized in `make test`; their stages have unit tests that do run sanitized; the full
# sanitized suite takes ~9 min more).
test-asan-ci:
	$(MAKE) test-asan ASAN_CTEST_ARGS='-L fast'

fuzz: deps
	@bash scripts/install-deps.sh --fuzz
	@CXX=clang++ CC=clang cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSVG360_FUZZ=ON \
	  -DSVG360_BUILD_TESTS=OFF >/dev/null
	@cmake --build build-fuzz -j $(JOBS) --target $(addprefix svg360_fuzz_,$(FUZZ_TARGETS))
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p build-fuzz/corpus/$$t build-fuzz/crashes/$$t; \
	  echo "fuzz: $$t for $(SECONDS) s"; \
	  SVG360_MODULE_DIR=$(CURDIR)/build-fuzz/modules LSAN_OPTIONS=suppressions=$(CURDIR)/tests/asan/lsan.supp ./build-fuzz/tests/fuzz/svg360_fuzz_$$t \
	    -max_total_time=$(SECONDS) -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
	    -artifact_prefix=build-fuzz/crashes/$$t/ build-fuzz/corpus/$$t tests/fuzz/corpus/$$t \
	    2>build-fuzz/$$t.log || { tail -40 build-fuzz/$$t.log; exit 1; }; \
	  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" build-fuzz/$$t.log; \
	done

clean:
	rm -rf $(BUILD) build-asan build-fuzz out
