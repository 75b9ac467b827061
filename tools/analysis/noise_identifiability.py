#!/usr/bin/python3
"""How much the innovations can tell about Q, on the synthetic system of
tests/noise_adaptation_test.cpp (test::LinearModel in tests/test_support.hpp; the matrices
below mirror it, and the ctest noise_identifiability checks that they do).

Three figures, all with R known (the case the test asks of Q):

1. Lag-0 sensitivity. CM (eq 53-57) and MLP (eq 62-67) stop moving when the actual innovation
   covariance C equals the filter's S. At the true Q the filter is optimal, so C does not change
   to first order when the filter's Q moves, and d(C - S)/dQ = -dS/dQ. Its singular values (S
   normalised by its diagonal, Q by its own value) say which directions of the diagonal Q any
   lag-0 matching method can see; a zero one is a direction none can.

2. Whittle Cramer-Rao bound. The relative standard deviation of any unbiased estimate of each
   Q diagonal from N steps, using all the information in the measurements (every lag), not only
   the lag-0 statistics: the best any method could do.

3. Whether each diagonal-Q law converges there. Near the truth the mean step of
   q_i += g [W (C - S) W']_ii is -g sum_j [W dS/dq_j W']_ii dq_j, with W = K for CM (eq 55) and
   the MLP-EKF (eq 64) and W = Gq = Q H' S^-1 for the EM form (eq 67), held diagonal. The
   eigenvalues of that rate matrix (in log q, per unit gain g) say which law settles at the
   truth: all positive, it does, at the rate of the smallest; a zero one is a direction it never
   moves; a negative one is a direction it runs away along.

Systems: "test" is test::LinearModel with Q = diag(1e-3, 1e-3, 1e-3, 1e-4, 1e-4), the one of
the tests that recover R and the measured states' Q; "coupled" is the same model with the random
walks driving all three measured states and the measured states coupled, Q = 1e-3 I, the one on
which tests/noise_adaptation_test.cpp checks that MLP and diagonal CM recover every Q diagonal
(its couplings had the largest smallest singular value of 300 random draws); "seen" is the
coupled system with the random walks measured too (H's last two columns no longer zero, the best
of 150 random draws), on which the EM form with a diagonal Q recovers every diagonal.

Usage: /usr/bin/python3 tools/analysis/noise_identifiability.py [--system test|coupled|seen]
       [--steps N]
"""
import argparse

import numpy as np

MEASURED = np.hstack([np.eye(3), np.zeros((3, 2))])  # the three measured states
COUPLED = np.array([[0.99, 0.05, 0.184, -0.297, 0.155],
                    [-0.05, 0.98, 0.047, -0.299, 0.209],
                    [-0.242, -0.087, 0.95, 0.212, 0.121],
                    [0.0, 0.0, 0.0, 1.0, 0.0],
                    [0.0, 0.0, 0.0, 0.0, 1.0]])
SYSTEMS = {  # A, the true Q diagonal, H
    "test": (np.array([[0.99, 0.05, 0.0, 0.01, 0.0],
                       [-0.05, 0.98, 0.0, 0.0, 0.0],
                       [0.0, 0.0, 0.95, 0.0, 0.02],
                       [0.0, 0.0, 0.0, 1.0, 0.0],
                       [0.0, 0.0, 0.0, 0.0, 1.0]]),
             np.array([1e-3, 1e-3, 1e-3, 1e-4, 1e-4]), MEASURED),
    "coupled": (COUPLED, np.full(5, 1e-3), MEASURED),
    "seen": (COUPLED, np.full(5, 1e-3),
             np.array([[1.0, 0.0, 0.0, 0.331, -0.437],
                       [0.0, 1.0, 0.0, 0.325, -0.335],
                       [0.0, 0.0, 1.0, -0.125, -0.183]])),
}
R = np.diag([1e-2, 2e-2, 5e-3])
A, Q_TRUE, H = SYSTEMS["test"]


def steady_prior_covariance(q, iterations=20000):
    """Predicted covariance of the steady-state Kalman filter with Q = diag(q)."""
    P = np.eye(5)
    for _ in range(iterations):
        S = H @ P @ H.T + R
        K = P @ H.T @ np.linalg.inv(S)
        P_next = A @ (P - K @ S @ K.T) @ A.T + np.diag(q)
        if np.allclose(P_next, P, rtol=1e-14, atol=0.0):
            return P_next
        P = P_next
    return P


def innovation_covariance(q):
    return H @ steady_prior_covariance(q) @ H.T + R


def normalised_innovation_covariance(q):
    S = innovation_covariance(q)
    d = np.sqrt(np.diag(innovation_covariance(Q_TRUE)))
    return (S / np.outer(d, d))[np.triu_indices(3)]



def log_derivatives(f, h=1e-4):
    """df/dln q_i at the true Q, i = 0..4, by central difference."""
    out = []
    for i in range(5):
        up, down = Q_TRUE.copy(), Q_TRUE.copy()
        up[i] *= 1 + h
        down[i] *= 1 - h
        out.append((f(up) - f(down)) / (2 * h))
    return out


def lag0_sensitivity():
    return np.column_stack(log_derivatives(normalised_innovation_covariance))


def diagonal_law_rates():
    """Eigenvalues of the linearised mean dynamics of the diagonal-Q laws at the true Q, in
    log q per unit gain (figure 3 above): {"K": CM and the MLP-EKF, "EM": the EM form}."""
    P = steady_prior_covariance(Q_TRUE)
    S_inv = np.linalg.inv(H @ P @ H.T + R)
    weights = {"K": P @ H.T @ S_inv, "EM": np.diag(Q_TRUE) @ H.T @ S_inv}
    dS = [d / q for d, q in zip(log_derivatives(innovation_covariance), Q_TRUE)]  # dS/dq_j
    rates = {}
    for law, W in weights.items():
        M = np.array([[W[i] @ dS[j] @ W[i] for j in range(5)] for i in range(5)])
        rates[law] = np.linalg.eigvals(np.diag(1 / Q_TRUE) @ M @ np.diag(Q_TRUE))
    return rates


def whittle_relative_sd(steps, points=4000):
    """sqrt(diag(I^-1)) / q for the Q diagonals, I the Whittle Fisher information of N steps."""
    information = np.zeros((5, 5))
    for w in (np.arange(points) + 0.5) / points * np.pi:
        HG = H @ np.linalg.inv(np.exp(1j * w) * np.eye(5) - A)
        Phi = HG @ np.diag(Q_TRUE) @ HG.conj().T + R  # output spectral density
        Phi_inv = np.linalg.inv(Phi)
        dPhi = [Phi_inv @ np.outer(HG[:, i], HG[:, i].conj()) for i in range(5)]
        for a in range(5):
            for b in range(5):
                information[a, b] += np.real(np.trace(dPhi[a] @ dPhi[b]))
    information *= steps / (2 * points)  # (1 / 4 pi) * 2 * integral over (0, pi)
    return np.sqrt(np.diag(np.linalg.inv(information))) / Q_TRUE


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--system", choices=sorted(SYSTEMS), default="test")
    parser.add_argument("--steps", type=int, default=30000)
    args = parser.parse_args()
    global A, Q_TRUE, H
    A, Q_TRUE, H = SYSTEMS[args.system]
    _, sv, vt = np.linalg.svd(lag0_sensitivity())
    print("lag-0 sensitivity dS/dlnQ, singular values:", " ".join(f"{s:.2e}" for s in sv))
    for k in (3, 4):
        print(f"  direction {k + 1} (Q00..Q44):", " ".join(f"{v:+.3f}" for v in vt[k]))
    sd = whittle_relative_sd(args.steps)
    print(f"Cramer-Rao bound, {args.steps} steps, sd(Q_ii)/Q_ii:",
          " ".join(f"{s:.3f}" for s in sd))
    for law, ev in diagonal_law_rates().items():
        print(f"diagonal-Q law {'CM, MLP-EKF' if law == 'K' else 'EM form'}, rate eigenvalues:",
              " ".join(f"{v.real:+.2e}{v.imag:+.1e}j" if v.imag else f"{v.real:+.2e}"
                       for v in sorted(ev, key=lambda v: v.real)))


if __name__ == "__main__":
    main()
