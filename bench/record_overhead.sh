#!/usr/bin/env bash
# The recorder's cost to the lockstep loop (issue 8): tumble.yaml stretched to 24,000 steps, run N times
# recorded and N times not, alternately (the machine's drift hits both), over DDS; prints the steps/s of
# each run, the medians, the slowdown, and what the recordings hold (messages, lost samples, recorder CPU).
#   bench/record_overhead.sh [N=5] [BUILD_DIR=build] [SCENARIO]
# SCENARIO: run that scenario as it is instead (e.g. scenarios/safe_mode_sso.yaml, the default run).
set -euo pipefail
n=${1:-5}
build=$(cd "${2:-build}" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/satsim-record-overhead.XXXXXX)
if [ -n "${3:-}" ]; then
  scenario=$(cd "$(dirname "$3")" && pwd)/$(basename "$3")
else
  scenario=$work/tumble_long.yaml
  sed -e 's/^\(  duration_s:\).*/\1 24000/' -e 's/^\(  plots:\).*/\1 []/' "$src/scenarios/tumble.yaml" > "$scenario"
fi
export SATSIM_DOMAIN_ID=${SATSIM_DOMAIN_ID:-47}
for i in $(seq 1 "$n"); do
  "$build/bin/satsim" run "$scenario" --no-plots --out "$work/rec$i" > /dev/null 2>&1
  "$build/bin/satsim" run "$scenario" --no-plots --no-record --out "$work/norec$i" > /dev/null 2>&1
  echo "pair $i of $n done" >&2
done
python3 - "$work" "$n" <<'PY'
import json, sqlite3, statistics, sys
work, n = sys.argv[1], int(sys.argv[2])
def summary(d): return json.load(open(f"{work}/{d}/summary.json"))
rec = [summary(f"rec{i}") for i in range(1, n + 1)]
norec = [summary(f"norec{i}") for i in range(1, n + 1)]
r = [s["loop_steps_per_second"] for s in rec]
u = [s["loop_steps_per_second"] for s in norec]
print("steps per run      :", rec[0]["steps"])
print("recorded   steps/s :", " ".join(f"{x:.0f}" for x in r), f"  median {statistics.median(r):.0f}")
print("unrecorded steps/s :", " ".join(f"{x:.0f}" for x in u), f"  median {statistics.median(u):.0f}")
print(f"slowdown (median)  : {100 * (1 - statistics.median(r) / statistics.median(u)):.1f} %")
pairs = [100 * (1 - a / b) for a, b in zip(r, u)]
print("slowdown per pair  :", " ".join(f"{x:.1f}" for x in pairs), f"  median {statistics.median(pairs):.1f} %")
msgs = [sqlite3.connect(f"{work}/rec{i}/record.db").execute("select count(*) from messages").fetchone()[0] for i in range(1, n + 1)]
print("messages recorded  :", " ".join(map(str, msgs)))
print("lost samples       :", " ".join(str(s.get("recording", {}).get("lost_samples", "?")) for s in rec))
import re
cpu = []
for i in range(1, n + 1):
    m = re.search(r"recorder CPU ([0-9.]+) s user, ([0-9.]+) s system", open(f"{work}/rec{i}/logs/recorder.log").read())
    cpu.append(f"{float(m.group(1)) + float(m.group(2)):.2f}" if m else "?")
print("recorder CPU [s]   :", " ".join(cpu))
PY
rm -rf "$work"
