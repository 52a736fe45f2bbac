#!/usr/bin/env bash
# One command for the whole test suite on a fresh Debian 12 machine: set-up, build, ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/deploy/build.sh"
build="${MHG_BUILD_DIR:-$root/build}"
cd "$build"
ctest --output-on-failure --timeout 600 -j "${MHG_TEST_JOBS:-2}" "$@"
