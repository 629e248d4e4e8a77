#!/usr/bin/env bash
# The whole test suite: unit, integration (real processes over DDS) and reference tests, via CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cd build
ctest --output-on-failure --timeout 600 -j 2 "$@"
