#!/usr/bin/env bash
# The main job: the default scenario across real processes, ending with a short summary.
#   scripts/run.sh [SCENARIO] [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
scenario="${1:-scenarios/safe_mode_sso.yaml}"
out="${2:-out/$(basename "$scenario" .yaml)}"
scripts/setup.sh
exec build/bin/satsim run "$scenario" --out "$out"
