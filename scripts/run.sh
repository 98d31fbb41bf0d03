#!/usr/bin/env bash
# The main job: the stone column unit cell (examples/stone_column.cpp,
# docs/stone-column.md). Builds the examples in Release (build/release), runs
# dfcouple_stone_column with this script's arguments (none: D = 40 mm to
# S = 15 mm at the default resolution, into out/stone_column), then draws the
# figures from its output (scripts/plot_stone_column.py, Debian's
# python3-matplotlib and python3-vtk9). `bash scripts/run.sh --help` lists the
# options; `bash scripts/run.sh --diameter 0.04 0.05 0.06` runs all three.
# Build output goes to stderr, so stdout is the job's own. The job runs in the
# caller's working directory (relative paths mean what the caller expects).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$ROOT/build/release"

bash "$ROOT/scripts/setup.sh"

{
  cmake -S "$ROOT" -B "$BUILD" \
    -DCMAKE_BUILD_TYPE=Release \
    -DDFCOUPLE_BUILD_TESTS=OFF \
    -DDFCOUPLE_BUILD_EXAMPLES=ON \
    -DDFCOUPLE_BUILD_BENCH=OFF \
    -DDFCOUPLE_WERROR=OFF
  cmake --build "$BUILD" --target dfcouple_stone_column -j2
} >&2

out="out/stone_column"
prev=""
for a in "$@"; do
  case "$a" in
    -h|--help) exec "$BUILD/examples/dfcouple_stone_column" --help ;;
    --out=*) out="${a#--out=}" ;;
  esac
  if [[ "$prev" == "--out" ]]; then out="$a"; fi
  prev="$a"
done

export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}"
start=$SECONDS
"$BUILD/examples/dfcouple_stone_column" "$@"
echo "simulation wall time: $((SECONDS - start)) s (summary.json in each $out/D*/)"
/usr/bin/python3 "$ROOT/scripts/plot_stone_column.py" "$out"
