#!/usr/bin/env bash
# The whole test suite: unit, integration (real processes over DDS) and reference tests, via CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/fuzz.sh --build   # the libFuzzer targets (clang, build-fuzz/): CTest's fuzz_short runs them
cd build
ctest --output-on-failure --timeout 600 -j 2 "$@"
