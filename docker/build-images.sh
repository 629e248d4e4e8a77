#!/usr/bin/env bash
# Builds the images satsim runs in (docs/docker.md), from this machine alone (no registry):
#   1. satsim-base:bookworm — a Debian 12 root file system made with mmdebstrap from Debian's packages
#      (the runtime libraries of the project's executables and the Fast DDS discovery server), loaded with
#      `docker import`. Built once; SATSIM_REBUILD_BASE=1 rebuilds it.
#   2. satsim:latest — the project's own build (build/bin, the DDS profiles, the scenarios) on top of it,
#      rebuilt whenever the binaries changed (their hash is the image's label).
# Usage: docker/build-images.sh [BUILD_DIR]   (default build/)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
BASE=satsim-base:bookworm
IMAGE=satsim:latest
RUNTIME_PACKAGES=libfastcdr1,libfastrtps2.9,libfoonathan-memory0.7.2,libtinyxml2-9,libssl3,libfmt9,libspdlog1.10,libyaml-cpp0.7,libsqlite3-0,libsundials-cvode6,libstdc++6,fastdds-tools,procps

[ -x "$BUILD/bin/satsim-plant" ] || { echo "[docker] no build in $BUILD/ (run scripts/setup.sh first)" >&2; exit 1; }

if [ "${SATSIM_REBUILD_BASE:-0}" = "1" ] || ! docker image inspect "$BASE" > /dev/null 2>&1; then
  if ! command -v mmdebstrap > /dev/null; then
    echo "[docker] installing mmdebstrap"
    apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends mmdebstrap
  fi
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  echo "[docker] building $BASE with mmdebstrap (Debian 12 minbase + runtime libraries)"
  mmdebstrap --quiet --variant=minbase --include="$RUNTIME_PACKAGES" \
    --dpkgopt='path-exclude=/usr/share/{doc,man,locale}/*' --dpkgopt='path-include=/usr/share/locale/locale.alias' \
    bookworm "$tmp/base.tar" http://deb.debian.org/debian
  docker import --change 'ENV LANG=C.UTF-8' --change 'CMD ["/bin/bash"]' "$tmp/base.tar" "$BASE" > /dev/null
  echo "[docker] $BASE: $(docker image inspect -f '{{.Size}}' "$BASE" | awk '{printf "%.0f MB", $1/1e6}')"
fi

# The project image: rebuilt when the binaries, profiles or scenarios changed.
hash=$( { (cd "$BUILD" && { find bin lib -maxdepth 1 -type f -print0; find share -type f -print0; } | sort -z | xargs -0 sha256sum)
          find scenarios docker/satsim_profiles_docker.xml -type f -print0 | sort -z | xargs -0 sha256sum; } \
        | sha256sum | cut -c1-16)
if [ "$(docker image inspect -f '{{index .Config.Labels "satsim.build"}}' "$IMAGE" 2>/dev/null || true)" = "$hash" ]; then
  echo "[docker] $IMAGE is up to date ($hash)"
  exit 0
fi
ctx=$(mktemp -d)
trap 'rm -rf "$ctx" ${tmp:-}' EXIT
mkdir -p "$ctx/opt/satsim"
cp -a "$BUILD/bin" "$BUILD/share" "$ctx/opt/satsim/"
mkdir -p "$ctx/opt/satsim/lib"
cp -a "$BUILD"/lib/*.so* "$ctx/opt/satsim/lib/" 2>/dev/null || true
# (The console runs beside a run, on the host: docs/console.md; its web library is not in the image.)
rm -f "$ctx/opt/satsim/bin/"satsim-bench-* "$ctx/opt/satsim/bin/"satsim-*-study "$ctx/opt/satsim/bin/satsim-console"
# Debug information stays in build/; the image gets the code only.
strip --strip-debug "$ctx/opt/satsim/bin/"* "$ctx/opt/satsim/lib/"* 2>/dev/null || true
cp -a scenarios "$ctx/opt/satsim/scenarios"
cp docker/satsim_profiles_docker.xml "$ctx/opt/satsim/share/satsim/satsim_profiles_docker.xml"
cat > "$ctx/Dockerfile" <<DOCKERFILE
FROM $BASE
COPY opt /opt
ENV PATH=/opt/satsim/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \\
    SATSIM_DDS_PROFILE=/opt/satsim/share/satsim/satsim_profiles_docker.xml \\
    SATSIM_DDS_DATA_SHARING=off \\
    LD_LIBRARY_PATH=/opt/satsim/lib
LABEL satsim.build=$hash
WORKDIR /opt/satsim
DOCKERFILE
echo "[docker] building $IMAGE ($hash)"
docker build -q -t "$IMAGE" "$ctx" > /dev/null
echo "[docker] $IMAGE ready"
