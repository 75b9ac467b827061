#!/usr/bin/env python3
"""Compares two text files token by token: every non-numeric token must be equal, and every
number must agree within |a - b| <= REL * max(|a|, |b|) + ABS. Used where a cross build's
output may differ from the host's golden file in the last bits (different libm, docs/targets.md);
prints the largest differences either way.

  compare_numeric.py OUTPUT REFERENCE --rel R [--abs A] [--skip-columns a,b]
                     [--loose PATTERN --loose-rel R2]

--skip-columns: CSV columns (by header name) not compared, e.g. the individual axle forces,
which the model barely observes and which drift apart in float (docs/estimator.md).
--loose: lines matching PATTERN get the tolerance R2 instead (a rounding-sensitive technique).
"""
import argparse
import re
import sys

TOKEN = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[^\s\d,|]+|[,|]")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("output")
    ap.add_argument("reference")
    ap.add_argument("--rel", type=float, required=True)
    ap.add_argument("--abs", type=float, default=0.0)
    ap.add_argument("--skip-columns", default="")
    ap.add_argument("--loose")
    ap.add_argument("--loose-rel", type=float, default=0.0)
    args = ap.parse_args()
    skip = set(c for c in args.skip_columns.split(",") if c)
    out = open(args.output).read().splitlines()
    ref = open(args.reference).read().splitlines()
    if len(out) != len(ref):
        print(f"{len(out)} lines against {len(ref)}")
        return 1
    worst_rel, where, numbers, differing = 0.0, "", 0, 0
    skipped_fields = set()
    if skip:
        header = ref[0].split(",")
        skipped_fields = {i for i, name in enumerate(header) if name in skip}
    for n, (a_line, b_line) in enumerate(zip(out, ref), 1):
        rel_tol = args.rel
        if args.loose and re.search(args.loose, b_line):
            rel_tol = args.loose_rel
        if skipped_fields and n > 1:
            a_line = ",".join(v for i, v in enumerate(a_line.split(",")) if i not in skipped_fields)
            b_line = ",".join(v for i, v in enumerate(b_line.split(",")) if i not in skipped_fields)
        a_tokens, b_tokens = TOKEN.findall(a_line), TOKEN.findall(b_line)
        if len(a_tokens) != len(b_tokens):
            print(f"line {n}: different shape\n  {a_line}\n  {b_line}")
            return 1
        for a, b in zip(a_tokens, b_tokens):
            try:
                x, y = float(a), float(b)
            except ValueError:
                if a != b:
                    print(f"line {n}: '{a}' against '{b}'")
                    return 1
                continue
            numbers += 1
            if x == y:
                continue
            differing += 1
            scale = max(abs(x), abs(y))
            rel = abs(x - y) / scale
            if rel > worst_rel:
                worst_rel, where = rel, f"line {n}: {a} against {b}"
            if abs(x - y) > rel_tol * scale + args.abs:
                print(f"line {n}: {a} against {b} beyond the tolerance "
                      f"(rel {rel_tol:g}, abs {args.abs:g})")
                return 1
    print(f"{numbers} numbers, {differing} differ, largest relative difference {worst_rel:.3g}"
          + (f" ({where})" if where else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
