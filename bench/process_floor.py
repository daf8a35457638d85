#!/usr/bin/env python3
"""bench/process_floor.py BIN [--runs N] [--tol TOL] — the default scene in a fresh process against
the floor of an empty static program (issue 26).

Compiles `int main(void) { return 0; }` with `cc -static -O2` in a temporary directory, then runs,
interleaved N times (31 unless given): that program, and `BIN run --tol TOL --json` (TOL: 1e-9
unless given) on the built-in default scene. Prints, as medians over the N runs: the whole-process
wall time of each (fork to exit, as this script sees it, so the same launch overhead is in both),
their difference, the record's `cost.wall_seconds` (the solve alone, timed inside the process) and
each process's minor page faults (getrusage of the child). The machine's cost of one page fault is
printed beside them (N fresh processes that each touch 256 new pages), since a fresh process's
first solve pays for the first touch of its heap. Exit 1 if cc is missing.
"""
import json, os, resource, shutil, statistics, subprocess, sys, tempfile, time

EMPTY = "int main(void) { return 0; }\n"
FAULTS = r"""
#include <stdio.h>
#include <sys/mman.h>
#include <time.h>
int main(void) {
  enum { n = 256 };
  char *p = mmap(0, n * 4096, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  struct timespec a, b;
  clock_gettime(CLOCK_MONOTONIC, &a);
  for (int i = 0; i < n; ++i) p[i * 4096] = 1;
  clock_gettime(CLOCK_MONOTONIC, &b);
  printf("%.9f\n", ((b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec)) / n);
  return 0;
}
"""


def child(cmd):
    """(wall seconds, minor faults, stdout) of one fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_minflt
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    faults = resource.getrusage(resource.RUSAGE_CHILDREN).ru_minflt - before
    if p.returncode != 0:
        sys.exit("%s: exit %d: %s" % (" ".join(cmd), p.returncode, p.stderr.strip()[-300:]))
    return wall, faults, p.stdout


def main():
    args = sys.argv[1:]
    runs, tol = 31, "1e-9"
    binary = None
    while args:
        if args[0] == "--runs":
            runs, args = int(args[1]), args[2:]
        elif args[0] == "--tol":
            tol, args = args[1], args[2:]
        else:
            binary, args = args[0], args[1:]
    if not binary:
        sys.exit(__doc__)
    cc = shutil.which("cc") or shutil.which("gcc")
    if not cc:
        print("no C compiler (cc) on PATH")
        return 1
    with tempfile.TemporaryDirectory() as d:
        progs = {}
        for name, text in (("empty", EMPTY), ("faults", FAULTS)):
            src = os.path.join(d, name + ".c")
            with open(src, "w") as f:
                f.write(text)
            progs[name] = os.path.join(d, name)
            subprocess.run([cc, "-static", "-O2", "-o", progs[name], src], check=True)
        empty_w, solve_w, solve_cost, empty_f, solve_f, fault = [], [], [], [], [], []
        cmd = [binary, "run", "--tol", tol, "--json"]
        for _ in range(runs):
            w, f, _ = child([progs["empty"]])
            empty_w.append(w)
            empty_f.append(f)
            w, f, out = child(cmd)
            solve_w.append(w)
            solve_f.append(f)
            solve_cost.append(json.loads(out)["cost"]["wall_seconds"])
            fault.append(float(child([progs["faults"]])[2]))
    med = statistics.median
    print("%d runs each, medians; %s" % (runs, " ".join(cmd)))
    print("empty static program   process %.3f ms, %d minor faults" % (1e3 * med(empty_w), med(empty_f)))
    print("default scene          process %.3f ms, %d minor faults" % (1e3 * med(solve_w), med(solve_f)))
    print("difference             %.3f ms" % (1e3 * (med(solve_w) - med(empty_w))))
    print("cost.wall_seconds      %.3f ms (smallest %.3f, largest %.3f)" % (
        1e3 * med(solve_cost), 1e3 * min(solve_cost), 1e3 * max(solve_cost)))
    print("one page fault         %.1f us (first touch of an anonymous page)" % (1e6 * med(fault)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
