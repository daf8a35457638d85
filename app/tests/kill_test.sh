#!/usr/bin/env bash
# app/tests/kill_test.sh BIN [TRIALS] — issue 9: a kill -9 at any moment leaves no file under
# its final name that is cut short, and summary.json only beside a complete set of one run.
#
# Two configurations with many large snapshots (10 × 100000 points, and 4 × 100000 at other
# times) are run once to completion as references. Then TRIALS runs (default 10), alternating
# the two and all with --force into one directory, are killed with SIGKILL: a third at a random
# moment of the whole run, the rest at a random moment after the writing has begun
# (the first change in the directory: the writing phase, where a cut matters). After each
# kill, in that directory:
#   - every CSV under its final name is byte-identical to one of the references' (so it ends
#     with a newline and has all its rows); every timeseries.png ends with PNG's IEND chunk;
#   - if summary.json is there it parses, and every file of its run is there and is that
#     run's, and no snapshot of the other run is left (no mix).
# Temporaries (".NAME.tmp-PID") may be left; the next --force removes them.
# Run by ctest (labels "cli", "slow") with the path of the built binary.
set -uo pipefail

BIN=${1:?usage: kill_test.sh path/to/stringimpact [TRIALS]}
TRIALS=${2:-10}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
failures=0
ok() { echo "ok    $1"; }
bad() { echo "FAIL  $1: $2"; failures=$((failures + 1)); }

# --resolution 4: the solve is cheap; the snapshots (1e6 values in all) make the files large.
COMMON=(run --solver moc --resolution 4 --set output.snapshot_points=100000)
CONF_A=(--set 'output.snapshot_times=[0.5,1,1.5,2,2.5,3,3.5,4,4.5,5]')
CONF_B=(--set 'output.snapshot_times=[0.25,0.75,1.25,1.75]')

for c in A B; do
  conf_var="CONF_$c[@]"
  start=$(date +%s%N)
  "$BIN" "${COMMON[@]}" "${!conf_var}" --output "$WORK/ref_$c" >/dev/null 2>"$WORK/ref_$c.err"
  rc=$?
  end=$(date +%s%N)
  if [[ $rc -ne 0 ]]; then
    echo "FAIL  reference $c: exit $rc"; cat "$WORK/ref_$c.err"; exit 1
  fi
  ms=$(((end - start) / 1000000))
  echo "reference $c: $(ls "$WORK/ref_$c" | wc -l) files, $(du -sh "$WORK/ref_$c" | cut -f1), $ms ms"
  eval "T_$c=$ms"
done

# check DIR: the invariants above; prints what it found, exit 1 on a violation.
check() {
  python3 - "$1" "$WORK/ref_A" "$WORK/ref_B" <<'EOF'
import json, os, re, sys
d, refs = sys.argv[1], {"A": sys.argv[2], "B": sys.argv[3]}
ours = re.compile(r"^(summary\.json|timeseries\.csv|timeseries\.png|snapshot_\d+\.csv)$")
temp = re.compile(r"^\.(.+)\.tmp-\d+$")
def data(p):
    with open(p, "rb") as f:
        return f.read()
ref_data = {c: {n: data(os.path.join(r, n)) for n in os.listdir(r)} for c, r in refs.items()}
problems, finals, temps = [], [], []
for n in sorted(os.listdir(d)):
    p = os.path.join(d, n)
    if temp.match(n):
        temps.append(n)
        continue
    if not ours.match(n):
        problems.append(f"unexpected file {n}")
        continue
    finals.append(n)
    b = data(p)
    if n.endswith(".csv"):
        if not b.endswith(b"\n"):
            problems.append(f"{n}: does not end with a newline ({len(b)} bytes)")
        if not any(ref_data[c].get(n) == b for c in refs):
            lines = b.count(b"\n")
            problems.append(f"{n}: not identical to a reference ({len(b)} bytes, {lines} lines)")
    elif n.endswith(".png"):
        if not (b.startswith(b"\x89PNG\r\n\x1a\n") and b.endswith(b"IEND\xaeB`\x82")):
            problems.append(f"{n}: not a complete PNG ({len(b)} bytes)")
if "summary.json" in finals:
    try:
        s = json.loads(data(os.path.join(d, "summary.json")))
        times = s["scene"]["output"]["snapshot_times"]
        conf = "A" if len(times) == 10 else "B"
        want = set(ref_data[conf])
        have = set(finals)
        if want - have:
            problems.append(f"summary.json ({conf}) but missing {sorted(want - have)}")
        if have - want:
            problems.append(f"summary.json ({conf}) beside files of another run: {sorted(have - want)}")
        for n in want & have:
            if n.endswith(".csv") and data(os.path.join(d, n)) != ref_data[conf][n]:
                problems.append(f"summary.json ({conf}) but {n} is the other run's")
    except Exception as e:
        problems.append(f"summary.json does not parse: {e}")
print(f"{len(finals)} final ({'with' if 'summary.json' in finals else 'no'} summary), "
      f"{len(temps)} temporary")
for p in problems:
    print("  " + p)
sys.exit(1 if problems else 0)
EOF
}

D="$WORK/out"
summaries=0
for ((i = 1; i <= TRIALS; i++)); do
  # W: about the length of the writing phase of that configuration, in ms.
  if ((i % 2)); then conf=("${CONF_A[@]}"); T=$T_A; W=700; else conf=("${CONF_B[@]}"); T=$T_B; W=350; fi
  mode=$((i % 3 == 0 ? 0 : 1))  # 0: anywhere in the run; 1: in the writing phase
  force=()
  [[ -d $D ]] && force=(--force)
  before=$(ls -la --full-time "$D" 2>/dev/null)
  "$BIN" "${COMMON[@]}" "${conf[@]}" --output "$D" "${force[@]}" >/dev/null 2>&1 &
  pid=$!
  if ((mode == 0)); then
    # (bash arithmetic, not python: its start-up would be part of the delay)
    ms=$((RANDOM * 32768 + RANDOM))
    ms=$((ms % (T * 11 / 10 + 1)))
    delay=$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))
    sleep "$delay"
    what="at ${delay} s"
  else
    # Wait for the first change in DIR (a file removed or created: the writing has begun),
    # or the end, then a random part of the writing phase.
    while kill -0 "$pid" 2>/dev/null && [[ $(ls -la --full-time "$D" 2>/dev/null) == "$before" ]]; do
      sleep 0.005
    done
    delay=$(printf '0.%03d' $((RANDOM % W)))
    sleep "$delay"
    what="${delay} s into the writing"
  fi
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  st=$?
  if ((st == 137)); then killed=killed; else killed="had finished (exit $st)"; fi
  sleep 0.3  # an orphaned gnuplot finishes writing its temporary
  if report=$(check "$D"); then
    ok "kill_$i ($killed $what): $report"
  else
    bad "kill_$i ($killed $what)" "$report"
  fi
  [[ -e $D/summary.json ]] && summaries=$((summaries + 1))
done
echo "$summaries of $TRIALS trials left a summary.json (a complete set)"

# Finally one run to completion over whatever the kills left: the set is complete and
# nothing temporary is left.
"$BIN" "${COMMON[@]}" "${CONF_B[@]}" --output "$D" --force >/dev/null 2>&1
rc=$?
if report=$(check "$D") && [[ $rc -eq 0 && -e $D/summary.json ]] && ! ls -A "$D" | grep -q tmp-; then
  ok "complete_after_kills: $report"
else
  bad complete_after_kills "exit $rc: $report"
fi

if [[ $failures -ne 0 ]]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all checks passed"
