#!/usr/bin/env bash
# scripts/ab/build.sh TREE_A TREE_B [compiler] [output]: builds scripts/ab's program from
# two dfcouple source trees (e.g. two git worktrees), each tree's include/ and
# bench/dem_dense.cpp in a namespace of its own, with -O3 -march=native as the benches.
# Then: OMP_NUM_THREADS=1 OUTPUT ../shared/peers/data/dense_40000.data 3000
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
a="$(cd "$1" && pwd)"; b="$(cd "$2" && pwd)"
cxx="${3:-clang++}"; out="${4:-build/ab/ab}"
omp=-fopenmp; [[ "$cxx" == *clang* ]] && omp=-fopenmp=libomp
flags=(-std=gnu++20 -O3 -DNDEBUG -march=native "$omp" -isystem /usr/include/eigen3 -DFMT_SHARED)
mkdir -p "$(dirname "$out")"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
"$cxx" "${flags[@]}" -I"$a/include" -I"$a/bench" -DAB_NS=dfA -DAB_BENCH=benchA -c "$here/half.cpp" -o "$tmp/a.o" &
pa=$!
"$cxx" "${flags[@]}" -I"$b/include" -I"$b/bench" -DAB_NS=dfB -DAB_BENCH=benchB -c "$here/half.cpp" -o "$tmp/b.o" &
pb=$!
"$cxx" -O2 -c "$here/main.cpp" -o "$tmp/m.o"
wait "$pa"
wait "$pb"
"$cxx" "$omp" "$tmp/a.o" "$tmp/b.o" "$tmp/m.o" -lfmt -o "$out"
echo "built $out (A = $a, B = $b, $cxx)"
