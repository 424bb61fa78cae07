# The two commands of the README. Everything else is a helper for developers.
#   make run    install what is missing, build, run the quick study (campaigns/quick.json) into
#               $(RESULTS)/quick.db, then print its report and the paper's checks
#   make test   install what is missing, build, run the whole test suite (ctest)
BUILD ?= build
JOBS ?= $(shell nproc)
RESULTS ?= runs
STUDY ?= campaigns/quick.json
STUDY_NAME ?= quick
CTEST_ARGS ?=

.PHONY: run test test-quick deps configure build build-runout clean

deps:
	@scripts/install-deps.sh

configure: deps
	@mkdir -p $(BUILD) && cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > $(BUILD)/configure.log 2>&1 || (cat $(BUILD)/configure.log; exit 1)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# `make run` needs the runout executable only: 59 of a full build's 122 compile units are tests (issue 18).
build-runout: configure
	cmake --build $(BUILD) -j $(JOBS) --target runout

# The runner resumes: a second `make run` skips what is done. A CONTRADICTED verdict of `runout check` (exit 3) is
# a scientific result, not a build failure; errors (1, 2) still stop make.
run: build-runout
	@mkdir -p $(RESULTS)
	$(BUILD)/runout run $(STUDY) --db $(RESULTS)/$(STUDY_NAME).db --jobs $(JOBS)
	$(BUILD)/runout report --db $(RESULTS)/$(STUDY_NAME).db --study $(STUDY_NAME) --format md --out $(RESULTS)/$(STUDY_NAME)-report
	@cat $(RESULTS)/$(STUDY_NAME)-report/report.md
	$(BUILD)/runout check --db $(RESULTS)/$(STUDY_NAME).db --study $(STUDY_NAME); rc=$$?; [ $$rc -eq 0 ] || [ $$rc -eq 3 ]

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
