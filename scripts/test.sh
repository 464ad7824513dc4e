#!/usr/bin/env bash
# Sets everything up and runs the whole test suite: the release build (g++ -Werror), then the
# sanitizer build (clang ASan + UBSan) with the same tests plus a short libFuzzer run per reader.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
start=$(date +%s)
bash "$root/scripts/setup.sh"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
jobs=${RA_JOBS:-$(nproc)}

bash "$root/scripts/build.sh" release
(cd "$root/build/release" && ctest -j "$jobs" --output-on-failure)

bash "$root/scripts/build.sh" sanitize
(cd "$root/build/sanitize" && ctest -j "$jobs" --output-on-failure)

echo "test.sh: everything passed in $(( $(date +%s) - start )) s"
