#!/usr/bin/env bash
# Bounded libFuzzer run over every parser (tests/fuzz/): configures and builds build/fuzz
# (clang, ASan + UBSan + libFuzzer) unless --no-build, replays each target's seed corpus
# (tests/fuzz/corpus/<target>/, which must run clean), then fuzzes each target for N seconds
# with its dictionary. New inputs go to build/fuzz/corpus/<target>/ (the shipped corpus is
# never modified); a crash leaves its input in build/fuzz/findings/<target>/ and fails.
#   scripts/fuzz.sh [--seconds N] [--targets "vtk gmsh ..."] [--jobs J] [--no-build]
#                   [--wrap CMD]      run builds and fuzzers through CMD (e.g. /work/tools/slot)
# Prints one line per target: executions, new corpus entries, result.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=60
targets=""
jobs=2
build=1
wrap=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --targets) targets="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    --wrap) wrap="$2"; shift 2 ;;
    *) echo "fuzz.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
tree=build/fuzz
all="tetgen vtk vtu gmsh plot3d raw ucd off ply stl vp arbvp arbfp rc ts scene experiment"
targets="${targets:-$all}"
if [ "$build" = 1 ]; then
  bash scripts/install-deps.sh
  cmake --preset fuzz >/dev/null
  fuzz_bins=""
  for t in $targets; do fuzz_bins="$fuzz_bins fuzz_$t"; done
  # shellcheck disable=SC2086
  $wrap cmake --build "$tree" -j "$jobs" --target $fuzz_bins
fi
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
for t in $targets; do
  bin="$tree/tests/fuzz/fuzz_$t"
  seeds="tests/fuzz/corpus/$t"
  work="$tree/corpus/$t"
  findings="$tree/findings/$t"
  mkdir -p "$work" "$findings"
  dict=()
  [ -f "tests/fuzz/dict/$t.dict" ] && dict=(-dict="tests/fuzz/dict/$t.dict")
  log="$tree/findings/$t.log"
  # Replay: every seed once (a regression test of the shipped corpus).
  if ! $wrap "$bin" -runs=0 -rss_limit_mb=2048 -timeout=20 "${dict[@]}" "$seeds" >"$log.replay" 2>&1; then
    echo "fuzz $t: the seed corpus replay FAILED (see $log.replay)"
    status=1
    continue
  fi
  before=$(find "$work" -type f | wc -l)
  if $wrap "$bin" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=20 -max_len=65536 \
       -artifact_prefix="$findings/" -print_final_stats=1 "${dict[@]}" "$work" "$seeds" >"$log" 2>&1; then
    result="0 crashes"
  else
    result="FINDING (see $log and $findings/)"
    status=1
  fi
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  after=$(find "$work" -type f | wc -l)
  echo "fuzz $t: $execs executions in ${seconds}s, $((after - before)) new corpus inputs, $result"
done
exit $status
