#!/usr/bin/env python3
"""Run every examples/python/*.py as a user would: in a fresh temporary directory,
with a non-interactive matplotlib backend (MPLBACKEND=Agg), the module from PYTHONPATH.
Each must exit 0 and write its picture (a PNG). The ctest test `python_examples` (label slow).

    PYTHONPATH=build/python /usr/bin/python3 python/tests/examples_run.py [SOURCE_DIR]
"""
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SRC = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[2])
EXAMPLES = SRC / "examples" / "python"

# name -> (arguments, the picture it writes, relative to its working directory, or None)
RUNS = {
    "tau3_beta.py": (["tau3.png"], "tau3.png"),
    "work_precision.py": (["wp.png"], "wp.png"),
    "dask_timing.py": ([], None),
}


def main() -> int:
    found = sorted(p.name for p in EXAMPLES.glob("*.py"))
    if found != sorted(RUNS):
        print(f"examples/python holds {found}, this runner knows {sorted(RUNS)}: add the new "
              "one to RUNS", file=sys.stderr)
        return 1
    env = dict(os.environ, MPLBACKEND="Agg")
    # The examples run elsewhere: a relative PYTHONPATH (build/python) made absolute.
    env["PYTHONPATH"] = os.pathsep.join(str(Path(p).resolve()) for p in
                                        env.get("PYTHONPATH", "").split(os.pathsep) if p)
    failed = []
    for name, (args, picture) in RUNS.items():
        with tempfile.TemporaryDirectory(prefix="stringimpact-example-") as tmp:
            t0 = time.monotonic()
            p = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=tmp, env=env,
                               capture_output=True, text=True)
            dt = time.monotonic() - t0
            ok = p.returncode == 0
            if ok and picture:
                png = Path(tmp) / picture
                ok = png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
                if not ok:
                    print(f"{name}: no PNG at {picture}", file=sys.stderr)
            print(f"{name}: {'ok' if ok else 'FAILED'} ({dt:.1f} s)")
            if not ok:
                failed.append(name)
                print(p.stdout, p.stderr, sep="\n", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
