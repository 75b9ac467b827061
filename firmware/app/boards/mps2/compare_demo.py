#!/usr/bin/env python3
"""Compares a board's demonstration output with the host's (reference.txt, all techniques; or
car_reference.txt, the RAV4 drive): the steps and frame counters must be equal, the RMSE, RMS
and mean NIS values within the tolerance below, and the heap calls zero. In double the board
must also send the host's estimate frames bit for bit (equal frames_digest): measured so on the
Cortex-M7 for every technique and the RAV4 drive. In float the boards' frames differ from the
host's in a few roundings (newlib's libm against glibc's; docs/targets.md, "The
demonstration"), so the RAV4 drive's gated steps are not compared with the host's, and the
digest is compared with the boards' own (FLOAT_DIGESTS, float_digests.txt: both boards send
the same float frames), for run RUN ("demo" or "car").

  compare_demo.py BOARD_OUTPUT REFERENCE [FLOAT_DIGESTS RUN]

Tolerance: the board runs the same source with another compiler, libm and FPU, so the last bits
of the estimates may differ; what reaches the bus is quantised (1e-4 rad for the sideslip and
the yaw rate), and a value on a quantisation boundary may round the other way. A relative
difference of 1e-3 in an RMSE allows a few such roundings in 801 steps. docs/targets.md has
every difference measured.
"""
import re
import sys

RELATIVE_TOLERANCE = 1e-3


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


def float_digests(path, run):
    """{technique: digest} of run `run` in float_digests.txt."""
    out = {}
    for line in open(path):
        fields = line.split()
        if fields and not fields[0].startswith("#") and fields[0] == run:
            out[fields[1]] = fields[2]
    return out


def main():
    board = blocks(open(sys.argv[1]).read())
    reference = blocks(open(sys.argv[2]).read())
    pinned = float_digests(sys.argv[3], sys.argv[4]) if len(sys.argv) > 4 else {}
    failures = 0
    for key, values in board.items():
        ref = reference.get(key)
        if ref is None:
            print(f"no host reference for {key}")
            return 1
        for name in ("steps", "received", "accepted", "rejected", "sent", "send_dropped",
                     "balanced", "heap_calls"):
            if values.get(name) != ref.get(name):
                print(f"{key} {name}: board {values.get(name)}, host {ref.get(name)}")
                failures += 1
        if key[1] == "double":
            same = values.get("frames_digest") == ref.get("frames_digest")
            print(f"{'ok' if same else 'FAIL'} {key[0]} double frames_digest: board "
                  f"{values.get('frames_digest')}, host {ref.get('frames_digest')}")
            failures += not same
        elif pinned:
            same = values.get("frames_digest") == pinned.get(key[0])
            print(f"{'ok' if same else 'FAIL'} {key[0]} float frames_digest: board "
                  f"{values.get('frames_digest')}, pinned {pinned.get(key[0])}")
            failures += not same
        tolerance = RELATIVE_TOLERANCE
        for name in ("beta_rmse_rad", "r_rmse_rad_s", "beta_rms_rad", "r_rms_rad_s", "nis_mean"):
            if name not in ref:
                continue
            b, h = float(values[name]), float(ref[name])
            rel = abs(b - h) / h
            status = "ok" if rel <= tolerance else "FAIL"
            print(f"{status} {key[0]} {key[1]} {name}: board {b:.9f}, host {h:.9f}, "
                  f"relative difference {rel:.2e} (tolerance {tolerance:g})")
            failures += rel > tolerance
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
