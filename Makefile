# Lakewatch: the two quick-start commands are `make run` and `make test`.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: setup configure build test check test-cluster test-image run bench bench-http bench-apex format sanitize fuzz soak clean

setup:
	scripts/setup

configure:
	@test -f $(BUILD_DIR)/build.ninja || cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# Setup, build, then every test (ctest runs each GoogleTest case on its own).
test: setup build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The tree is formatted and clang-tidy's few checks find nothing (scripts/check).
check: setup configure
	JOBS=$(JOBS) scripts/check $(BUILD_DIR)

# A real single-node Slurm runs a sharded evaluation as a job array; the merge must equal
# the unsharded run. Not in `test`: it starts munged, slurmctld and slurmd as root.
test-cluster: setup build
	scripts/cluster/test-cluster $(BUILD_DIR)

# The container (Dockerfile) built with podman from a debootstrapped debian:12 and checked
# running: page, API with and without the token, a mission streamed to Chromium. Not in
# `test`: it takes about 20 minutes.
test-image: setup
	scripts/test-image

# The main job on built-in defaults: the dashboard server (built-in maps, the bundled
# policy) on http://127.0.0.1:8080/, data in lakewatch-data/. Ctrl-C stops it.
run: setup build
	$(BUILD_DIR)/lakewatch serve --host 127.0.0.1 --port 8080 --ws-port 8081 --data-dir lakewatch-data

bench: setup build
	$(BUILD_DIR)/bench/lakewatch_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

# Ape-X: environment steps/s of 1 and 2 local actors feeding a learner, vs one process.
bench-apex: setup build
	bench/apex_bench.sh $(BUILD_DIR) 150

# The server's HTTP throughput with wrk on loopback (bench/http_bench.sh).
bench-http: setup build
	bench/http_bench.sh $(BUILD_DIR) 10

# The tests again under AddressSanitizer and UndefinedBehaviorSanitizer.
sanitize: setup
	cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLAKEWATCH_SANITIZE=ON -DLAKEWATCH_BENCH=OFF
	cmake --build build-asan -j $(JOBS)
	cd build-asan && ctest --output-on-failure -j $(JOBS)

# A bounded load test on loopback (bench/soak.mjs): wrk on a cached and a frame route,
# missions running, WebSocket readers and subscribers that never read, slow clients and
# kill -9 restarts for SOAK_SECONDS; then every stored step is checked against a twin run.
SOAK_SECONDS ?= 600
soak: setup build
	node bench/soak.mjs --binary $(BUILD_DIR)/lakewatch --seconds $(SOAK_SECONDS)

# Every fuzz target under libFuzzer with ASan and UBSan (clang, build-fuzz/), FUZZ_SECONDS
# shared among them; findings in build-fuzz/findings/. `make test` runs a short replay.
FUZZ_SECONDS ?= 720
fuzz: setup
	scripts/fuzz $(FUZZ_SECONDS)

format: setup
	clang-format -i $$(git ls-files '*.cc' '*.h')
	tests/web/node_modules/.bin/prettier --write --log-level warn $$(git ls-files '*.js' '*.mjs')

clean:
	rm -rf $(BUILD_DIR) build-asan build-fuzz
