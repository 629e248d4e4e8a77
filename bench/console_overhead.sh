#!/usr/bin/env bash
# The live console's cost to the lockstep loop (issue 23): the same scenario run N times with a console and
# two Foxglove clients subscribed to every channel (one of them reading nothing for its first 10 s: a slow
# client), and N times without, alternately (the machine's drift hits both); prints each run's
# loop steps/s, the medians, the slowdown, whether every truth.csv is byte-identical, and the frames the
# clients got and the console dropped.
#   bench/console_overhead.sh [N=3] [BUILD_DIR=build] [SCENARIO=scenarios/safe_mode_sso.yaml cut to 2 orbits]
# The clients: satsim-bench-console-client (C++, counts frames: the console's own cost); with
# SATSIM_BENCH_PYTHON_CLIENTS=1 tests/console/console_client.py instead (Python: the clients' own CPU on
# the same two cores shows too).
set -euo pipefail
n=${1:-3}
build=$(cd "${2:-build}" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/satsim-console-overhead.XXXXXX)
if [ -n "${3:-}" ]; then
  scenario=$(cd "$(dirname "$3")" && pwd)/$(basename "$3")
else
  scenario=$work/safe_mode_2orbits.yaml
  sed -e 's/^\(  duration_s:\).*/\1 11895/' -e 's/^\(  plots:\).*/\1 []/' "$src/scenarios/safe_mode_sso.yaml" > "$scenario"
fi
export SATSIM_DOMAIN_ID=${SATSIM_DOMAIN_ID:-47}
py=/usr/bin/python3   # (Debian's, with python3-websockets)
port=$($py -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
for i in $(seq 1 "$n"); do
  "$build/bin/satsim" run "$scenario" --no-plots --out "$work/con$i" --console "$port" > "$work/con$i.log" 2>&1 &
  run=$!
  for _ in $(seq 1 200); do grep -q "console: http" "$work/con$i.log" 2>/dev/null && break; sleep 0.05; done
  if [ "${SATSIM_BENCH_PYTHON_CLIENTS:-0}" = 1 ]; then
    $py "$src/tests/console/console_client.py" "ws://127.0.0.1:$port/" --all --seconds 600 > "$work/all$i.log" 2>&1 &
    a=$!
    $py "$src/tests/console/console_client.py" "ws://127.0.0.1:$port/" --all --stall-s 10 --seconds 600 > "$work/slow$i.log" 2>&1 &
    b=$!
  else
    "$build/bin/satsim-bench-console-client" "$port" > "$work/all$i.log" 2>&1 &
    a=$!
    "$build/bin/satsim-bench-console-client" "$port" --stall-s 10 > "$work/slow$i.log" 2>&1 &
    b=$!
  fi
  wait "$run"
  wait "$a" "$b" || true
  "$build/bin/satsim" run "$scenario" --no-plots --out "$work/bare$i" > /dev/null 2>&1
  echo "pair $i of $n done" >&2
done
python3 - "$work" "$n" <<'PY'
import json, re, statistics, sys
work, n = sys.argv[1], int(sys.argv[2])
def summary(d): return json.load(open(f"{work}/{d}/summary.json"))
con = [summary(f"con{i}") for i in range(1, n + 1)]
bare = [summary(f"bare{i}") for i in range(1, n + 1)]
c = [s["loop_steps_per_second"] for s in con]
b = [s["loop_steps_per_second"] for s in bare]
print("scenario                 :", con[0]["scenario"], f"({con[0]['steps']} steps)")
print("with console   steps/s   :", " ".join(f"{x:.0f}" for x in c), f"  median {statistics.median(c):.0f}")
print("without        steps/s   :", " ".join(f"{x:.0f}" for x in b), f"  median {statistics.median(b):.0f}")
print(f"ratio of medians         : {statistics.median(c) / statistics.median(b):.3f}")
pairs = [100 * (1 - x / y) for x, y in zip(c, b)]
print("slowdown per pair [%]    :", " ".join(f"{x:.1f}" for x in pairs), f"  median {statistics.median(pairs):.1f}")
same = all(open(f"{work}/con{i}/truth.csv", "rb").read() == open(f"{work}/bare{i}/truth.csv", "rb").read()
           for i in range(1, n + 1))
print("truth.csv byte-identical :", "yes" if same else "NO")
def frames(f):
    m = re.search(r"(\d+) message frames", open(f).read())
    return m.group(1) if m else "?"
print("frames (client, slow)    :", " ".join(f"{frames(f'{work}/all{i}.log')},{frames(f'{work}/slow{i}.log')}" for i in range(1, n + 1)))
def console_line(i):
    m = re.findall(r"console stopped: (\d+) samples shown, (\d+) frames dropped.*CPU ([0-9.]+) s user, ([0-9.]+) s system",
                   open(f"{work}/con{i}/logs/console.log").read())
    return f"{m[-1][0]} shown / {m[-1][1]} dropped / CPU {float(m[-1][2]) + float(m[-1][3]):.2f} s" if m else "?"
print("console                  :", "; ".join(console_line(i) for i in range(1, n + 1)))
PY
rm -rf "$work"
