#!/usr/bin/python3
"""Plots a latency histogram written by `vse-bench --latency NAME --histogram FILE.csv`.
  /usr/bin/python3 tools/plot_latency.py FILE.csv OUT.png [TITLE]"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    rows = [(int(r["ns"]), int(r["count"])) for r in csv.DictReader(open(sys.argv[1]))]
    total = sum(c for _, c in rows)
    ns = [n for n, _ in rows]
    acc, marks = 0, {}
    for n, c in rows:
        acc += c
        for p in (0.5, 0.99, 0.999):
            if p not in marks and acc > int(p * total):  # the same rank as vse-bench
                marks[p] = n
    # Bins of about 1/300 of the range shown (up to 3x the p99.9), so every bar is visible.
    xmax = max(marks[0.999] * 3, ns[0] + 10)
    width = max(1, xmax // 300)
    bins = {}
    for n, c in rows:
        bins[n // width * width] = bins.get(n // width * width, 0) + c
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.bar(list(bins), list(bins.values()), width=width, align="edge", color="#3465a4")
    ax.set_yscale("log")
    ax.set_xlim(0, xmax)
    for p, n in marks.items():
        ax.axvline(n, color="#cc0000", lw=0.8, ls="--")
        ax.text(n, ax.get_ylim()[1] * 0.5, f" p{p * 100:g} {n} ns", rotation=90, va="top",
                fontsize=8)
    ax.set_xlabel(f"latency of one iteration, ns (clock read included; bins of {width} ns)")
    ax.set_ylabel("iterations")
    ax.set_title(sys.argv[3] if len(sys.argv) > 3 else sys.argv[1])
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main())
