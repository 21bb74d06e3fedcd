# contactplan: the two commands a user needs are `make demo` and `make test`.
BUILD_DIR ?= build/release
ASAN_DIR ?= build/asan
FUZZ_DIR ?= build/fuzz
JOBS ?= $(shell nproc)
WERROR ?= $(or $(CONTACTPLAN_WERROR),OFF)
CLI := $(BUILD_DIR)/apps/contactplan
FUZZ_SECONDS ?= 600
CTEST_FLAGS ?=

.PHONY: setup configure build test demo bench format tidy asan fuzz clean

setup:
	scripts/setup

configure: setup
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release -DCONTACTPLAN_WERROR=$(WERROR)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) --timeout 600 $(CTEST_FLAGS)

# The main job on the default task: MPC on the planar hand, validated in MuJoCo, with the playback
# page and plots. Exit 1 (MuJoCo did not reach the goal) still leaves a result to look at; exit 2
# (bad input) or a crash fails the target.
demo: build
	@$(CLI) plan tasks/planar_hand_ball.yaml --planner mpc --out out/demo; \
	  status=$$?; if [ $$status -gt 1 ]; then exit $$status; fi
	@echo "demo: open out/demo/plan.html"

bench: build
	$(CLI) bench conic --json --sdplib $(or $(CONTACTPLAN_SDPLIB),../shared/data/sdplib)
	$(CLI) bench sim --json

format:
	git ls-files '*.h' '*.cc' | xargs clang-format -i

tidy: configure
	git ls-files '*.cc' | xargs clang-tidy -p $(BUILD_DIR) --quiet

asan: setup
	cmake -S . -B $(ASAN_DIR) -DCMAKE_BUILD_TYPE=Debug -DCONTACTPLAN_SANITIZE=ON -DCONTACTPLAN_BUILD_BENCH=OFF
	cmake --build $(ASAN_DIR) -j $(JOBS)
	cd $(ASAN_DIR) && ctest --output-on-failure -j $(JOBS)

fuzz: setup
	CXX=clang++ cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCONTACTPLAN_FUZZ=ON \
	  -DCONTACTPLAN_BUILD_TESTS=OFF -DCONTACTPLAN_BUILD_BENCH=OFF
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzz_task_file
	mkdir -p $(FUZZ_DIR)/corpus && cp tasks/*.yaml $(FUZZ_DIR)/corpus/
	$(FUZZ_DIR)/apps/fuzz_task_file -max_total_time=$(FUZZ_SECONDS) $(FUZZ_DIR)/corpus

clean:
	rm -rf build out
