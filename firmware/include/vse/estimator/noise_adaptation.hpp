// Online adaptation of the noise covariances Q and R, as policies of the filters:
//   FixedNoise              Q and R stay as configured (the two baselines),
//   CovarianceMatching      Sage-Husa covariance matching with a forgetting factor, eq 52-61,
//   MaximumLikelihood       a moving window of innovations, eq 62-67.
//
// All three see one InnovationRecord per fused update. The paper's formulas are evaluated in an
// algebraically identical form that avoids the large cancellations of P+ - F P F' (the force
// states are 1e4 times larger than Vy):
//   P+ - F P(k-1) F' = Q - K S K'   and   H P- H' = S - R,
// so that, with X = e e' (CM) or X = Cv (MLP, eq 62),
//   CM   eq 54/58: R+ = R + d (X - S)            eq 55/59: Q+ = Q + d K (X - S) K'
//   MLP  eq 63:    R+ = R + (X - S)              eq 64:    Q+ = Q + K (X - S) K'
//   MLP-UKF, the EM form of eq 65-67, one EM iteration per step over the window:
//        R+ = R + Gr (X - S) Gr'   with Gr = R S^-1            (E[v v' | innovations])
//        Q+ = Q + Gq (X - S) Gq'   with Gq = Q P-^-1 K         (E[w w' | innovations])
// The record carries the gains (Kq = K; Kr = I, passed as a null pointer, for all but the
// MLP-UKF), so one policy serves both filters.
//
// Definiteness: a candidate is checked by Cholesky, with a margin, after the floors are applied.
//   CM, when it fails, uses the paper's fault-tolerant biased forms (eq 56-57), which are
//   positive (semi)definite by construction:
//        R+ = (1-d) R + d (diag(e e') + H P- H'),   Q+ = (1-d) Q + d (diag(K e e' K') + K S K').
//   (The paper's UKF variants, eq 60-61, keep a subtraction and so guarantee nothing; both
//   filters use eq 56-57.)
//   MLP (the paper names no safeguard): R falls back to the diagonal of its candidate, each
//   entry raised to its floor. The MLP-EKF's Q is adapted on its diagonal only (Q0 is diagonal),
//   so it needs no fallback: floored, it is positive definite by construction, and the update
//   stays a continuous function of the data (a switch to the diagonal amplified rounding). The
//   MLP-UKF's EM-form Q falls back like R. CM's and the EM form's Q can be adapted on the
//   diagonal in the same way (FilterConfig::diagonal_q), and then need no fallback either.
// Then every diagonal is kept within NoiseBounds (linalg.hpp clampDiagonal).
// Only rows that were fused take part: R entries of rows not fused this step keep their value.
//
// Identifiability: these estimators use the lag-0 innovation statistics only (S has M(M+1)/2 = 6
// distinct entries here), while Q and R have N + M = 8 diagonal unknowns. Adapting both at once
// therefore matches S (the NIS comes out right) but cannot tell process from measurement noise:
// Q and R drift along a family of pairs that give the same S. Which one adapts is
// FilterConfig::adapt_process_noise / adapt_measurement_noise. With Q known R is recovered; with
// R known Q only in the directions the lag-0 statistics see, which leaves out unmeasured random
// walks (tests/noise_adaptation_test.cpp, docs/estimator.md "Identifiability"). The full-matrix
// Q of eq 55 has more unknowns than S has entries, and settles on a correlated Q that gives the
// true S; held diagonal, Q has as many unknowns as the data can fix on a well-posed system, and
// each update then recovers it where its own dynamics are stable (the test's two systems).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "vse/estimator/linalg.hpp"
#include "vse/estimator/status.hpp"

namespace vse::estimator {

enum class AdaptationKind : std::uint8_t { kFixed, kCovarianceMatching, kMaximumLikelihood };

template <typename T, int N, int M>
struct InnovationRecord {
  const Eigen::Matrix<T, M, 1>& e;   // innovation, zero in rows not fused
  const Eigen::Matrix<T, M, M>& S;   // innovation covariance of fused rows (identity elsewhere)
  const Eigen::Matrix<T, N, M>& Kq;  // gain to the process-noise estimate (zero if not fused)
  const Eigen::Matrix<T, M, M>* Kr;  // gain to the measurement-noise estimate; null: identity
  std::uint8_t mask;                 // fused rows
  bool allFused() const { return mask == kAllRows<M>; }
};

// Bounds in the filter's internal (scaled) coordinates, which of Q and R adapt, and whether Q is
// held diagonal (CM and the EM form; the MLP-EKF always holds it so).
template <typename T, int N, int M>
struct NoiseLimits {
  T q_floor[N], q_ceiling[N], r_floor[M], r_ceiling[M];
  bool adapt_q = true;
  bool adapt_r = true;
  bool q_diagonal = false;
};

// An adapted Q or R must pass Cholesky with every pivot at least this fraction of its diagonal
// (linalg.hpp): no correlation closer to +-1 than 0.99995. Without the margin, the float MLP-RAEKF
// once adapted an R with an r-ay correlation of -0.99999 that passed, and the S built from it
// then failed to factorise (tests/robustness_test.cpp, reversing).
inline constexpr double kDefinitenessMargin = 1e-4;

namespace detail {

// The helpers below have an inlined fast path for the usual step, in which every row was fused,
// and keep their general loops out of line (the bare-metal images' flash, docs/history.md).
template <typename T, int M>
void maskSymmetricRows(Eigen::Matrix<T, M, M>& A, std::uint8_t mask) {
  for (int i = 0; i < M; ++i) {
    for (int j = 0; j < M; ++j) {
      if (((mask >> i) & 1u) == 0 || ((mask >> j) & 1u) == 0) A(i, j) = T(0);
    }
  }
}

// Zeroes the rows and columns of A that are not in mask.
template <typename T, int M>
[[gnu::always_inline]] inline void maskSymmetric(Eigen::Matrix<T, M, M>& A, std::uint8_t mask) {
  if (mask != kAllRows<M>) maskSymmetricRows(A, mask);
}

template <typename T, int M>
void mergeFusedRows(Eigen::Matrix<T, M, M>& R, const Eigen::Matrix<T, M, M>& candidate,
                    std::uint8_t mask) {
  for (int i = 0; i < M; ++i) {
    for (int j = 0; j < M; ++j) {
      if (((mask >> i) & 1u) != 0 && ((mask >> j) & 1u) != 0) R(i, j) = candidate(i, j);
    }
  }
}

// Copies the fused block of `candidate` into R, leaving the rest of R as it was.
template <typename T, int M>
[[gnu::always_inline]] inline void mergeFused(Eigen::Matrix<T, M, M>& R,
                                              const Eigen::Matrix<T, M, M>& candidate,
                                              std::uint8_t mask) {
  if (mask == kAllRows<M>) {
    R = candidate;
  } else {
    mergeFusedRows(R, candidate, mask);
  }
}

// Floors and ceilings (linalg.hpp clampDiagonal), kNoiseClamped if they changed A.
template <typename T, int N>
[[gnu::always_inline]] inline void bound(Eigen::Matrix<T, N, N>& A, const T* floor,
                                         const T* ceiling, std::uint32_t& faults) {
  if (clampDiagonal(A, floor, ceiling)) faults |= kNoiseClamped;
}

// Floors and ceilings, then the definiteness check. Returns false if `A` is not positive
// definite after the floors (the caller then substitutes its fallback). A candidate that is
// symmetric by construction (a sum of exactly symmetric terms, such as R + d (e e' - S)) skips
// the symmetrisation, which would not change it.
template <typename T, int N>
bool boundAndCheck(Eigen::Matrix<T, N, N>& A, const T* floor, const T* ceiling,
                   std::uint32_t& faults, bool exactly_symmetric) {
  if (!exactly_symmetric) symmetrize(A);
  bound(A, floor, ceiling, faults);
  return isPositiveDefinite(A, T(kDefinitenessMargin));
}

template <typename T, int N>
inline Eigen::Matrix<T, N, N> diagonalOf(const Eigen::Matrix<T, N, N>& A) {
  Eigen::Matrix<T, N, N> D = Eigen::Matrix<T, N, N>::Zero();
  D.diagonal() = A.diagonal();
  return D;
}

// G A G'.
template <typename T, int M>
Eigen::Matrix<T, M, M> congruence(const Eigen::Matrix<T, M, M>& G,
                                  const Eigen::Matrix<T, M, M>& A) {
  return G * A * G.transpose();
}

// A += s G D G' for a symmetric A and D: one triangle computed and mirrored, so A stays
// exactly symmetric and needs no symmetrisation (the Q candidates of eq 55, 59 and 64).
template <typename T, int N, int M>
[[gnu::always_inline]] inline void addCongruence(Eigen::Matrix<T, N, N>& A, T s,
                                                 const Eigen::Matrix<T, N, M>& G,
                                                 const Eigen::Matrix<T, M, M>& D) {
  T GD[N][M];
  VSE_UNROLL for (int i = 0; i < N; ++i) {
    VSE_UNROLL for (int m = 0; m < M; ++m) {
      T t = T(0);
      VSE_UNROLL for (int l = 0; l < M; ++l) t += G(i, l) * D(l, m);
      GD[i][m] = t;
    }
  }
  VSE_UNROLL for (int j = 0; j < N; ++j) {
    VSE_UNROLL for (int i = 0; i <= j; ++i) {
      T t = T(0);
      VSE_UNROLL for (int m = 0; m < M; ++m) t += GD[i][m] * G(j, m);
      A(i, j) = A(i, j) + s * t;
    }
  }
  mirrorUpper(A);
}

// diag(A) += diag(G D G') for a symmetric D; the rest of A is left alone.
template <typename T, int N, int M>
[[gnu::always_inline]] inline void addDiagonalOfCongruence(Eigen::Matrix<T, N, N>& A,
                                                           const Eigen::Matrix<T, N, M>& G,
                                                           const Eigen::Matrix<T, M, M>& D) {
  VSE_UNROLL for (int i = 0; i < N; ++i) {
    T t = T(0);
    VSE_UNROLL for (int m = 0; m < M; ++m) {
      T gd = T(0);
      VSE_UNROLL for (int l = 0; l < M; ++l) gd += G(i, l) * D(l, m);
      t += gd * G(i, m);
    }
    A(i, i) = A(i, i) + t;
  }
}

// Kr A Kr', or A itself when the record carries no Kr (the identity).
template <typename T, int N, int M>
[[gnu::always_inline]] inline Eigen::Matrix<T, M, M> measurementGainProduct(
    const InnovationRecord<T, N, M>& in, const Eigen::Matrix<T, M, M>& A) {
  if (in.Kr == nullptr) return A;
  return congruence(*in.Kr, A);
}

}  // namespace detail

template <typename T, int N, int M>
class FixedNoise {
 public:
  static constexpr AdaptationKind kKind = AdaptationKind::kFixed;
  void reset() {}
  std::uint32_t adapt(const InnovationRecord<T, N, M>&, Eigen::Matrix<T, N, N>&,
                      Eigen::Matrix<T, M, M>&, const NoiseLimits<T, N, M>&) {
    return 0;
  }
};

template <typename T, int N, int M>
class CovarianceMatching {
 public:
  static constexpr AdaptationKind kKind = AdaptationKind::kCovarianceMatching;

  void setForgetting(T b) {
    b_ = b;
    one_minus_b_ = T(1) - b;
  }
  void reset() {
    b_pow_ = b_;
    count_ = 0;
  }
  std::uint32_t count() const { return count_; }

  std::uint32_t adapt(const InnovationRecord<T, N, M>& in, Eigen::Matrix<T, N, N>& Q,
                      Eigen::Matrix<T, M, M>& R, const NoiseLimits<T, N, M>& lim) {
    using MatM = Eigen::Matrix<T, M, M>;
    using MatN = Eigen::Matrix<T, N, N>;
    // Eq 53: d_k = (1 - b) / (1 - b^(k+1)); b^(k+1) kept as a running product.
    const T d = one_minus_b_ / (T(1) - b_pow_);
    b_pow_ *= b_;
    ++count_;

    std::uint32_t faults = 0;
    MatM diff;  // X - S = e e' - S, exactly symmetric: one triangle computed
    VSE_UNROLL for (int j = 0; j < M; ++j) {
      VSE_UNROLL for (int i = 0; i <= j; ++i) diff(j, i) = diff(i, j) =
          in.e(i) * in.e(j) - in.S(i, j);
    }
    detail::maskSymmetric(diff, in.mask);

    // Only the covariances that adapt are computed, so that the fault bits describe what was
    // applied.
    if (lim.adapt_r) {
      // R + d Kr (X - S) Kr' is exactly symmetric without Kr: symmetrize() would not change it.
      const bool r_symmetric = in.Kr == nullptr;
      MatM r_new = R;
      if (r_symmetric && in.allFused()) {
        VSE_UNROLL for (int j = 0; j < M; ++j) {
          VSE_UNROLL for (int i = 0; i <= j; ++i) r_new(j, i) = r_new(i, j) =
              R(i, j) + d * diff(i, j);
        }
      } else {
        detail::mergeFused<T, M>(r_new, R + d * detail::measurementGainProduct(in, diff), in.mask);
      }
      if (!detail::boundAndCheck(r_new, lim.r_floor, lim.r_ceiling, faults, r_symmetric)) {
        // Eq 56: R+ = (1-d) R + d (diag(e e') + H P- H'), with H P- H' = S - R.
        MatM hph = in.S - R;
        detail::maskSymmetric(hph, in.mask);
        MatM eet = in.e * in.e.transpose();
        r_new = R;
        detail::mergeFused<T, M>(r_new, (T(1) - d) * R + d * (detail::diagonalOf(eet) + hph),
                                 in.mask);
        // Symmetric, and positive semidefinite by construction: bounds only.
        detail::bound(r_new, lim.r_floor, lim.r_ceiling, faults);
        faults |= kNoiseFallback;
      }
      R = r_new;
    }
    if (lim.adapt_q && lim.q_diagonal) {
      // Eq 55 on Q's diagonal only, as the MLP-EKF's: Q stays diagonal (Q0 is), and once floored
      // it is positive definite by construction.
      const MatM step = d * diff;
      detail::addDiagonalOfCongruence(Q, in.Kq, step);
      detail::bound(Q, lim.q_floor, lim.q_ceiling, faults);
    } else if (lim.adapt_q) {
      MatN q_new = Q;
      detail::addCongruence(q_new, d, in.Kq, diff);
      if (!detail::boundAndCheck(q_new, lim.q_floor, lim.q_ceiling, faults, true)) {
        // Eq 57: Q+ = (1-d) Q + d (diag(K e e' K') + K S K').
        const Eigen::Matrix<T, N, 1> ke = in.Kq * in.e;
        MatN kek = ke * ke.transpose();
        MatM s_fused = in.S;
        detail::maskSymmetric(s_fused, in.mask);
        q_new =
            (T(1) - d) * Q + d * (detail::diagonalOf(kek) + in.Kq * s_fused * in.Kq.transpose());
        symmetrize(q_new);
        detail::bound(q_new, lim.q_floor, lim.q_ceiling, faults);  // PSD by construction
        faults |= kNoiseFallback;
      }
      Q = q_new;
    }
    return faults;
  }

 private:
  T b_ = T(0.997);
  T one_minus_b_ = T(1) - T(0.997);
  T b_pow_ = T(0.997);
  std::uint32_t count_ = 0;
};

// Eq 62-64 (and the EM form of eq 65-67 when the filter passes EM gains): Cv is the mean of
// e e' over the last `Window` fused innovations, entry by entry over the steps in which both rows
// were fused. Adaptation starts once the window is full. The running sums are recomputed from
// the stored innovations every time the ring wraps, so rounding cannot accumulate.
template <typename T, int N, int M, int Window>
class MaximumLikelihoodWindow {
 public:
  static constexpr AdaptationKind kKind = AdaptationKind::kMaximumLikelihood;
  static constexpr int kWindow = Window;

  void reset() {
    head_ = 0;
    filled_ = 0;
    sum_.setZero();
    clearCounts();
  }
  int filled() const { return filled_; }

  std::uint32_t adapt(const InnovationRecord<T, N, M>& in, Eigen::Matrix<T, N, N>& Q,
                      Eigen::Matrix<T, M, M>& R, const NoiseLimits<T, N, M>& lim) {
    using MatM = Eigen::Matrix<T, M, M>;
    push(in.e, in.mask);
    if (filled_ < Window) return 0;

    // Cv - S over the fused rows that have samples in the window. Exactly symmetric (the
    // window sums and S are), so only one triangle is computed.
    MatM diff;
    std::uint8_t usable = in.mask;
    if (in.allFused()) {  // every count includes the innovation just pushed: all usable
      VSE_UNROLL for (int i = 0; i < M; ++i) {
        VSE_UNROLL for (int j = i; j < M; ++j) {
          diff(i, j) = sum_(i, j) / T(count_[i][j]) - in.S(i, j);
          diff(j, i) = diff(i, j);
        }
      }
    } else {
      usable = partialDifference(in, diff);
    }

    std::uint32_t faults = 0;
    if (lim.adapt_r) {                            // as in CM: only what adapts is computed
      const bool r_symmetric = in.Kr == nullptr;  // R + (Cv - S) needs no symmetrisation
      const bool all = usable == kAllRows<M>;
      MatM r_candidate;
      if (r_symmetric && all) {  // the usual case: one triangle
        VSE_UNROLL for (int j = 0; j < M; ++j) {
          VSE_UNROLL for (int i = 0; i <= j; ++i) r_candidate(j, i) = r_candidate(i, j) =
              R(i, j) + diff(i, j);
        }
      } else {
        r_candidate = R + detail::measurementGainProduct(in, diff);
      }
      MatM r_new = R;
      detail::mergeFused<T, M>(r_new, r_candidate, usable);
      if (!detail::boundAndCheck(r_new, lim.r_floor, lim.r_ceiling, faults, r_symmetric)) {
        r_new = R;
        detail::mergeFused<T, M>(r_new, detail::diagonalOf(r_candidate), usable);
        detail::bound(r_new, lim.r_floor, lim.r_ceiling, faults);
        // With every row usable r_new is now diagonal with floored entries; otherwise the kept
        // part of the old R may be too correlated with the new diagonal.
        if (!all && !isPositiveDefinite(r_new, T(kDefinitenessMargin))) {
          r_new = detail::diagonalOf(r_new);
          detail::bound(r_new, lim.r_floor, lim.r_ceiling, faults);
        }
        faults |= kNoiseFallback;
      }
      R = r_new;
    }
    if (lim.adapt_q && (in.Kr == nullptr || lim.q_diagonal)) {
      // MLP-EKF (eq 64 as Q + K (Cv - S) K'): on Q's diagonal only. Q stays diagonal (Q0 is),
      // so once floored it is positive definite by construction and the update is a continuous
      // function of the data. The full candidate lost definiteness at many steps, and its
      // fallback to the diagonal was a switch that amplified last-bit rounding: float against
      // double on the golden input differed by 1.5e-2 rad/s in r (now 9e-7), and the aarch64
      // build's double output by more than 1e-6 relative from x86's (now 2.5e-10). The EM form
      // (Kq = Gq) takes the same path when Q is held diagonal.
      detail::addDiagonalOfCongruence(Q, in.Kq, diff);
      detail::bound(Q, lim.q_floor, lim.q_ceiling, faults);
    } else if (lim.adapt_q) {
      // MLP-UKF (the EM form, eq 65-67), in place: the fallback needs only the diagonal.
      detail::addCongruence(Q, T(1), in.Kq, diff);
      T candidate_diagonal[N];
      VSE_UNROLL for (int i = 0; i < N; ++i) candidate_diagonal[i] = Q(i, i);
      if (!detail::boundAndCheck(Q, lim.q_floor, lim.q_ceiling, faults, true)) {
        Q.setZero();  // the candidate's diagonal: positive definite once floored
        VSE_UNROLL for (int i = 0; i < N; ++i) Q(i, i) = candidate_diagonal[i];
        detail::bound(Q, lim.q_floor, lim.q_ceiling, faults);
        faults |= kNoiseFallback;
      }
    }
    return faults;
  }

 private:
  void push(const Eigen::Matrix<T, M, 1>& e, std::uint8_t mask) {
    if (filled_ == Window && mask == kAllRows<M> && mask_[head_] == kAllRows<M>) {
      replaceFullyFused(e_[head_], e);
    } else {
      if (filled_ == Window) accumulate(e_[head_], mask_[head_], T(-1));
      accumulate(e, mask, T(1));
    }
    e_[head_] = e;
    mask_[head_] = mask;
    if (++head_ == Window) head_ = 0;
    if (filled_ < Window) ++filled_;
    if (head_ == 0) {  // recompute from the stored window: no drift from add/subtract
      sum_.setZero();
      clearCounts();
      for (int k = 0; k < filled_; ++k) accumulate(e_[k], mask_[k], T(1));
    }
  }

  void clearCounts() {
    for (auto& row : count_) {
      for (std::uint16_t& c : row) c = 0;
    }
  }

  // Cv - S when some rows were not fused this step: pairs of fused rows with samples in the
  // window. Returns the usable rows (fused, with samples); the rest of diff is zero.
  std::uint8_t partialDifference(const InnovationRecord<T, N, M>& in,
                                 Eigen::Matrix<T, M, M>& diff) const {
    diff.setZero();
    std::uint8_t usable = in.mask;
    for (int i = 0; i < M; ++i) {
      for (int j = i; j < M; ++j) {
        if (((in.mask >> i) & 1u) == 0 || ((in.mask >> j) & 1u) == 0) continue;
        if (count_[i][j] > 0) {
          diff(i, j) = sum_(i, j) / T(count_[i][j]) - in.S(i, j);
          diff(j, i) = diff(i, j);
        } else {
          usable = static_cast<std::uint8_t>(usable & ~((1u << i) | (1u << j)));
        }
      }
    }
    detail::maskSymmetric(diff, usable);
    return usable;
  }

  // The usual push: a fully fused innovation replaces a fully fused one, so no count changes.
  // Entry by entry the same operations in the same order as accumulate(old, -1) followed by
  // accumulate(e, +1), so the sums are bit for bit those of the general path.
  void replaceFullyFused(const Eigen::Matrix<T, M, 1>& old, const Eigen::Matrix<T, M, 1>& e) {
    VSE_UNROLL for (int i = 0; i < M; ++i) {
      VSE_UNROLL for (int j = i; j < M; ++j) {
        sum_(i, j) = (sum_(i, j) - old(i) * old(j)) + e(i) * e(j);
      }
    }
  }

  // One triangle of the running sums (e e' is exactly symmetric: the other is the same).
  void accumulate(const Eigen::Matrix<T, M, 1>& e, std::uint8_t mask, T sign) {
    const int step = sign > T(0) ? 1 : -1;
    VSE_UNROLL for (int i = 0; i < M; ++i) {
      if (((mask >> i) & 1u) == 0) continue;
      VSE_UNROLL for (int j = i; j < M; ++j) {
        if (((mask >> j) & 1u) == 0) continue;
        sum_(i, j) += sign * e(i) * e(j);
        count_[i][j] = static_cast<std::uint16_t>(count_[i][j] + step);
      }
    }
  }

  Eigen::Matrix<T, M, 1> e_[Window] = {};
  std::uint8_t mask_[Window] = {};
  Eigen::Matrix<T, M, M> sum_ = Eigen::Matrix<T, M, M>::Zero();  // upper triangle used
  std::uint16_t count_[M][M] = {};  // steps in the window with both rows fused (upper triangle)
  int head_ = 0;
  int filled_ = 0;
};

// The window used by the techniques II and IV: 50 steps, 0.5 s at 100 Hz (the paper gives no N;
// shorter windows track faster but scatter more, see tests/noise_adaptation_test.cpp).
template <typename T, int N, int M>
using MaximumLikelihood = MaximumLikelihoodWindow<T, N, M, 50>;

}  // namespace vse::estimator
