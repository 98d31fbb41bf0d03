#!/usr/bin/env bash
# Builds and runs dfcouple's benchmarks (docs/bench.md).
#
#   scripts/bench.sh            every bench/<name>.cpp
#   scripts/bench.sh coupler    only the named ones
#   scripts/bench.sh --quick [names]   the quick set: each bench run with --quick,
#                               results in bench/results/quick/, charts in
#                               build/bench/quick-img/ (DFCOUPLE_BENCH_IMG), so the
#                               committed full results and docs/img stay as they are
#
# 1. configures a Release build in build/bench (tests and examples off,
#    benchmarks on) and builds the bench_<name> targets;
# 2. runs each bench_<name> from the repository root; its stdout (JSON lines)
#    replaces bench/results/<name>.jsonl, its stderr (human text) shows here.
#    A bench that fails leaves its previous results untouched;
# 3. draws the charts: /usr/bin/python3 scripts/plot_bench.py <results>...
#    --out docs/img (which also merges the Pareto fronts into
#    <results dir>/pareto.json and pareto.md).
# bench/run_all runs this for every bench and then the other chart scripts.
# dem_dense needs LAMMPS (lmp); it is installed here with apt-get when missing.
# DFCOUPLE_DENSE_STEPS, DFCOUPLE_DENSE_160K=1: see docs/bench-dem.md.
# OMP_NUM_THREADS defaults to 1 (what the benches report as "threads" when it
# is unset); DFCOUPLE_JOBS (default 2) sets the build's parallelism;
# DFCOUPLE_WERROR (default ON) is passed to CMake. DFCOUPLE_BENCH_CXX names the
# compiler (default clang++ when there is one, which the DEM pair pass runs faster
# under than g++ 12: docs/performance.md; else CMake's default); the benches record it
# in every line ("compiler"). A build directory configured with another compiler is
# configured afresh.
# Exits non-zero if any bench failed to build or run.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$ROOT/build/bench"
RESULTS="$ROOT/bench/results"
IMG="$ROOT/docs/img"
JOBS="${DFCOUPLE_JOBS:-2}"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"

bench_args=()
if (($# > 0)) && [[ "$1" == --quick ]]; then
  shift
  bench_args=(--quick)
  RESULTS="$ROOT/bench/results/quick"
  IMG="${DFCOUPLE_BENCH_IMG:-$BUILD/quick-img}"
fi
for arg in "$@"; do
  if [[ "$arg" == -* ]]; then
    echo "bench.sh: unknown option '$arg' (usage: scripts/bench.sh [--quick] [name...])" >&2
    exit 2
  fi
done

bash "$ROOT/scripts/setup.sh"

# the benches' compiler: DFCOUPLE_BENCH_CXX, else clang++ when installed, else CMake's
cxx="${DFCOUPLE_BENCH_CXX:-}"
if [[ -z "$cxx" ]] && command -v clang++ >/dev/null 2>&1; then cxx="$(command -v clang++)"; fi
compiler_args=()
if [[ -n "$cxx" ]]; then
  if ! command -v "$cxx" >/dev/null 2>&1; then
    echo "bench.sh: DFCOUPLE_BENCH_CXX='$cxx' is not a compiler on PATH" >&2
    exit 2
  fi
  cxx="$(command -v "$cxx")"
  compiler_args=(-DCMAKE_CXX_COMPILER="$cxx")
  # CMake keeps a build directory's compiler: one configured with another starts afresh
  if [[ -f "$BUILD/CMakeCache.txt" ]] &&
    ! grep -qx "CMAKE_CXX_COMPILER:[A-Z]*=$cxx" "$BUILD/CMakeCache.txt"; then
    echo "bench.sh: $BUILD was configured with another compiler; configuring it afresh for $cxx" >&2
    rm -rf "$BUILD/CMakeCache.txt" "$BUILD/CMakeFiles"
  fi
fi

names=()
all_benches=0
if (($# > 0)); then
  for name in "$@"; do
    name="$(basename "$name" .cpp)"
    name="${name#bench_}"
    if [[ ! -f "$ROOT/bench/$name.cpp" ]]; then
      echo "bench.sh: no benchmark '$name' (bench/$name.cpp does not exist)" >&2
      exit 2
    fi
    names+=("$name")
  done
else
  all_benches=1
  shopt -s nullglob
  for src in "$ROOT"/bench/*.cpp; do
    names+=("$(basename "$src" .cpp)")
  done
  shopt -u nullglob
  if ((${#names[@]} == 0)); then
    echo "bench.sh: no bench/*.cpp to run" >&2
    exit 2
  fi
fi

# bench_dem_dense runs LAMMPS (Debian package lammps, binary lmp, or $DFCOUPLE_LAMMPS)
# in the same invocation: install it when it is missing.
for name in "${names[@]}"; do
  if [[ "$name" == dem_dense ]] && ! command -v "${DFCOUPLE_LAMMPS:-lmp}" >/dev/null 2>&1; then
    echo "bench.sh: LAMMPS (lmp) not found; installing the Debian package lammps" >&2
    sudo_cmd=()
    if ((EUID != 0)); then sudo_cmd=(sudo); fi
    "${sudo_cmd[@]}" apt-get install -y lammps >&2 || {
      echo "bench.sh: could not install lammps; bench_dem_dense will fail" >&2
    }
  fi
done

targets=()
for name in "${names[@]}"; do
  targets+=("bench_$name")
done

{
  cmake -S "$ROOT" -B "$BUILD" \
    -DCMAKE_BUILD_TYPE=Release \
    -DDFCOUPLE_BUILD_TESTS=OFF \
    -DDFCOUPLE_BUILD_EXAMPLES=OFF \
    -DDFCOUPLE_BUILD_BENCH=ON \
    -DDFCOUPLE_WERROR="${DFCOUPLE_WERROR:-ON}" "${compiler_args[@]}"
  if ((all_benches)); then
    # the default target is every bench (tests and examples are off): built in parallel,
    # where a list of --target goals is built one after another (CMake's top-level
    # Makefile is .NOTPARALLEL)
    cmake --build "$BUILD" -j"$JOBS"
  else
    cmake --build "$BUILD" -j"$JOBS" --target "${targets[@]}"
  fi
} >&2

mkdir -p "$RESULTS"
written=()
failed=()
for name in "${names[@]}"; do
  exe="$BUILD/bench/bench_$name"
  out="$RESULTS/$name.jsonl"
  tmp="$out.tmp"
  echo "bench.sh: running bench_$name ${bench_args[*]} (OMP_NUM_THREADS=$OMP_NUM_THREADS)" >&2
  t0=$SECONDS
  if (cd "$ROOT" && "$exe" "${bench_args[@]}" >"$tmp") && [[ -s "$tmp" ]]; then
    mv -f "$tmp" "$out"
    written+=("$out")
    echo "bench.sh: bench_$name: $(wc -l <"$out") lines -> ${out#"$ROOT"/} ($((SECONDS - t0)) s)" >&2
  else
    rm -f "$tmp"
    failed+=("$name")
    echo "bench.sh: bench_$name FAILED (or printed nothing); ${out#"$ROOT"/} left as it was" >&2
  fi
done

if ((${#written[@]} > 0)); then
  /usr/bin/python3 "$ROOT/scripts/plot_bench.py" "${written[@]}" --out "$IMG"
fi

if ((${#failed[@]} > 0)); then
  echo "bench.sh: failed: ${failed[*]}" >&2
  exit 1
fi
