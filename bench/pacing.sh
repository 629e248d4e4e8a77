#!/usr/bin/env bash
# Hardware-in-the-loop pacing (issue 20, docs/runtime.md): tumble.yaml in paced mode at pace 1.0 with the
# magnetometer a bridged unit on a serial line (satsim-fake-magnetometer serving a pseudo-terminal), for
# MINUTES of wall time, quiet and then under two CPU hogs (one busy loop per core); prints summary.json's
# `pacing` of each (lateness of every step against the wall clock: p50, p99, max, steps over 1 ms).
#   bench/pacing.sh [MINUTES=10] [BUILD_DIR=build] [PACED_STEP_S=0.05]
# PACING_RUNS="quiet hogs" (the default) chooses the runs.
set -euo pipefail
minutes=${1:-10}
build=$(cd "${2:-build}" && pwd)
step=${3:-0.05}
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/satsim-pacing.XXXXXX)
export SATSIM_DOMAIN_ID=${SATSIM_DOMAIN_ID:-49}
duration=$(python3 -c "print(int($minutes * 60))")
scenario=$work/paced.yaml
python3 - "$src/scenarios/tumble.yaml" "$scenario" "$duration" "$step" "$work/magnetometer.tty" <<'PY'
import sys, yaml
src, out, duration, step, tty = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
class Loader(yaml.SafeLoader):   # (dates stay text: the scenario wants ISO 8601 as written)
    pass
Loader.yaml_implicit_resolvers = {k: [r for r in v if r[0] != "tag:yaml.org,2002:timestamp"]
                                  for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
s = yaml.load(open(src), Loader=Loader)
s["scenario"]["duration_s"] = duration
s["scenario"].pop("plots", None)
s["runtime"] = {"mode": "paced", "pace": 1.0, "paced_step_s": step, "node_timeout_s": 5}
for i, n in enumerate(s["nodes"]):
    if n["name"] == "magnetometer":
        s["nodes"][i] = {"name": "magnetometer", "kind": "magnetometer_bridge", "process": "devices", "rate_hz": 1,
                         "tty": tty, "baud": 115200, "framing": "8N1"}
yaml.safe_dump(s, open(out, "w"), sort_keys=False)
PY
run() {   # $1: label
  "$build/bin/satsim-fake-magnetometer" --pty "$work/magnetometer.tty" --noise-nT 50 --seed 7 2> "$work/unit-$1.log" &
  local unit=$!
  for _ in $(seq 50); do [ -e "$work/magnetometer.tty" ] && break; sleep 0.1; done
  "$build/bin/satsim" run "$scenario" --no-plots --no-record --out "$work/$1" > "$work/$1.txt" 2>&1 || {
    echo "run $1 failed: $work/$1.txt" >&2; kill $unit 2>/dev/null; exit 1; }
  wait $unit || true
  python3 - "$work/$1/summary.json" "$1" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
p = s["pacing"]
print(f"{sys.argv[2]:>6}: {p['steps']} steps of {s['sim_duration_s']:.0f} s, lateness p50 {p['lateness_p50_ms']:.3f} ms, "
      f"p99 {p['lateness_p99_ms']:.3f} ms, max {p['lateness_max_ms']:.3f} ms, {p['late_over_1ms']} over 1 ms; "
      f"bridge samples {s['metrics'].get('bridge_samples')}")
PY
}
echo "paced at pace 1.0, step ${step} s, ${minutes} min per run, magnetometer bridged on a pty; in $work" >&2
for r in ${PACING_RUNS:-quiet hogs}; do
  case $r in
    quiet) run quiet ;;
    hogs)
      hogs=()
      for _ in 1 2; do ( while :; do :; done ) & hogs+=($!); done
      trap 'kill ${hogs[*]} 2>/dev/null || true' EXIT
      run hogs
      kill "${hogs[@]}" 2>/dev/null || true
      trap - EXIT ;;
    *) echo "PACING_RUNS: unknown run '$r' (quiet, hogs)" >&2; exit 2 ;;
  esac
done
