#!/usr/bin/env bash
# The build without the middleware (-DSATSIM_WITH_DDS=OFF, build-nodds/): the libraries, the nodes, the
# in-process runner and their tests, linked without Fast DDS (docs/layering.md). scripts/test.sh runs it.
#   scripts/test-without-dds.sh [CTEST ARGS...]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build-nodds/CMakeCache.txt ]; then
  cmake -S . -B build-nodds -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSATSIM_WITH_DDS=OFF -DSATSIM_BUILD_BENCH=OFF \
    > build-nodds.configure.log 2>&1 || { cat build-nodds.configure.log; exit 1; }
  rm -f build-nodds.configure.log
fi
echo "[test-without-dds] building build-nodds/ (no Fast DDS) ..."
cmake --build build-nodds -j "$(nproc)" > build-nodds/build.log 2>&1 || { tail -50 build-nodds/build.log; exit 1; }
if ldd build-nodds/bin/satsim | grep -q libfastrtps; then
  echo "[test-without-dds] build-nodds/bin/satsim links libfastrtps" >&2
  exit 1
fi
cd build-nodds
ctest --output-on-failure --timeout 600 -j 2 "$@"
