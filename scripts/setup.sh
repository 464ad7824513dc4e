#!/usr/bin/env bash
# Installs every Debian package rectatlas needs to build, test and run, and the npm packages of
# tests/js from their lock file. Idempotent: when everything is present it changes nothing and
# asks no server. Run as root (or with sudo available).
set -euo pipefail

packages=(
  # toolchain
  g++ cmake ninja-build pkg-config git
  clang libclang-rt-14-dev            # sanitizer + libFuzzer build
  # libraries
  nlohmann-json3-dev libcli11-dev libtinygltf-dev libeigen3-dev coinor-libcbc-dev zlib1g-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev libtinyobjloader-dev libopenmesh-dev
  python3 python3-numpy python3-scipy python3-pil   # ../shared/tools checkers
  nodejs                              # tests/js: the Khronos glTF validator
  # render/ and shaders/: headless Vulkan on Mesa lavapipe, GLSL -> SPIR-V, images
  libvulkan-dev mesa-vulkan-drivers glslang-tools vulkan-validationlayers vulkan-tools libglm-dev libopenimageio-dev
  libembree-dev libtbb-dev            # bake/: Embree 3 rays, oneTBB texel tiles (GLM and OpenImageIO above)
  chromium                            # tests/export: the bake-all report page loads in a real browser
)

root=$(cd "$(dirname "$0")/.." && pwd)

# The npm packages of tests/js, installed from its lock file when it changed since the last run.
install_npm() {
  local js="$root/tests/js"
  if ! cmp -s "$js/package-lock.json" "$js/node_modules/.rectatlas-lock" 2>/dev/null; then
    echo "setup: npm ci in tests/js"
    (cd "$js" && npm ci --no-audit --no-fund --loglevel=error)
    cp "$js/package-lock.json" "$js/node_modules/.rectatlas-lock"
  fi
}

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  install_npm
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: run as root (missing: ${missing[*]})" >&2; exit 1; }
  sudo="sudo"
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
install_npm
