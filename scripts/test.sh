#!/usr/bin/env bash
# The whole test suite: unit, integration (real processes over DDS) and reference tests, via CTest;
# then the build without the middleware (scripts/test-without-dds.sh) and its tests.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/fuzz.sh --build   # the libFuzzer targets (clang, build-fuzz/): CTest's fuzz_short runs them
rc=0
(cd build && ctest --output-on-failure --timeout 600 -j 2 "$@") || rc=$?
scripts/test-without-dds.sh || rc=$((rc == 0 ? 1 : rc))   # the build without the middleware, and its tests
exit $rc
