#!/usr/bin/env python3
"""Compares two summary.json files record for record, apart from what a run's placement and
timing change: the run metadata (command line, threads, ranks, total wall time) and every
wall-time field (`wall_seconds`, `seconds`, `genesis_seconds`, `particle_steps_per_second`)
and the trajectory-reuse and ledger counts (`trajectory_reuse`, `from_ledger`).

Numbers are compared as the exact decimal text that serde_json wrote (shortest round-trip
form, so equal text is equal bits). Exit status 0 when they match, 1 with the first
differences listed otherwise.

Usage: compare_summaries.py A/summary.json B/summary.json
       compare_summaries.py --self-test
"""
import json
import sys

TIMING_KEYS = {
    "wall_seconds",
    "seconds",
    "genesis_seconds",
    "particle_steps_per_second",
    # which runs a process made and reused, not a result
    "trajectory_reuse",
    # which runs a resumed process read back from its ledger
    "from_ledger",
}


def strip(node, path="$"):
    """The record without its timing fields (keys above; `meta` at the top)."""
    if isinstance(node, dict):
        return {
            k: strip(v, f"{path}.{k}")
            for k, v in node.items()
            if k not in TIMING_KEYS and not (path == "$" and k == "meta")
        }
    if isinstance(node, list):
        return [strip(v, f"{path}[{i}]") for i, v in enumerate(node)]
    return node


def differences(a, b, path="$", out=None, limit=20):
    out = [] if out is None else out
    if len(out) >= limit:
        return out
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'B' if k not in a else 'A'}")
            else:
                differences(a[k], b[k], f"{path}.{k}", out, limit)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} vs {len(b)} entries")
        for i, (x, y) in enumerate(zip(a, b)):
            differences(x, y, f"{path}[{i}]", out, limit)
    elif type(a) is not type(b) or a != b:
        out.append(f"{path}: {a!r} vs {b!r}")
    return out


def load(path):
    # numbers kept as their text: equal text is equal f64 bits
    with open(path, encoding="utf-8") as f:
        return json.load(f, parse_float=str, parse_int=str)


def self_test():
    a = {"meta": {"ranks": 1, "wall_seconds": 3.0}, "mixtures": [{"x": "1.5", "wall_seconds": "2"}]}
    b = {"meta": {"ranks": 2, "wall_seconds": 9.0}, "mixtures": [{"x": "1.5", "wall_seconds": "7"}]}
    assert not differences(strip(a), strip(b)), "timings and meta must be ignored"
    c = {"meta": {}, "mixtures": [{"x": "1.5000000000000002", "wall_seconds": "2"}]}
    assert differences(strip(a), strip(c)) == ["$.mixtures[0].x: '1.5' vs '1.5000000000000002'"]
    d = {"meta": {}, "mixtures": [{"x": "1.5"}, {"x": "1"}]}
    assert differences(strip(a), strip(d)), "a missing record must be found"
    # a nested `meta` (not the run's) is compared
    e = {"mixtures": [{"meta": "1"}]}
    f = {"mixtures": [{"meta": "2"}]}
    assert differences(strip(e), strip(f))
    print("compare_summaries.py self-test passed")


def main(argv):
    if argv[1:] == ["--self-test"]:
        self_test()
        return 0
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    a, b = (strip(load(p)) for p in argv[1:])
    diff = differences(a, b)
    if diff:
        print(f"{argv[1]} and {argv[2]} differ:", *diff, sep="\n  ")
        return 1
    n = len(a.get("mixtures", []))
    m = sum(len(x.get("members", [])) for x in (a.get("ensemble") or {}).get("mixtures", []))
    print(f"identical records: {n} mixture summaries, {m} ensemble members")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
