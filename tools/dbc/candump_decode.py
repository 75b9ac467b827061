#!/usr/bin/env python3
"""Decodes the frames of a candump log with a DBC. Without --message: one line per frame,
"time,id,message,signal=value ...". With --message NAME: a CSV table of that message's signals
(time, then the signals in DBC order; an empty cell is the SNA value). Standard library only.

  candump_decode.py DBC LOG [--message VSE_VELOCITY] [--interface vcan0]
"""
import argparse
import re
import sys

import dbccodec

LINE_RE = re.compile(
    r"^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#([0-9A-Fa-f]*)\s*$")


def frames(path, interface=None):
    """(time s, id, payload bytes) of every classic data frame in a candump log."""
    with open(path, encoding="ascii", errors="replace") as f:
        for line in f:
            m = LINE_RE.match(line.strip())
            if not m or (interface and m.group(2) != interface):
                continue
            if len(m.group(3)) == 8 and int(m.group(3), 16) & 0x20000000:
                continue  # error frame
            yield float(m.group(1)), int(m.group(3), 16) & 0x1FFFFFFF, bytes.fromhex(m.group(4))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dbc")
    ap.add_argument("log")
    ap.add_argument("--message")
    ap.add_argument("--interface")
    args = ap.parse_args()
    by_name, by_id = dbccodec.load(args.dbc)
    wanted = None
    if args.message:
        wanted = by_name.get(args.message)
        if wanted is None:
            print(f"candump_decode: no message {args.message} in {args.dbc}", file=sys.stderr)
            return 1
        print(",".join(["time"] + [s.name for s in wanted.signals]))
    for t, fid, data in frames(args.log, args.interface):
        msg = by_id.get(fid)
        if msg is None or (wanted is not None and msg is not wanted):
            continue
        values = dbccodec.decode(msg, data)
        if wanted is not None:
            cells = [values.get(s.name) for s in wanted.signals]
            print(",".join([f"{t:.6f}"] + ["" if v is None else repr(v) for v in cells]))
        else:
            body = " ".join(f"{k}={v!r}" for k, v in values.items())
            print(f"{t:.6f},0x{fid:X},{msg.name},{body}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
