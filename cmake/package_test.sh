#!/usr/bin/env bash
# cmake/package_test.sh BUILD_DIR EXAMPLE_DIR [cmake arguments for the example...]
#
# The ctest test `package` (label "package"): installs BUILD_DIR into a temporary prefix,
# configures and builds the example project EXAMPLE_DIR against it with find_package
# (CMAKE_PREFIX_PATH = the prefix, nothing else of this tree), and runs the example's ctest;
# then the installed program with the example's plugin (issue 25; libh0_euler_plugin.so,
# stringimpact_add_plugin): `--plugin LIB run --solver h0-euler` at k = 0 against `--solver
# analytic` within the two estimates (app/tests/agree_with_analytic.py), and `validate --solver
# h0-euler --quick`, through the installed companion stringimpact-plugins when the program is
# the static front (the default). A statically linked program without one
# (STRINGIMPACT_STATIC_CLI=ON) must refuse the plugin instead, with exit 2.
# Any step failing fails the test. The prefix is removed afterwards (kept when
# STRINGIMPACT_KEEP_PACKAGE_TEST=1, for a look at the install tree).
set -euo pipefail

build=$1
example=$2
shift 2

tmp=$(mktemp -d "${TMPDIR:-/tmp}/stringimpact-package.XXXXXX")
if [[ ${STRINGIMPACT_KEEP_PACKAGE_TEST:-0} == 1 ]]; then
  echo "package_test: keeping $tmp"
else
  trap 'rm -rf "$tmp"' EXIT
fi
prefix=$tmp/prefix

step() { echo "package_test: $*"; }

step "cmake --install $build --prefix $prefix"
cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" || {
  cat "$tmp/install.log"
  exit 1
}
echo "  $(grep -c '^-- Installing' "$tmp/install.log") files installed"

# No path of the source or build tree may leak into the installed package.
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_abs=$(cd "$build" && pwd)
if grep -rlF -e "$src/" -e "$build_abs" "$prefix/lib/cmake" >/dev/null; then
  echo "package_test: the installed CMake files name the source or build tree:" >&2
  grep -rnF -e "$src/" -e "$build_abs" "$prefix/lib/cmake" >&2
  exit 1
fi

step "cmake -S $example -B $tmp/example-build -DCMAKE_PREFIX_PATH=$prefix $*"
cmake -S "$example" -B "$tmp/example-build" -DCMAKE_PREFIX_PATH="$prefix" \
  -DSTRINGIMPACT_EXAMPLE_WERROR=ON "$@"
step "cmake --build $tmp/example-build"
cmake --build "$tmp/example-build" -j2
step "ctest --test-dir $tmp/example-build"
ctest --test-dir "$tmp/example-build" --output-on-failure -V

cli=$prefix/bin/stringimpact
# A static stringimpact with a companion (STRINGIMPACT_FAST_START) runs the plugin below through
# $prefix/bin/stringimpact-plugins: installed beside it, or the plugin steps fail.
plugin=$tmp/example-build/libh0_euler_plugin.so
[[ -f $plugin ]] || { echo "package_test: the example built no $plugin" >&2; exit 1; }
if "$cli" --plugin "$plugin" solvers 2>"$tmp/plugin.err" >/dev/null; then :; else
  rc=$?
  if [[ $rc -eq 2 ]] && grep -q "(STRINGIMPACT_STATIC_CLI=ON) and cannot load plugins" \
    "$tmp/plugin.err"; then
    step "the installed stringimpact is static: it refuses the plugin (exit 2), as it must"
    cat "$tmp/plugin.err"
    exit 0
  fi
  echo "package_test: $cli --plugin $plugin solvers: exit $rc" >&2
  cat "$tmp/plugin.err" >&2
  exit 1
fi
step "$cli --plugin $plugin run --solver h0-euler --set string.support_stiffness=0 --json"
"$cli" --plugin "$plugin" run --solver h0-euler --set string.support_stiffness=0 --json \
  >"$tmp/h0.json"
step "$cli run --solver analytic --set string.support_stiffness=0 --json"
"$cli" run --solver analytic --set string.support_stiffness=0 --json >"$tmp/analytic.json"
python3 "$src/app/tests/agree_with_analytic.py" "$tmp/h0.json" "$tmp/analytic.json"
step "$cli --plugin $plugin validate --solver h0-euler --quick"
"$cli" --plugin "$plugin" validate --solver h0-euler --quick
grid=(sweep --grid impactor.angle_deg=10:80:5 --set string.support_stiffness=0 --set run.t_max=5)
for i in 1 2; do
  step "$cli --plugin $plugin ${grid[*]} --solver h0-euler --shard $i/2 --output $tmp/part$i"
  "$cli" --plugin "$plugin" "${grid[@]}" --solver h0-euler --shard $i/2 --output "$tmp/part$i"
done
step "$cli --plugin $plugin merge $tmp/merged $tmp/part1 $tmp/part2"
"$cli" --plugin "$plugin" merge "$tmp/merged" "$tmp/part1" "$tmp/part2"
step "$cli ${grid[*]} --solver analytic --output $tmp/analytic"
"$cli" "${grid[@]}" --solver analytic --output "$tmp/analytic"
python3 "$src/app/tests/grid_agree_with_analytic.py" "$tmp/merged" "$tmp/analytic"
# Python: the installed module (the prefix's dist-packages alone on PYTHONPATH), when this
# build has one (pybind11 found; not in the sanitizer build).
pydir=$prefix/lib/python3/dist-packages
if compgen -G "$pydir/stringimpact/_core*.so" >/dev/null; then
  step "PYTHONPATH=$pydir python3 cmake/package_python_test.py $plugin"
  PYTHONPATH=$pydir /usr/bin/python3 "$src/cmake/package_python_test.py" "$plugin"
else
  step "no Python module in this build: the Python plugin checks are left out"
fi
step "ok: the plugin loads into the installed program and module, agrees with analytic, validates, and a 2-shard sweep with it merges"
