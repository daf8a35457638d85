#!/usr/bin/env bash
# app/tests/hostile_output_test.sh BIN — issue 9: nothing the user types is executed, and
# output directories are never half-written, never followed out through a link, never a mix
# of two runs.
#
#  - every user string that reaches a plot (sweep --x-label, run/sweep --output, file and
#    directory names) with a control character is refused: exit 2, the flag named, nothing
#    created, nothing run;
#  - printable strings full of gnuplot and shell syntax (quotes, semicolons, backticks, $(),
#    system '...', @macros, backslashes) are accepted, the PNG is produced, and the label
#    reaches gnuplot literally, as an argument (a wrapper records gnuplot's argv and script);
#  - no PWNED file appears anywhere;
#  - --force over links to files outside DIR replaces the links, the outside files unchanged;
#  - --force removes the previous run's files (snapshot_1..3.csv after a run with one);
#  - a gnuplot failure is a warning with its message; no gnuplot is one note.
# Run by ctest (label "cli") with the path of the built binary.
set -uo pipefail

BIN=${1:?usage: hostile_output_test.sh path/to/stringimpact}
BIN=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
failures=0
BND="$ROOT/scenes/bounded_canonical.toml"
TAG="PWNED_$$_$RANDOM"   # the file every injection attempt tries to create

ok() { echo "ok    $1"; }
bad() { echo "FAIL  $1: $2"; sed 's/^/      stderr: /' "$WORK/err"; failures=$((failures + 1)); }

# run ARGS...: in $WORK/cwd; stdout in $WORK/out, stderr in $WORK/err, status in $RC.
mkdir -p "$WORK/cwd"
run() {
  (cd "$WORK/cwd" && "$BIN" "$@") >"$WORK/out" 2>"$WORK/err"
  RC=$?
}

# no_pwned NAME: no file whose name contains $TAG anywhere we could have written (the
# directories made on purpose with the tag in their names end in "_dir_...": not counted).
no_pwned() {
  local found
  found=$(find "$WORK" "$ROOT" /tmp "${HOME:-/nonexistent}" -maxdepth 5 -name "*$TAG*" \
            -not -name "*_dir_*" 2>/dev/null | head -5)
  if [[ -n $found ]]; then
    bad "$1" "a command ran: $found"
    # Removed where we may (the tag is this run's own), so that later checks stand alone.
    find "$WORK" -name "*$TAG*" -not -name "*_dir_*" -exec rm -rf -- {} + 2>/dev/null
    return 1
  fi
  return 0
}

SWEEP=(sweep "$BND" --solver analytic --vary impactor.mass --from 1 --to 5 --points 11)

# --- control characters: refused, naming the flag, nothing created -------------------------
# refused_ctl NAME FLAG DIR ARGS...: exit 2, stdout empty, stderr names FLAG, DIR not created.
refused_ctl() {
  local name=$1 flag=$2 dir=$3
  shift 3
  run "$@"
  if [[ $RC -ne 2 ]]; then bad "$name" "exit $RC, expected 2"; return; fi
  if [[ -s $WORK/out ]]; then bad "$name" "stdout not empty"; return; fi
  if ! grep -q -- "stringimpact: error: option '$flag': contains the control character" "$WORK/err"; then
    bad "$name" "stderr does not name $flag"; return
  fi
  if [[ -e $dir ]]; then bad "$name" "created $dir"; return; fi
  no_pwned "$name" && ok "$name"
}

NL_SYSTEM=$(printf "x'\nsystem 'touch %s'\n#" "$TAG")
refused_ctl xlabel_newline_system --x-label "$WORK/cwd/s1" "${SWEEP[@]}" --output "$WORK/cwd/s1" --x-label "$NL_SYSTEM"
refused_ctl xlabel_newline_dq --x-label "$WORK/cwd/s2" "${SWEEP[@]}" --output "$WORK/cwd/s2" --x-label "$(printf 'x"\nsystem "touch %s"\n#' "$TAG")"
refused_ctl xlabel_cr --x-label "$WORK/cwd/s3" "${SWEEP[@]}" --output "$WORK/cwd/s3" --x-label "$(printf 'a\rb')"
refused_ctl xlabel_tab --x-label "$WORK/cwd/s4" "${SWEEP[@]}" --output "$WORK/cwd/s4" --x-label "$(printf 'a\tb')"
refused_ctl xlabel_escape --x-label "$WORK/cwd/s5" "${SWEEP[@]}" --output "$WORK/cwd/s5" --x-label "$(printf 'a\033[31mb')"
refused_ctl xlabel_del --x-label "$WORK/cwd/s6" "${SWEEP[@]}" --output "$WORK/cwd/s6" --x-label "$(printf 'a\177b')"
O1=$(printf "o\nsystem 'touch %s'\n#" "$TAG")
refused_ctl run_output_newline_system --output "$WORK/cwd/$O1" run --output "$O1"
refused_ctl run_output_newline_system_abs --output "$WORK/cwd/$O1" run --output "$WORK/cwd/$O1"
refused_ctl sweep_output_newline_system --output "$WORK/cwd/$O1" "${SWEEP[@]}" --output "$O1"
refused_ctl run_output_tab --output "$WORK/cwd/$(printf 'a\tb')" run --output "$(printf 'a\tb')"
# A control character in a parent directory's name counts too.
refused_ctl run_output_parent_newline --output "$WORK/cwd/$(printf 'p\nq')" run --output "$(printf 'p\nq')/out"

# run --output "victim.txt<newline>x" used to overwrite victim.txt with a PNG.
echo "victim, unchanged" >"$WORK/cwd/victim.txt"
run run --output "$(printf 'victim.txt\nx')"
if [[ $RC -ne 2 ]]; then bad victim_txt "exit $RC, expected 2"
elif [[ $(cat "$WORK/cwd/victim.txt") != "victim, unchanged" ]]; then bad victim_txt "victim.txt was changed"
elif ! grep -q -- "option '--output'" "$WORK/err"; then bad victim_txt "stderr does not name --output"
elif [[ $(ls -A "$WORK/cwd") != victim.txt ]]; then bad victim_txt "created: $(ls -A "$WORK/cwd")"
else ok victim_txt; fi

# --- printable but nasty: accepted, plotted, literal ----------------------------------------
# A gnuplot wrapper on PATH records its arguments (NUL-separated) and the script, then runs the
# real gnuplot with them.
REAL_GNUPLOT=$(command -v gnuplot || true)
mkdir -p "$WORK/wrap"
if [[ -n $REAL_GNUPLOT ]]; then
  cat >"$WORK/wrap/gnuplot" <<EOF
#!/bin/bash
printf '%s\0' "\$@" >"$WORK/gp_args"
cp -- "\$2" "$WORK/gp_script" 2>/dev/null
pwd >"$WORK/gp_cwd"
exec "$REAL_GNUPLOT" "\$@"
EOF
  chmod +x "$WORK/wrap/gnuplot"
fi
WPATH="$WORK/wrap:$PATH"

# arg_is N VALUE: the N-th recorded gnuplot argument (0 = argv[1]) is VALUE exactly.
arg_is() {
  python3 - "$WORK/gp_args" "$1" "$2" <<'EOF'
import sys
args = open(sys.argv[1], "rb").read().split(b"\0")[:-1]
want = sys.argv[3].encode()
got = args[int(sys.argv[2])] if int(sys.argv[2]) < len(args) else None
sys.exit(0 if got == want else 1)
EOF
}

LABELS=(
  "x'"
  'x"'
  "it's \"quoted\""
  "a; system 'touch $TAG'"
  "system 'touch $TAG'"
  "\`touch $TAG\`"
  "\$(touch $TAG)"
  "'; system 'touch $TAG'; '"
  "\"; system \"touch $TAG\"; \""
  "\\\" . system(\"touch $TAG\") . \\\""
  "@ARG1 {x} # not a comment"
  'beta = m/(2 rho L) é β'
)
i=0
for label in "${LABELS[@]}"; do
  i=$((i + 1))
  name="nasty_label_$i"
  dir="$WORK/cwd/label_$i"
  rm -f "$WORK/gp_args" "$WORK/gp_script" "$WORK/gp_cwd"
  PATH=$WPATH run "${SWEEP[@]}" --output "$dir" --x-label "$label"
  if [[ $RC -ne 0 ]]; then bad "$name" "exit $RC for label [$label]"; continue; fi
  no_pwned "$name" || continue
  if [[ -z $REAL_GNUPLOT ]]; then ok "$name (no gnuplot: not plotted)"; continue; fi
  if [[ ! -s $dir/sweep.png ]]; then bad "$name" "no sweep.png for label [$label]"; continue; fi
  # gnuplot -c SCRIPT OUT TITLE XLABEL: the label is argument 5, as given.
  if ! arg_is 4 "$label"; then bad "$name" "gnuplot did not get the label literally as ARG3"; continue; fi
  if grep -qF -- "$TAG" "$WORK/gp_script"; then bad "$name" "the user string is in the script text"; continue; fi
  if [[ $(cat "$WORK/gp_cwd") != "$(cd "$dir" && pwd)" ]]; then bad "$name" "gnuplot did not run in DIR"; continue; fi
  if ! head -n 1 "$dir/sweep.csv" | grep -qF -- "($label)"; then bad "$name" "label not literal in sweep.csv"; continue; fi
  if ls -A "$dir" | grep -q 'tmp-'; then bad "$name" "temporaries left: $(ls -A "$dir")"; continue; fi
  ok "$name"
done

# Directory names (the --output path) full of the same syntax: accepted, plotted, nothing run.
DIRS=(
  "o'_dir_$TAG"
  "o\"_dir_$TAG"
  "o;system 'touch $TAG'_dir_"
  "o\`touch $TAG\`_dir_"
  "o\$(touch $TAG)_dir_"
  "-o_dir_ #@x"
)
i=0
for d in "${DIRS[@]}"; do
  i=$((i + 1))
  name="nasty_output_dir_$i"
  rm -f "$WORK/gp_args"
  PATH=$WPATH run run --output "./$d"
  if [[ $RC -ne 0 ]]; then bad "$name" "run: exit $RC for --output [$d]"; continue; fi
  if [[ -n $REAL_GNUPLOT && ! -s "$WORK/cwd/$d/timeseries.png" ]]; then bad "$name" "no timeseries.png"; continue; fi
  if [[ -n $REAL_GNUPLOT ]] && grep -qaF -- "_dir_" "$WORK/gp_args"; then bad "$name" "the directory name reached gnuplot"; continue; fi
  PATH=$WPATH run "${SWEEP[@]}" --output "./$d/sweep" --x-label "$d"
  if [[ $RC -ne 0 ]]; then bad "$name" "sweep: exit $RC for --output [$d/sweep]"; continue; fi
  if [[ -n $REAL_GNUPLOT && ! -s "$WORK/cwd/$d/sweep/sweep.png" ]]; then bad "$name" "no sweep.png"; continue; fi
  no_pwned "$name" && ok "$name"
done

# --- links: --force never writes through a link out of DIR ----------------------------------
L="$WORK/cwd/linked"
run run --output "$L" --set 'output.snapshot_times=[0.5]'
for f in summary.json timeseries.csv timeseries.png snapshot_0.csv; do
  echo "outside $f" >"$WORK/outside_$f"
  rm -f "$L/$f"
  ln -s "$WORK/outside_$f" "$L/$f"
done
mkdir -p "$WORK/outside_dir" && echo precious >"$WORK/outside_dir/precious"
ln -s "$WORK/outside_dir" "$L/snapshot_7.csv"
run run --output "$L" --force --set 'output.snapshot_times=[0.5]'
status="ok"
[[ $RC -eq 0 ]] || status="exit $RC"
for f in summary.json timeseries.csv timeseries.png snapshot_0.csv; do
  [[ $(cat "$WORK/outside_$f") == "outside $f" ]] || status="$WORK/outside_$f was overwritten"
  [[ -L $L/$f ]] && status="$L/$f is still a link"
done
[[ $(cat "$WORK/outside_dir/precious") == precious ]] || status="outside_dir changed"
[[ -e $L/snapshot_7.csv || -L $L/snapshot_7.csv ]] && status="the link snapshot_7.csv (ours by name) was not removed"
python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$L/summary.json" 2>/dev/null || status="summary.json not the new record"
if [[ $status == ok ]]; then ok force_over_links; else bad force_over_links "$status"; fi

# The same for sweep's files.
SL="$WORK/cwd/sweep_linked"
run "${SWEEP[@]}" --output "$SL"
for f in sweep.csv jumps.json sweep.png; do
  echo "outside $f" >"$WORK/outside_s_$f"
  rm -f "$SL/$f"
  ln -s "$WORK/outside_s_$f" "$SL/$f"
done
run "${SWEEP[@]}" --output "$SL" --force
status="ok"
[[ $RC -eq 0 ]] || status="exit $RC"
for f in sweep.csv jumps.json sweep.png; do
  [[ $(cat "$WORK/outside_s_$f") == "outside $f" ]] || status="outside $f was overwritten"
  [[ -L $SL/$f ]] && status="$SL/$f is still a link"
done
if [[ $status == ok ]]; then ok sweep_force_over_links; else bad sweep_force_over_links "$status"; fi

# A directory under one of our names cannot be replaced: refused before the solve.
D="$WORK/cwd/dir_named_ours"
mkdir -p "$D/summary.json"
run run --output "$D" --force
if [[ $RC -eq 2 ]] && grep -q "option '--output'.*is a directory" "$WORK/err" && [[ -d $D/summary.json && $(ls -A "$D") == summary.json ]]; then
  ok force_over_directory_refused
else bad force_over_directory_refused "exit $RC"; fi

# --- stale files: --force replaces the previous run's files, never mixes two runs -----------
S="$WORK/cwd/stale"
run run --output "$S" --set 'output.snapshot_times=[0.5,1,1.5,2]'
first=$RC
echo mine >"$S/notes.txt"
run run --output "$S" --force --set 'output.snapshot_times=[3]'
got=$(cd "$S" && ls -A | sort | tr '\n' ' ')
want="notes.txt snapshot_0.csv summary.json timeseries.csv "
[[ -n $REAL_GNUPLOT ]] && want="notes.txt snapshot_0.csv summary.json timeseries.csv timeseries.png "
if [[ $first -ne 0 || $RC -ne 0 ]]; then bad stale_snapshots "exit $first / $RC"
elif [[ $got != "$want" ]]; then bad stale_snapshots "files: $got (want $want)"
elif ! head -n 1 "$S/snapshot_0.csv" | grep -q '^# t = 3$'; then bad stale_snapshots "snapshot_0.csv is not the new run's"
elif [[ $(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["scene"]["output"]["snapshot_times"])' "$S/summary.json") != "[3.0]" ]]; then
  bad stale_snapshots "summary.json is not the new run's"
else ok stale_snapshots; fi

# A sweep over a run's directory (--force) removes the run's files too: one set per DIR.
# (A sweep's DIR also holds its manifest, its journal and timings.csv: issue 12.)
run "${SWEEP[@]}" --output "$S" --force
got=$(cd "$S" && ls -A | sort | tr '\n' ' ')
want="jumps.json notes.txt sweep-manifest.json sweep-points.jsonl sweep.csv timings.csv "
[[ -n $REAL_GNUPLOT ]] && want="jumps.json notes.txt sweep-manifest.json sweep-points.jsonl sweep.csv sweep.png timings.csv "
if [[ $RC -eq 0 && $got == "$want" ]]; then ok sweep_replaces_run; else bad sweep_replaces_run "exit $RC, files: $got"; fi

# --- gnuplot failing, or absent -------------------------------------------------------------
mkdir -p "$WORK/failbin" "$WORK/nopng" "$WORK/empty"
printf '#!/bin/sh\necho "gnuplot: fake failure for the test" >&2\nexit 1\n' >"$WORK/failbin/gnuplot"
printf '#!/bin/sh\nexit 0\n' >"$WORK/nopng/gnuplot"
chmod +x "$WORK/failbin/gnuplot" "$WORK/nopng/gnuplot"
PATH="$WORK/failbin" run run --output "$WORK/cwd/gpfail"
if [[ $RC -eq 0 ]] && grep -q "^stringimpact: warning: gnuplot failed on timeseries.png: exit status 1: gnuplot: fake failure for the test" "$WORK/err" \
   && [[ ! -e $WORK/cwd/gpfail/timeseries.png && -s $WORK/cwd/gpfail/summary.json ]] \
   && ! ls -A "$WORK/cwd/gpfail" | grep -q tmp-; then
  ok gnuplot_failure_warned
else bad gnuplot_failure_warned "exit $RC"; fi
PATH="$WORK/nopng" run "${SWEEP[@]}" --output "$WORK/cwd/gpnopng"
if [[ $RC -eq 0 ]] && grep -q "^stringimpact: warning: gnuplot failed on sweep.png: exit status 0 but no PNG" "$WORK/err" \
   && [[ ! -e $WORK/cwd/gpnopng/sweep.png && -s $WORK/cwd/gpnopng/jumps.json ]]; then
  ok gnuplot_no_png_warned
else bad gnuplot_no_png_warned "exit $RC"; fi
PATH="$WORK/empty" run run --output "$WORK/cwd/gpnone"
if [[ $RC -eq 0 && $(grep -c "gnuplot" "$WORK/err") -eq 1 ]] && grep -q "^stringimpact: note: gnuplot is not installed" "$WORK/err"; then
  ok gnuplot_missing_one_note
else bad gnuplot_missing_one_note "exit $RC"; fi

no_pwned final_no_pwned && ok final_no_pwned

if [[ $failures -ne 0 ]]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all checks passed"
