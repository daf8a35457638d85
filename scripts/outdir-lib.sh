# scripts/outdir-lib.sh — sourced by the figure scripts (figures.sh, figure-skew.sh).
# check_outdir ME OUT FORCE [NAME...]: refuses, exit 2 with the reason on stderr (ME: the
# script's name), an OUTDIR with a control character in its name; one that exists and is not a
# directory, is not empty and FORCE is 0, holds a directory under one of the NAMEs the script
# writes, or is not writable; one that does not exist and whose nearest existing parent is not
# a writable directory. Nothing is created.
check_outdir() {
  local me=$1 out=$2 force=$3 n up
  shift 3
  if [[ $out == *[[:cntrl:]]* ]]; then
    echo "$me: OUTDIR contains a control character (newline, tab, ...): refused" >&2
    exit 2
  fi
  if [[ -e $out || -L $out ]]; then
    if [[ ! -d $out ]]; then
      echo "$me: OUTDIR '$out' exists and is not a directory" >&2
      exit 2
    fi
    if [[ -n $(ls -A -- "$out") ]] && ((!force)); then
      echo "$me: OUTDIR '$out' is not empty; use --force to replace our files in it" >&2
      exit 2
    fi
    for n in "$@"; do
      if [[ -d $out/$n && ! -L $out/$n ]]; then
        echo "$me: '$out/$n' is a directory; refusing to replace it" >&2
        exit 2
      fi
    done
    [[ -w $out ]] || { echo "$me: OUTDIR '$out' is not writable" >&2; exit 2; }
  else
    up=$(dirname -- "$out")
    while [[ ! -e $up ]]; do up=$(dirname -- "$up"); done
    if [[ ! -d $up || ! -w $up ]]; then
      echo "$me: cannot create OUTDIR '$out' ('$up' is not a writable directory)" >&2
      exit 2
    fi
  fi
}
