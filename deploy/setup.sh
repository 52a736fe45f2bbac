#!/usr/bin/env bash
# Installs every Debian 12 package mhg needs. Idempotent and non-interactive:
# packages already present are skipped, so a second run is a quick no-op.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config ccache git
  # wire protocol
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc
  # TLS: the certificate checks (OpenSSL) and the certificates the tests make (openssl)
  libssl-dev openssl
  # server networks (CPU LibTorch 1.13); OpenBLAS replaces the reference BLAS LibTorch
  # would otherwise call (fitting is 2x faster)
  libtorch-dev libopenblas0-openmp
  # pictures of the hierarchy in the docs (mhg-ctl nodes --dot | dot -Tpng)
  graphviz
  # math, formats, command lines, logging
  libeigen3-dev libnanoflann-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev libstb-dev
  # Vulkan splat renderer: headers + loader, shader compiler, Mesa lavapipe (CPU Vulkan) and
  # the validation layers the tests turn on where present
  libvulkan-dev glslc mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  # desktop client: window, UI, and a virtual display (with synthetic input) for window tests
  libglfw3-dev libimgui-dev xvfb xauth xdotool
  # VR: the OpenXR loader and headers (the headless runtime is ours), Khronos' hello_xr and
  # the core validation layer the runtime is tested with
  libopenxr-dev libopenxr-utils openxr-layer-corevalidation
  # the fuzz harnesses: clang and its libFuzzer and sanitizer runtimes
  clang libclang-rt-14-dev
  # tests and benchmarks
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  # Python scripting example; YAML for the deployment manifests' test
  python3 python3-grpcio python3-protobuf python3-yaml
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "deploy/setup.sh: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "deploy/setup.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "deploy/setup.sh: done"
