# The two commands of the README. Everything else is a helper for developers.
#   make run    install what is missing, build, run a small dry collapse and print its metrics
#   make test   install what is missing, build, run the whole test suite (ctest)
BUILD ?= build
JOBS ?= $(shell nproc)
RUN_DIR ?= $(BUILD)/runs/small_dry
CTEST_ARGS ?=

.PHONY: run test test-quick deps configure build clean

deps:
	@scripts/install-deps.sh

configure: deps
	@mkdir -p $(BUILD) && cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > $(BUILD)/configure.log 2>&1 || (cat $(BUILD)/configure.log; exit 1)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

run: build
	$(BUILD)/runout simulate examples/small_dry.json --out $(RUN_DIR)

# ctest runs tests side by side: one OpenMP thread each, and no spinning (oversubscribed spin-waits
# slow OpenMP tests by 100x on a loaded 2-core machine).
TEST_ENV = OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive

test: build
	$(TEST_ENV) ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) $(CTEST_ARGS)

# The fast tier: unit tests and input checks, seconds.
test-quick: build
	$(TEST_ENV) ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -L quick

clean:
	rm -rf $(BUILD)
