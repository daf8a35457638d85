#!/usr/bin/env bash
# app/tests/plot_format_test.sh BIN — issue 24, "Pictures a referee accepts": --plot-format
# png|pdf|svg on run --output, sweep (--vary and --grid) and validate --output.
#
#  - an unknown format (gif, PNG, empty) is a usage error: exit 2, stdout empty, stderr names
#    --plot-format and the formats, the output directory not created;
#  - each format writes the picture under its extension (a PNG, a PDF, an SVG by their first
#    bytes) and no other picture; --force with another format replaces the previous picture;
#  - the SVG's text: our labels in enhanced UTF-8 (t / μ, φ₀), the user's --x-label as typed
#    (markup characters not read as markup).
# Without gnuplot the pictures are not checked (a note, never a pass of those checks).
# Run by ctest (label "cli") with the path of the built binary; a few seconds.
set -uo pipefail

BIN=${1:?usage: plot_format_test.sh path/to/stringimpact}
BIN=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
source "$(dirname "${BASH_SOURCE[0]}")/testlib.sh"  # WORK, failures, ok, bad, run
BND="$ROOT/scenes/bounded_canonical.toml"
SWEEP=(sweep "$BND" --solver analytic --vary impactor.mass --from 1 --to 5 --points 11)
GRID=(sweep --solver moc --tol 1e-3 --grid impactor.mass=1:3:3 --grid impactor.angle_deg=0:60:5)
VALIDATE=(validate --quick --solver moc)
HAVE_GP=0
command -v gnuplot >/dev/null 2>&1 && HAVE_GP=1
((HAVE_GP)) || echo "note: gnuplot is not installed: the pictures are not checked"

# magic FILE: png, pdf, svg or ? by its first bytes.
magic() {
  local h
  h=$(head -c 5 -- "$1" | od -An -c | tr -d ' \n')
  case $h in
    211PNG*) echo png ;;
    %PDF-) echo pdf ;;
    "<?xml" | "<svg"*) echo svg ;;
    *) echo "?" ;;
  esac
}

# --- unknown formats: exit 2, nothing written ------------------------------------------------
i=0
for f in gif PNG "" "png;x"; do
  for verb in run sweep validate; do
    i=$((i + 1))
    dir=$WORK/refused_$i
    case $verb in
      run) run run --output "$dir" --plot-format "$f" ;;
      sweep) run "${SWEEP[@]}" --output "$dir" --plot-format "$f" ;;
      validate) run "${VALIDATE[@]}" --output "$dir" --plot-format "$f" ;;
    esac
    name="refused_${verb}_[$f]"
    if [[ $RC -ne 2 ]]; then bad "$name" "exit $RC, expected 2"
    elif [[ -s $WORK/out ]]; then bad "$name" "stdout not empty"
    elif ! grep -qF -- "stringimpact: error: option '--plot-format': unknown format '$f'; the formats are png, pdf, svg" "$WORK/err"; then
      bad "$name" "stderr does not name --plot-format and the formats"
    elif [[ -e $dir ]]; then bad "$name" "created $dir"
    else ok "$name"; fi
  done
done

# pictures DIR NAME EXT: DIR holds NAME.EXT of that format and no other picture.
pictures() {
  local dir=$1 name=$2 ext=$3 others
  ((HAVE_GP)) || return 0
  [[ -s $dir/$name.$ext ]] || { echo "no $name.$ext"; return 1; }
  [[ $(magic "$dir/$name.$ext") == "$ext" ]] || { echo "$name.$ext is not a $ext"; return 1; }
  others=$(cd "$dir" && ls -A | grep -E '\.(png|pdf|svg)$' | grep -vxF "$name.$ext")
  [[ -z $others ]] || { echo "other pictures: $others"; return 1; }
  ls -A "$dir" | grep -q 'tmp-' && { echo "temporaries left"; return 1; }
  return 0
}

# --- each format, each verb -------------------------------------------------------------------
for ext in png pdf svg; do
  run run --output "$WORK/run_$ext" --plot-format "$ext"
  if [[ $RC -ne 0 ]]; then bad "run_$ext" "exit $RC"
  elif ! why=$(pictures "$WORK/run_$ext" timeseries "$ext"); then bad "run_$ext" "$why"
  else ok "run_$ext"; fi
  run "${SWEEP[@]}" --output "$WORK/sweep_$ext" --plot-format "$ext"
  if [[ $RC -ne 0 ]]; then bad "sweep_$ext" "exit $RC"
  elif ! why=$(pictures "$WORK/sweep_$ext" sweep "$ext"); then bad "sweep_$ext" "$why"
  else ok "sweep_$ext"; fi
  run "${GRID[@]}" --output "$WORK/grid_$ext" --plot-format "$ext"
  if [[ $RC -ne 0 ]]; then bad "grid_$ext" "exit $RC"
  elif ! why=$(pictures "$WORK/grid_$ext" sweep "$ext"); then bad "grid_$ext" "$why"
  else ok "grid_$ext"; fi
done
# validate: both pictures in one format (one run: the quick suite on moc, about 1 s).
run "${VALIDATE[@]}" --output "$WORK/val_svg" --plot-format svg
if [[ $RC -ne 0 ]]; then bad validate_svg "exit $RC"
elif ((HAVE_GP)) && ! [[ $(magic "$WORK/val_svg/validate-errors.svg") == svg &&
                         $(magic "$WORK/val_svg/validate-orders.svg") == svg ]]; then
  bad validate_svg "validate-errors.svg, validate-orders.svg: not SVG"
elif ((HAVE_GP)) && ls "$WORK/val_svg" | grep -q '\.png$'; then bad validate_svg "a PNG written"
else ok validate_svg; fi

# --- --force with another format: the previous picture goes ----------------------------------
run run --output "$WORK/run_pdf" --force --plot-format svg
if [[ $RC -ne 0 ]]; then bad force_other_format "exit $RC"
elif ! why=$(pictures "$WORK/run_pdf" timeseries svg); then bad force_other_format "$why"
else ok force_other_format; fi

# --- a resumed sweep (same arguments) in another format: the old picture goes ----------------
run "${SWEEP[@]}" --output "$WORK/sweep_png" --plot-format svg
if [[ $RC -ne 0 ]]; then bad resume_other_format "exit $RC"
elif ! why=$(pictures "$WORK/sweep_png" sweep svg); then bad resume_other_format "$why"
else ok resume_other_format; fi

# --- the text: enhanced for ours, literal for the user's --------------------------------------
if ((HAVE_GP)); then
  svgtext() { grep -o '>[^<>]*<' "$1" | tr -d '<>' | tr '\n' ' '; }
  t=$(svgtext "$WORK/run_svg/timeseries.svg")
  if [[ $t == *"t / μ"* && $t == *"φ₀ = 45°"* && $t == *"β = 1"* ]]; then ok enhanced_run_text
  else bad enhanced_run_text "no 't / μ', 'φ₀ = 45°', 'β = 1' in timeseries.svg"; fi
  label='a_b^c {x} @y ~z'
  run "${SWEEP[@]}" --output "$WORK/label_svg" --plot-format svg --x-label "$label"
  t=$(svgtext "$WORK/label_svg/sweep.svg")
  if [[ $RC -eq 0 && $t == *"$label"* ]]; then ok user_label_literal
  else bad user_label_literal "exit $RC, or the label is not literal in sweep.svg"; fi
  t=$(svgtext "$WORK/grid_svg/sweep.svg")
  if [[ $t == *"impactor.angle_deg [°]"* && $t == *"impactor.mass [M]"* ]]; then ok grid_axis_units
  else bad grid_axis_units "no 'impactor.angle_deg [°]' and 'impactor.mass [M]' (colour bar) in the grid's sweep.svg"; fi
fi

echo "$failures failure(s)"
((failures == 0))
