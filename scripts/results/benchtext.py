#!/usr/bin/python3
"""scripts/results/benchtext.py BENCH IN.txt OUT.json — the tables that a bench under bench/
prints on stdout, read into JSON for scripts/results/pages.py (the benches print text; only
bench_moc also writes CSV). BENCH: bench_moc, bench_solvers, bench_spectral, bench_integral,
bench_bounded. Exit 1, naming the line, when the text is not what the parser knows: a bench whose
output changed must fail the results run, not give a page with numbers missing.
Debian's python (/usr/bin/python3), standard library only.
"""
import json
import math
import re
import sys

NUM = r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|nan|inf)"


def num(s):
    x = float(s)
    return x if math.isfinite(x) else None


def nums(parts):
    return [num(p) for p in parts]


def is_num(s):
    return re.fullmatch(NUM, s) is not None


class Unknown(Exception):
    pass


def need(m, line, what):
    if not m:
        raise Unknown(f"expected {what}: {line!r}")
    return m


def bench_moc(lines):
    out = {"rows": []}
    for line in lines:
        s = line.split()
        if line.startswith("reference:"):
            m = need(re.search(rf"tol ({NUM}): tau\* = ({NUM}), K = ({NUM}) \(estimate ({NUM})\)", line),
                     line, "the reference line")
            out["reference"] = {"solver": line.split()[1], "tol": num(m[1]), "tau_star": num(m[2]),
                                "K": num(m[3]), "estimate": num(m[4])}
        elif line.startswith("whole process"):
            m = need(re.search(rf"`([^`]*)`: median ({NUM}) ms, min ({NUM}) ms over (\d+) runs", line),
                     line, "the whole-process line")
            out["process"] = {"command": m[1], "median_ms": num(m[2]), "min_ms": num(m[3]),
                              "runs": int(m[4])}
        elif line.startswith("whole process: could not run"):
            out["process"] = None
        elif len(s) == 7 and all(is_num(x) for x in s):
            v = nums(s)
            out["rows"].append({"tol": v[0], "wall_ms": v[1], "error_tau": v[2], "error_K": v[3],
                                "estimate": v[4], "resolution": int(v[5]), "cells": int(v[6])})
    if "reference" not in out or not out["rows"]:
        raise Unknown("no reference line or no rows")
    return out


def bench_solvers(lines):
    cases, cur = [], None
    for line in lines:
        s = line.split()
        if line.startswith("== "):
            m = need(re.fullmatch(rf"== (.*) \(reference: (\S+), estimate ({NUM})\)", line.strip()),
                     line, "a case line")
            cur = {"name": m[1], "reference": m[2], "reference_estimate": num(m[3]), "points": [],
                   "refusals": [], "stops": [], "equal_error": []}
            cases.append(cur)
        elif cur is None or not s:
            continue
        elif s[0] == "solver" or line.startswith("-- at equal error"):
            continue
        elif len(s) >= 2 and s[1] == "refuses:":
            cur["refusals"].append({"solver": s[0], "reason": line.split("refuses:", 1)[1].strip()})
        elif len(s) >= 3 and s[2] == "stops:":
            cur["stops"].append({"solver": s[0], "tol": num(s[1]),
                                 "reason": line.split("stops:", 1)[1].strip()})
        elif len(s) == 5 and all(is_num(x) for x in s[1:]):
            v = nums(s[1:])
            cur["points"].append({"solver": s[0], "tol": v[0], "error": v[1], "estimate": v[2],
                                  "seconds": v[3]})
        elif len(s) >= 2 and s[1] == "error":
            m = re.fullmatch(rf"(\S+)\s+error ({NUM}) in ({NUM}) s; moc ({NUM}) s: ratio ({NUM})",
                             line.strip())
            if m:
                cur["equal_error"].append({"solver": m[1], "error": num(m[2]), "seconds": num(m[3]),
                                           "moc_seconds": num(m[4]), "ratio": num(m[5])})
            else:
                m = need(re.fullmatch(rf"(\S+)\s+error ({NUM}) in ({NUM}) s; moc does not reach it here",
                                      line.strip()), line, "an equal-error line")
                cur["equal_error"].append({"solver": m[1], "error": num(m[2]), "seconds": num(m[3]),
                                           "moc_seconds": None, "ratio": None})
        else:
            raise Unknown(f"a line of no known form: {line!r}")
    if not cases:
        raise Unknown("no case")
    return {"cases": cases}


def bench_spectral(lines):
    out = {"rows": [], "modes_default": [], "modes_h0": []}
    part = "wp"
    for line in lines:
        s = line.split()
        if line.startswith("reference moc"):
            m = need(re.search(rf"tol ({NUM}): tau\* ({NUM}) K ({NUM})", line), line, "the reference")
            out["reference"] = {"solver": "moc", "tol": num(m[1]), "tau_star": num(m[2]), "K": num(m[3])}
        elif line.startswith("spectral convergence in M, default"):
            part = "modes_default"
        elif line.startswith("spectral convergence in M, h = 0"):
            part = "modes_h0"
        elif part == "wp" and len(s) == 7 and all(is_num(x) for x in s[1:]):
            v = nums(s[1:])
            out["rows"].append({"solver": s[0], "tol": v[0], "wall_ms": v[1], "error_tau": v[2],
                                "error_K": v[3], "estimate": v[4], "resolution": int(v[5])})
        elif part == "modes_default" and len(s) == 4 and all(is_num(x) for x in s):
            v = nums(s)
            out["modes_default"].append({"modes": int(v[0]), "error_tau": v[1], "error_K": v[2],
                                         "tau_no_correction": v[3]})
        elif part == "modes_h0" and len(s) == 5 and all(is_num(x) for x in s):
            v = nums(s)
            out["modes_h0"].append({"modes": int(v[0]), "u0": v[1], "l_dot": v[2],
                                    "u0_no_correction": v[3], "l_dot_no_correction": v[4]})
    if "reference" not in out or not out["rows"] or not out["modes_default"] or not out["modes_h0"]:
        raise Unknown("a part is missing (reference, work-precision rows, convergence in M)")
    return out


def bench_integral(lines):
    out = {"wp": [], "central": [], "single": [], "bessel": [], "reference": {}}
    part = None
    for line in lines:
        s = line.split()
        if line.startswith("1. "):
            part = "wp"
        elif line.startswith("2. "):
            part = "central"
            m = need(re.search(rf"beta = ({NUM}), tol ({NUM}): tau\* = ({NUM}), K = ({NUM}) \(oracle\)", line),
                     line, "the oracle line")
            out["oracle"] = {"beta": num(m[1]), "tol": num(m[2]), "tau_star": num(m[3]), "K": num(m[4])}
        elif line.startswith("3. "):
            part = "bessel"
        elif part == "wp" and line.strip().startswith("reference"):
            m = need(re.search(rf"reference (tau\*|K)\s+= ({NUM}) \(integral 1e-12\) vs ({NUM}) \(moc 1e-12\): diff ({NUM})",
                               line), line, "a reference line")
            out["reference"]["tau_star" if m[1] == "tau*" else "K"] = {
                "integral": num(m[2]), "moc": num(m[3]), "difference": num(m[4])}
        elif part == "wp" and len(s) >= 8 and all(is_num(x) for x in s[1:8]):
            v = nums(s[1:8])
            out["wp"].append({"solver": s[0], "tol": v[0], "wall_ms": v[1], "error_tau": v[2],
                              "error_K": v[3], "estimate": v[4], "resolution": int(v[5]),
                              "levels": int(v[6]), "estimate_too_small": "estimate too small" in line})
        elif part == "central" and len(s) == 7 and all(is_num(x) for x in s[1:]):
            v = nums(s[1:])
            out["central"].append({"path": s[0], "wall_seconds": v[0], "error_tau": v[1],
                                   "error_K": v[2], "estimate": v[3], "resolution": int(v[4]),
                                   "work": int(v[5])})
        elif part == "central" and line.strip().startswith("N/mu ="):
            m = need(re.search(rf"N/mu =\s*(\d+) \(\s*(\d+) steps\): fast ({NUM})\s+direct ({NUM})", line),
                     line, "a single-run line")
            d = num(m[4])
            out["single"].append({"steps_per_mu": int(m[1]), "steps": int(m[2]),
                                  "fast_seconds": num(m[3]), "direct_seconds": d if d is None or d >= 0 else None})
        elif part == "bessel" and s and not line.strip().startswith("function"):
            m = need(re.fullmatch(rf"(.*?)\s+({NUM}|-)\s+({NUM}|-)\s+({NUM})", line.strip()), line,
                     "a Bessel line")
            out["bessel"].append({"function": m[1], "max_abs_error": None if m[2] == "-" else num(m[2]),
                                  "max_rel_error": None if m[3] == "-" else num(m[3]),
                                  "ns_per_call": num(m[4])})
    if not out["wp"] or not out["central"] or not out["bessel"] or len(out["reference"]) != 2:
        raise Unknown("a part is missing (work-precision, central impact, Bessel)")
    return out


def bench_bounded(lines):
    out = {"rows": [], "refusals": [], "critical": None}
    header = None
    for line in lines:
        if line.startswith("|---"):
            continue
        if line.startswith("| solver |"):
            header = [c.strip() for c in line.strip().strip("|").split("|")]
            continue
        if line.startswith("| "):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) >= 4 and cells[2] == "-":
                out["refusals"].append({"solver": cells[0], "beta": num(cells[1]), "reason": cells[3]})
                continue
            if len(cells) == 4 and cells[3].startswith("failed:"):
                out["rows"].append({"solver": cells[0], "beta": num(cells[1]), "tol": num(cells[2]),
                                    "failed": cells[3][len("failed:"):].strip()})
                continue
            if header is None or len(cells) != len(header):
                raise Unknown(f"a table row of no known form: {line!r}")
            r = dict(zip(header, cells))
            out["rows"].append({
                "solver": r["solver"], "beta": num(r["beta"]), "tol": num(r["tol"]),
                "wall_ms": num(r["wall ms"]), "error_tau3": num(r["err tau3"]),
                "error_K": num(r["err K"]),
                "error_last_end": None if r["err last end"] == "count differs" else num(r["err last end"]),
                "last_end_note": r["err last end"] if r["err last end"] == "count differs" else "",
                "estimate_last_end": num(r["est last end"]), "estimate": num(r["estimate"]),
                "contacts": int(r["contacts"])})
        elif line.startswith("critical with moc"):
            m = need(re.search(rf"--tol ({NUM}): (\d+) jumps, (\d+) solves, ({NUM}) s, max \|beta_n - exact\| = ({NUM})",
                               line), line, "the critical line")
            out["critical"] = {"tol": num(m[1]), "jumps": int(m[2]), "solves": int(m[3]),
                               "seconds": num(m[4]), "max_beta_error": num(m[5])}
    if not out["rows"]:
        raise Unknown("no rows")
    return out


PARSERS = {"bench_moc": bench_moc, "bench_solvers": bench_solvers, "bench_spectral": bench_spectral,
           "bench_integral": bench_integral, "bench_bounded": bench_bounded}

if __name__ == "__main__":
    if len(sys.argv) != 4 or sys.argv[1] not in PARSERS:
        raise SystemExit("usage: benchtext.py {" + ",".join(PARSERS) + "} IN.txt OUT.json")
    with open(sys.argv[2], encoding="utf-8") as f:
        text = f.read().splitlines()
    try:
        doc = PARSERS[sys.argv[1]](text)
    except (Unknown, ValueError, KeyError) as e:
        print(f"benchtext.py: {sys.argv[1]}: {sys.argv[2]}: {e}", file=sys.stderr)
        sys.exit(1)
    with open(sys.argv[3], "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=1)
