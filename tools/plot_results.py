#!/usr/bin/python3
"""Draws the study's figures (after the paper's figures 4-18) from vse-eval's time series.

usage: /usr/bin/python3 tools/plot_results.py DIR [DIR/series_*.csv ...]

For each series_<mode>_<manoeuvre>_mu<NN>.csv in DIR writes the PNG of the same name: the
inputs (delta, ax), beta and r of every technique against the truth, and a zoom on the first
seconds after the steering starts. Needs Debian's python3-matplotlib and python3-numpy.
"""
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

TECHNIQUES = ["EKF", "CM-RAEKF", "MLP-RAEKF", "UKF", "CM-RAUKF", "MLP-RAUKF"]
STYLES = ["-", "-", "-", "--", "--", "--"]


def plot(path):
    d = np.genfromtxt(path, delimiter=",", names=True, deletechars="")
    t = d["t"]
    title = os.path.basename(path)[len("series_"):-len(".csv")].replace("_", ", ")
    fig, ax = plt.subplots(3, 2, figsize=(11, 9), constrained_layout=True)
    ax[0, 0].plot(t, np.degrees(d["delta"]), "k")
    ax[0, 0].set_ylabel("road-wheel angle (deg)")
    ax[0, 1].plot(t, d["ax"], "k")
    ax[0, 1].set_ylabel("ax (m/s$^2$)")
    for col, (key, label) in enumerate([("beta", "sideslip (rad)"), ("r", "yaw rate (rad/s)")]):
        a = ax[1, col]
        a.plot(t, d[key + "_true"], "k", lw=2.5, label="truth")
        for name, style in zip(TECHNIQUES, STYLES):
            a.plot(t, d[key + "_" + name], style, lw=1, label=name)
        a.set_ylabel(label)
        z = ax[2, col]
        zoom = (t >= 1.5) & (t <= 5.0)
        z.plot(t[zoom], d[key + "_true"][zoom], "k", lw=2.5)
        for name, style in zip(TECHNIQUES, STYLES):
            z.plot(t[zoom], d[key + "_" + name][zoom], style, lw=1)
        z.set_ylabel(label + ", zoom")
        z.set_xlabel("t (s)")
    ax[1, 0].legend(fontsize=7, ncol=2)
    fig.suptitle(title)
    fig.savefig(path[:-4] + ".png", dpi=80)
    plt.close(fig)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    files = sys.argv[2:] or sorted(glob.glob(os.path.join(sys.argv[1], "series_*.csv")))
    for f in files:
        plot(f)
    print("plot_results: %d figures in %s" % (len(files), sys.argv[1]))


if __name__ == "__main__":
    main()
