#!/usr/bin/env bash
# Builds SVR and runs every test (unit and integration) with ctest.
# Each integration test picks its own private DDS domain, so they can run in parallel.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SVR_BUILD_DIR:-$root/build}"
"$root/deploy/build.sh"
ctest --test-dir "$build" -j "${SVR_TEST_JOBS:-$(nproc)}" --output-on-failure --timeout 300
