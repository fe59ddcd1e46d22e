#!/usr/bin/env bash
# CI steps after `make test`: the sanitizer suites and the bounded fuzz run.
#  1. ASan + UBSan (preset asan-ubsan, build/asan): every test binary and the CLI, the whole
#     ctest suite except the labels that re-run the release binary's work at sanitizer speed
#     (golden: 13 full renders hashed against the release images; browser: headless
#     Chromium). Any sanitizer report fails the test that hit it (-fno-sanitize-recover).
#  2. TSan (preset tsan, build/tsan): only the test binaries whose tests use threads, and
#     only those tests (names matching TSAN_TESTS) plus the whole core suite.
#  3. scripts/fuzz.sh --seconds FUZZ_SECONDS: every libFuzzer target replays its seed corpus
#     and fuzzes for a bounded time.
# Objects come from ccache (shared with the release build tree's compiler cache), so a warm
# CI run rebuilds only what changed. Environment: JOBS (default nproc), FUZZ_SECONDS (default
# 30), CI_EXTRA_SKIP (space-separated: asan tsan fuzz).
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${JOBS:-$(nproc)}"
FUZZ_SECONDS="${FUZZ_SECONDS:-30}"
skip=" ${CI_EXTRA_SKIP:-} "
TSAN_TESTS='ThreadCount|Threads|Concurrent|ParallelFor|Pooled|DeterministicAcrossRuns|^Parallel'
export TETRAST_DATA="${TETRAST_DATA:-$(cd .. && pwd)/shared/data}"
step() { echo "ci-extra: $* ($(date -u +%H:%M:%S))"; }
elapsed() { echo "ci-extra: $1 took $(( $(date +%s) - $2 )) s"; }

if [[ "$skip" != *" asan "* ]]; then
  t0=$(date +%s)
  step "ASan+UBSan build"
  cmake --preset asan-ubsan >/dev/null
  cmake --build build/asan -j "$JOBS"
  step "ASan+UBSan tests"
  # handle_segv=0: a segfault still kills the test; without it ASan turns the one deliberate
  # crash (TetGen's double free in its forked child, tests/data/bad/tetgen_crash_gear) into a
  # report and an exit code, and the located "stopped with signal 11" message changes.
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:handle_segv=0" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    ctest --test-dir build/asan -j "$JOBS" --output-on-failure -LE 'golden|browser'
  elapsed "ASan+UBSan" "$t0"
fi

if [[ "$skip" != *" tsan "* ]]; then
  t0=$(date +%s)
  step "TSan build (threaded test binaries only)"
  cmake --preset tsan >/dev/null
  cmake --build build/tsan -j "$JOBS" --target tetrast_core_tests tetrast_sort_tests \
    tetrast_pipeline_tests tetrast_tetra_tests
  step "TSan tests"
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/tsan.supp" \
    ctest --test-dir build/tsan -j "$JOBS" --output-on-failure -L 'core|sort|pipeline|tetra' \
    -R "$TSAN_TESTS|^ParallelFor"
  elapsed "TSan" "$t0"
fi

if [[ "$skip" != *" fuzz "* ]]; then
  t0=$(date +%s)
  step "bounded fuzz run, ${FUZZ_SECONDS} s per target"
  bash scripts/fuzz.sh --seconds "$FUZZ_SECONDS" --jobs "$JOBS"
  elapsed "fuzz" "$t0"
fi
step "done"
