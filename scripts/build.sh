#!/usr/bin/env bash
# Configures and builds one flavour of rectatlas. Usage: scripts/build.sh release|sanitize
#   release   g++, -O2, warnings as errors                        -> build/release
#   sanitize  clang, ASan + UBSan, libFuzzer targets, -Werror      -> build/sanitize
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
flavour=${1:-release}
jobs=${RA_JOBS:-$(nproc)}
case "$flavour" in
  release)
    cmake -S "$root" -B "$root/build/release" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS= -DRA_WERROR=ON ;;
  sanitize)
    CC=clang CXX=clang++ cmake -S "$root" -B "$root/build/sanitize" -G Ninja \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS= -DRA_WERROR=ON -DRA_SANITIZE=ON -DRA_FUZZ=ON ;;
  *) echo "usage: $0 release|sanitize" >&2; exit 1 ;;
esac
cmake --build "$root/build/$flavour" -j "$jobs"
