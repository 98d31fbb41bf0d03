#!/usr/bin/env bash
# The main job: builds the examples in Release (build/release) and runs the
# block on an elastic layer, dfcouple_block_on_layer (examples/block_on_layer.cpp),
# with this script's arguments (until the stone column scene is complete). Build output goes to stderr, so stdout is the example's own.
# The example runs in the caller's working directory (relative paths in the
# arguments mean what the caller expects).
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
  cmake --build "$BUILD" --target dfcouple_block_on_layer -j2
} >&2

exec "$BUILD/examples/dfcouple_block_on_layer" "$@"
