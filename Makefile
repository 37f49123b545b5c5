# Thin wrapper over CMake. `make demo` and `make check` do all the set-up.
BUILD      ?= build
BUILD_ASAN ?= build-asan
JOBS       ?= 2
GEARPI      = $(BUILD)/gearpi

.PHONY: all deps build demo check check-asan bench clean

all: build

deps:
	@bash scripts/deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DGP_WERROR=ON

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j$(JOBS)

demo: build
	@bash scripts/demo.sh $(GEARPI)

# The whole suite in the optimised build (-march=native: the AVX-512 kernels where the
# machine has them; it also installs the build into $(BUILD)/stage and builds
# examples/c-api against it, tests/cli_install.sh), then the tests labelled asan again
# under AddressSanitizer + UndefinedBehaviorSanitizer in a portable build
# (-DGP_NATIVE=OFF: the kernels' portable C paths). Labels in CMakeLists.txt: quick,
# slow, asan; make check-asan runs every test so.
check: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)
	cmake -S . -B $(BUILD_ASAN) -DCMAKE_BUILD_TYPE=Debug -DGP_SANITIZE=ON -DGP_WERROR=ON -DGP_NATIVE=OFF
	cmake --build $(BUILD_ASAN) -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=1 ctest --test-dir $(BUILD_ASAN) --output-on-failure -j$(JOBS) -L asan

check-asan: deps
	cmake -S . -B $(BUILD_ASAN) -DCMAKE_BUILD_TYPE=Debug -DGP_SANITIZE=ON -DGP_WERROR=ON -DGP_NATIVE=OFF
	cmake --build $(BUILD_ASAN) -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=1 ctest --test-dir $(BUILD_ASAN) --output-on-failure -j$(JOBS)

bench: build
	cmake --build $(BUILD) -j$(JOBS) --target benches
	@bash bench/run.sh $(BUILD)

# Fuzzing (docs/ROBUSTNESS.md): the libFuzzer targets in fuzz/, built with clang in
# their own directory, FUZZ_SECONDS each (scripts/fuzz.sh).
.PHONY: fuzz check-valgrind
FUZZ_SECONDS ?= 60
fuzz: deps
	FUZZ_SECONDS=$(FUZZ_SECONDS) FUZZ_JOBS=$(JOBS) bash scripts/fuzz.sh

# Valgrind memcheck on the fast tests and on the bad-input shell test (docs/ROBUSTNESS.md).
# Its own build: no -march=native (valgrind does not know AVX-512), optimised, with
# debug information. The gate is memcheck: an invalid access, a use of uninitialised
# memory or a definite leak fails (libhdf5's own leaks: fuzz/hdf5-known/valgrind.supp).
# The program under tests/cli_robust.sh runs through a wrapper that writes one log per
# process. A test's own assertions are reported but are no memory error: under valgrind
# long double is only double precision and everything runs some 30 times slower
# (test_fit, test_flow and test_mc_normal check such things).
BUILD_VALGRIND ?= build-valgrind
VALGRIND_TESTS ?= test_bspline test_case test_case_examples test_closed_form test_compare \
  test_det test_fit test_flow test_grid test_h5 test_h5_sample test_mc_normal test_ode \
  test_physical test_pi_operator test_regress_h5 test_spline_hermite
VALGRIND = valgrind --tool=memcheck --error-exitcode=99 --leak-check=full \
  --errors-for-leak-kinds=definite --show-leak-kinds=definite --track-origins=yes --quiet \
  --suppressions=$(CURDIR)/fuzz/hdf5-known/valgrind.supp
check-valgrind: deps
	@command -v valgrind >/dev/null || { echo "check-valgrind: valgrind is not installed (make deps)"; exit 2; }
	cmake -S . -B $(BUILD_VALGRIND) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGP_NATIVE=OFF -DGP_WERROR=ON
	cmake --build $(BUILD_VALGRIND) -j$(JOBS)
	@cd $(BUILD_VALGRIND) && rm -rf vg && mkdir vg && fails=0 && notes=0 && \
	for t in $(VALGRIND_TESTS); do \
	  $(VALGRIND) --log-file=vg/$$t.log ./$$t >vg/$$t.out 2>&1; rc=$$?; \
	  if [ -s vg/$$t.log ]; then echo "valgrind: $$t: MEMCHECK ERRORS:"; head -40 vg/$$t.log; fails=$$((fails + 1)); \
	  elif [ $$rc -ne 0 ]; then echo "valgrind: $$t: clean (its own assertions failed under valgrind: $$(grep -m1 'CHECK' vg/$$t.out))"; notes=$$((notes + 1)); \
	  else echo "valgrind: $$t: clean"; fi; \
	done; \
	printf '#!/bin/sh\nexec %s --log-file=%s/vg/gearpi.%%p.log %s/gearpi "$$@"\n' \
	  "$(VALGRIND)" "$$PWD" "$$PWD" >vg/gearpi && chmod +x vg/gearpi && \
	GEARPI=$$PWD/vg/gearpi GP_SOURCE_DIR=$(CURDIR) GP_BUILD_DIR=$$PWD bash $(CURDIR)/tests/cli_robust.sh >vg/cli_robust.out 2>&1; \
	echo "valgrind: cli_robust: $$(tail -1 vg/cli_robust.out) ($$(ls vg/gearpi.*.log | wc -l) runs of gearpi)"; \
	for l in vg/gearpi.*.log; do [ -s "$$l" ] || continue; \
	  echo "valgrind: gearpi: MEMCHECK ERRORS in $$l:"; head -40 "$$l"; fails=$$((fails + 1)); done; \
	echo "check-valgrind: $$fails with memcheck errors, $$notes with assertions that fail only under valgrind"; \
	[ $$fails -eq 0 ]

clean:
	rm -rf $(BUILD) $(BUILD_ASAN)

# Every reference experiment of docs/MODELS.md §2 with its figures: out/reproduce/index.html
# (REPRODUCE_QUICK=1: the reduced variant of the tests).
.PHONY: reproduce
reproduce: build
	@bash scripts/reproduce.sh $(GEARPI)

# The accuracy study (docs/ACCURACY.md): every path-integration scheme against
# a Monte Carlo reference of ACCURACY_SAMPLES samples (default 1e7, cached in
# out/accuracy/mcref) on C3a, C3b and C4 as the grid is refined (scripts/accuracy.sh).
.PHONY: accuracy
accuracy: build
	@bash scripts/accuracy.sh $(GEARPI)

# Tail probabilities down to 1e-5 (docs/RELIABILITY.md): spline PI of C3a and C3b
# against long stroboscopic Monte Carlo runs (cached in out/tails: minutes once, then the
# analysis only; TAILS_SAMPLES, TAILS_PERIODS, TAILS_BURN) (scripts/tails.sh). Not in check.
.PHONY: tails
tails: build
	@bash scripts/tails.sh $(GEARPI)
