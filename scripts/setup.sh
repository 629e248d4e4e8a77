#!/usr/bin/env bash
# Installs every Debian package satsim needs (idempotent, non-interactive) and builds into build/.
#   scripts/setup.sh            install what is missing, configure, build
#   SATSIM_SKIP_BUILD=1 ...     install only
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  cmake make g++ pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  cyclonedds-dev cyclonedds-tools gpsd-clients
  libeigen3-dev libsundials-dev libspdlog-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libtinyxml2-dev
  libsqlite3-dev sqlite3 libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox
  iproute2 procps mmdebstrap zlib1g-dev libssl-dev openssl python3-yaml
  clang libclang-rt-14-dev libomp-14-dev
  libcivetweb-dev libjs-chart.js python3-websockets chromium fonts-dejavu-core
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[setup] installing: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "[setup] every package is installed"
fi

if [ "${SATSIM_SKIP_BUILD:-0}" != "1" ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo > build.configure.log 2>&1 || { cat build.configure.log; exit 1; }
  rm -f build.configure.log
  cmake --build build -j "$(nproc)"
fi
