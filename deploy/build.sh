#!/usr/bin/env bash
# Configures (once) and builds SVR in ./build (Release). Incremental; uses ccache if present.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SVR_BUILD_DIR:-$root/build}"
jobs="${SVR_BUILD_JOBS:-$(nproc)}"
if [[ ! -f "$build/build.ninja" ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
echo "build: $build ($jobs jobs)"
cmake --build "$build" -j "$jobs"
