#!/usr/bin/python3
"""Plots one vse-estimate run against the truth columns of its simulated input.

usage: /usr/bin/python3 tools/plot_estimate.py SENSORS.csv ESTIMATES.csv OUT.png [TITLE]

Draws the steering input, sideslip and yaw rate (estimate, its one-sigma band, truth) and the
NIS. Needs Debian's python3-matplotlib and python3-numpy.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    s = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
    e = np.genfromtxt(sys.argv[2], delimiter=",", names=True)
    t = e["t"]
    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True, constrained_layout=True)
    ax[0].plot(s["t"], np.degrees(s["delta"]), "k", lw=1)
    ax[0].set_ylabel("road-wheel angle (deg)")
    sd_beta = e["sd_vy"] / np.maximum(np.abs(e["vx"]), 1.0)
    ax[1].fill_between(t, e["beta"] - sd_beta, e["beta"] + sd_beta, color="C0", alpha=0.3)
    ax[1].plot(t, e["beta"], "C0", lw=1, label="estimate (±1 sigma)")
    ax[1].plot(s["t"], s["beta_true"], "k--", lw=1, label="truth")
    ax[1].set_ylabel("sideslip (rad)")
    ax[1].legend(fontsize=8)
    ax[2].fill_between(t, e["r"] - e["sd_r"], e["r"] + e["sd_r"], color="C1", alpha=0.3)
    ax[2].plot(t, e["r"], "C1", lw=1, label="estimate (±1 sigma)")
    ax[2].plot(s["t"], s["r_true"], "k--", lw=1, label="truth")
    ax[2].set_ylabel("yaw rate (rad/s)")
    ax[2].legend(fontsize=8)
    ax[3].semilogy(t, np.maximum(e["nis"], 1e-6), "C2", lw=0.6)
    ax[3].axhline(3.0, color="k", lw=0.8, ls=":")
    ax[3].set_ylabel("NIS (3 expected)")
    ax[3].set_xlabel("t (s)")
    if len(sys.argv) > 4:
        fig.suptitle(sys.argv[4])
    fig.savefig(sys.argv[3], dpi=90)


if __name__ == "__main__":
    main()
