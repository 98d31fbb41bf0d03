#!/usr/bin/env bash
# The test command. Two stages, each in its own build tree under build/:
#   1. gcc    (build/test-gcc):   g++ RelWithDebInfo -O2, -Werror, tests,
#                                 examples, benches, the full ctest suite
#                                 (slow, package and static checks included)
#   2. clang  (build/test-clang): clang++-14 Debug -O1 with ASan + UBSan,
#                                 -Werror, tests, examples,
#                                 ctest -LE "slow|package|static" (the
#                                 standalone-header, compile-failure and test
#                                 registration checks run once, in stage 1).
# The sanitizers run under clang: clang compiles these template-heavy
# translation units with ASan in under half of g++'s time (22 s against 48 s
# for tests/test_reliability_io.cpp at -O1), and its warnings come from the
# front end, so -Werror holds with sanitizers on (GCC's manual warns of false
# positives under sanitizers, which is why a g++ sanitizer stage could not
# enforce it). One clang stage thus checks clang's warnings, runs the tests
# under a second compiler and runs them sanitized; it replaced a clang stage and
# a g++ ASan stage that together took 1 150 s of a 1 700 s run.
# The benches are not run by ctest: stage 2 checks them with clang's front end
# alone (-fsyntax-only -Werror: clang's warnings are all front-end warnings), a
# quarter of the time of compiling them with the sanitizers and -O3 for nothing.
# All stages compile with -g1 (line tables for backtraces and sanitizer reports,
# no variable info): full -g costs about a third more compile time on these
# template-heavy translation units, and compile time is most of a CI run.
# Every stage runs even if an earlier one failed; the script exits non-zero if
# any failed. The last line printed is stage 1's ctest summary line
# ("NN% tests passed, N tests failed out of M").
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"
JOBS="${DFCOUPLE_JOBS:-2}"
LOGS="$ROOT/build/test-logs"

bash "$ROOT/scripts/setup.sh"
mkdir -p "$LOGS"

start_all=$SECONDS
declare -A result summary elapsed
stages=(gcc clang)

banner() {
  echo
  echo "=================================================================="
  echo "== $*"
  echo "=================================================================="
}

# run_ctest <stage> <build dir> <ctest args...>: runs ctest, tees its output
# into the stage log and keeps the summary line. Returns ctest's status.
run_ctest() {
  local stage=$1 dir=$2
  shift 2
  local log="$LOGS/ctest-$stage.log"
  local rc=0
  ctest --test-dir "$dir" --output-on-failure -j"$JOBS" "$@" 2>&1 | tee "$log" || rc=$?
  local line
  line=$(grep -E '^[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' "$log" | tail -n 1 || true)
  if [[ -z "$line" ]]; then
    line="(no ctest summary: see $log)"
    ((rc != 0)) || rc=1
  fi
  summary[$stage]=$line
  return "$rc"
}

# Each stage function chains its steps with `|| return 1` (set -e does not
# apply inside a function called from a condition).
stage_gcc() {
  local dir="$ROOT/build/test-gcc"
  cmake -S "$ROOT" -B "$dir" \
    -DCMAKE_CXX_COMPILER=g++ \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" \
    -DDFCOUPLE_WERROR=ON \
    -DDFCOUPLE_SANITIZE=OFF \
    -DDFCOUPLE_BUILD_TESTS=ON -DDFCOUPLE_BUILD_EXAMPLES=ON -DDFCOUPLE_BUILD_BENCH=ON || return 1
  cmake --build "$dir" -j"$JOBS" || return 1
  run_ctest gcc "$dir" || return 1
}

# check_benches_clang: every bench/*.cpp through clang++-14 -fsyntax-only with the
# project's warnings as errors, JOBS at a time; names the failing ones.
check_benches_clang() {
  local flags=(-std=c++20 -fsyntax-only -Wall -Wextra -Wpedantic -Werror -fopenmp=libomp
    -I "$ROOT/include" -isystem /usr/include/eigen3)
  local failed_benches
  failed_benches=$(printf '%s\0' "$ROOT"/bench/*.cpp |
    xargs -0 -P "$JOBS" -I{} sh -c 'clang++-14 "$@" "{}" >&2 || echo "{}"' _ "${flags[@]}")
  if [[ -n "$failed_benches" ]]; then
    echo "test.sh: clang++-14 -fsyntax-only -Werror failed on: $failed_benches" >&2
    return 1
  fi
  echo "test.sh: clang++-14 -fsyntax-only -Werror: every bench/*.cpp is clean"
}

stage_clang() {
  local dir="$ROOT/build/test-clang"
  cmake -S "$ROOT" -B "$dir" \
    -DCMAKE_CXX_COMPILER=clang++-14 \
    -DCMAKE_BUILD_TYPE=Debug \
    "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" \
    -DDFCOUPLE_WERROR=ON \
    -DDFCOUPLE_SANITIZE=ON \
    -DDFCOUPLE_BUILD_TESTS=ON -DDFCOUPLE_BUILD_EXAMPLES=ON -DDFCOUPLE_BUILD_BENCH=OFF || return 1
  cmake --build "$dir" -j"$JOBS" || return 1
  check_benches_clang || return 1
  local -x ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
  local -x UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  run_ctest clang "$dir" -LE "slow|package|static" || return 1
}

declare -A titles=(
  [gcc]="stage 1/2: g++ RelWithDebInfo -Werror, full ctest (build/test-gcc)"
  [clang]="stage 2/2: clang++-14 Debug -O1 ASan+UBSan -Werror, benches -fsyntax-only, ctest -LE \"slow|package|static\" (build/test-clang)"
)

failed=0
for stage in "${stages[@]}"; do
  banner "${titles[$stage]}"
  summary[$stage]="(stage failed before ctest ran)"
  t0=$SECONDS
  if "stage_$stage"; then
    result[$stage]=PASS
  else
    result[$stage]=FAIL
    failed=1
  fi
  elapsed[$stage]=$((SECONDS - t0))
done

banner "summary ($((SECONDS - start_all)) s)"
for stage in "${stages[@]}"; do
  printf '%-6s %-4s %4ss  %s\n' "$stage" "${result[$stage]}" "${elapsed[$stage]}" "${summary[$stage]}"
done
if ((failed)); then
  echo "test.sh: FAILED (see the stages above; logs in $LOGS)"
else
  echo "test.sh: all stages passed"
fi
# Last line: stage 1's (the full gcc run's) ctest summary line.
echo "${summary[gcc]}"
exit "$failed"
