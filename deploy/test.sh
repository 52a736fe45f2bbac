#!/usr/bin/env bash
# One command for the whole test suite on a fresh Debian 12 machine: set-up, build, ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/deploy/build.sh"
build="${MHG_BUILD_DIR:-$root/build}"
cd "$build"
ctest --output-on-failure --timeout 600 -j "${MHG_TEST_JOBS:-2}" "$@"

# The parsers of untrusted input under libFuzzer (clang, ASan+UBSan): a short bounded run of
# each from its seed corpus (fuzz/corpus); MHG_FUZZ_SECONDS=0 leaves them out.
seconds="${MHG_FUZZ_SECONDS:-20}"
if [ "$seconds" != 0 ]; then
  fuzz="${MHG_FUZZ_BUILD_DIR:-$root/build-fuzz}"
  if [ ! -f "$fuzz/build.ninja" ]; then
    CXX=clang++ cmake -S "$root" -B "$fuzz" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMHG_FUZZ=ON \
      -DMHG_BUILD_SERVER=OFF -DMHG_BUILD_CLIENTS=OFF -DMHG_BUILD_TESTS=OFF -DMHG_BUILD_BENCH=OFF
  fi
  cmake -S "$root" -B "$fuzz" -DMHG_FUZZ_SECONDS="$seconds" >/dev/null
  cmake --build "$fuzz" -j "${MHG_JOBS:-$(nproc)}"
  cd "$fuzz"
  ctest --output-on-failure -L fuzz -j "${MHG_TEST_JOBS:-2}"
fi
