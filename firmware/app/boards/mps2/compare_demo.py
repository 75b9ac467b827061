#!/usr/bin/env python3
"""Compares a board's demonstration output with the host's (reference.txt, all techniques; or
car_reference.txt, the RAV4 drive): every figure both print must be equal, the frames digest
(every estimate, sigma and offset frame sent) included, in double and in float, and the heap
calls zero. Every platform computes the same bits (docs/targets.md, "Same results everywhere":
no contraction, no SIMD in Eigen, the model's trigonometry from basic operations), so the
board's run is the host's, measured so on both boards for every technique and the RAV4 drive.

  compare_demo.py BOARD_OUTPUT REFERENCE
"""
import re
import sys


def blocks(text):
    out, current = {}, None
    for line in text.splitlines():
        m = re.match(r"vse demo: (\S+), (\w+)$", line)
        if m:
            current = (m.group(1), m.group(2))
            out[current] = {}
            continue
        if current is None:
            continue
        for key, value in re.findall(r"(\w+)=(\S+)", line):
            out[current][key] = value
    return out


def main():
    board = blocks(open(sys.argv[1]).read())
    reference = blocks(open(sys.argv[2]).read())
    failures = 0
    for key, values in board.items():
        ref = reference.get(key)
        if ref is None:
            print(f"no host reference for {key}")
            return 1
        if values.get("heap_calls") != "0":
            print(f"FAIL {key}: heap_calls={values.get('heap_calls')}")
            failures += 1
        shared = [name for name in ref if name in values]
        for name in ("steps", "frames_digest", "balanced"):
            if name not in shared:
                print(f"FAIL {key}: no {name} in both outputs")
                failures += 1
        for name in shared:
            same = values[name] == ref[name]
            print(f"{'ok' if same else 'FAIL'} {key[0]} {key[1]} {name}: board {values[name]}, "
                  f"host {ref[name]}")
            failures += not same
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
