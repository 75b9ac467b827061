#!/usr/bin/env python3
"""Decodes the frames of a candump log with a DBC and prints one CSV row per frame:
time,id,message,<signal>=<value>... or, with --message NAME, a CSV table of that message's
signals (columns: time and the signals, in DBC order). Python standard library only; an
implementation of the codec independent of the firmware's C++ one.

  candump_decode.py DBC LOG [--message VSE_VELOCITY] [--interface vcan0]
"""
import argparse
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dbc2cpp  # noqa: E402

LINE_RE = re.compile(r"^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#([0-9A-Fa-f]*)\s*$")


def raw_bits(data, sig):
    if sig.order == "kIntel":
        word = int.from_bytes(data.ljust(8, b"\0"), "little")
        shift = sig.start
    else:
        word = int.from_bytes(data.ljust(8, b"\0"), "big")
        msb = (sig.start // 8) * 8 + (7 - sig.start % 8)
        shift = 63 - (msb + sig.length - 1)
    raw = (word >> shift) & ((1 << sig.length) - 1)
    if sig.signed and raw & (1 << (sig.length - 1)):
        raw -= 1 << sig.length
    return raw


def decode(msg, data):
    """Signal name -> physical value (None for the SNA value), honouring the multiplexor."""
    out, page = {}, None
    for sig in msg.signals:
        if sig.mux == -2:
            page = raw_bits(data, sig)
    for sig in msg.signals:
        if sig.mux >= 0 and sig.mux != page:
            continue
        raw = raw_bits(data, sig)
        out[sig.name] = None if raw == sig.invalid_raw else raw * sig.factor + sig.offset
    return out


def frames(path, interface=None):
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
    with open(args.dbc, encoding="latin-1") as f:
        messages = {m.id: m for m in dbc2cpp.parse(f.read())}
    wanted = None
    if args.message:
        wanted = [m for m in messages.values() if m.name == args.message]
        if not wanted:
            print(f"candump_decode: no message {args.message} in {args.dbc}", file=sys.stderr)
            return 1
        wanted = wanted[0]
        print(",".join(["time"] + [s.name for s in wanted.signals]))
    for t, fid, data in frames(args.log, args.interface):
        msg = messages.get(fid)
        if msg is None or (wanted is not None and msg is not wanted):
            continue
        values = decode(msg, data)
        if wanted is not None:
            cells = [values.get(s.name) for s in wanted.signals]
            print(",".join([f"{t:.6f}"] + ["" if v is None else repr(v) for v in cells]))
        else:
            body = " ".join(f"{k}={v!r}" for k, v in values.items())
            print(f"{t:.6f},0x{fid:X},{msg.name},{body}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
