// Small fixed-size linear algebra the filters need, written so that a failure is a return
// value (never an assert) and nothing allocates.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "vse/model/unroll.hpp"

namespace vse::estimator {

template <typename Derived>
bool allFinite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

// Mirrors the upper triangle of A into its lower one.
template <typename T, int N>
inline void mirrorUpper(Eigen::Matrix<T, N, N>& A) {
  VSE_UNROLL for (int j = 0; j < N; ++j) {
    VSE_UNROLL for (int i = j + 1; i < N; ++i) A(i, j) = A(j, i);
  }
}

// A = (A + A') / 2 in place: forced symmetry after every predict and update (NOTES section 6:
// without it the asymmetric part grows about 1.3x a step and P reaches NaN).
template <typename T, int N>
void symmetrize(Eigen::Matrix<T, N, N>& A) {
  VSE_UNROLL for (int i = 0; i < N; ++i) {
    VSE_UNROLL for (int j = i + 1; j < N; ++j) {
      const T v = T(0.5) * (A(i, j) + A(j, i));
      A(i, j) = v;
      A(j, i) = v;
    }
  }
}

// The lower triangle of the Cholesky factor L with A = L L' (the strict upper triangle of L is
// not written). Returns false if A is not (numerically) positive definite or not finite; L is
// then unspecified.
template <typename T, int N>
bool choleskyLower(const Eigen::Matrix<T, N, N>& A, Eigen::Matrix<T, N, N>& L) {
  using std::sqrt;
  VSE_UNROLL for (int j = 0; j < N; ++j) {
    T d = A(j, j);
    VSE_UNROLL for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > T(0)) || !std::isfinite(d)) return false;
    const T ljj = sqrt(d);
    L(j, j) = ljj;
    const T inv = T(1) / ljj;
    VSE_UNROLL for (int i = j + 1; i < N; ++i) {
      T s = A(i, j);
      VSE_UNROLL for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s * inv;
    }
  }
  return true;
}

// Lower Cholesky factor L with A = L L', as a full matrix (zero above the diagonal).
template <typename T, int N>
bool cholesky(const Eigen::Matrix<T, N, N>& A, Eigen::Matrix<T, N, N>& L) {
  if (!choleskyLower(A, L)) return false;
  VSE_UNROLL for (int j = 1; j < N; ++j) {
    VSE_UNROLL for (int i = 0; i < j; ++i) L(i, j) = T(0);
  }
  return true;
}

// Solves L Y = B in place (forward substitution).
template <typename T, int N, int K>
void forwardSubstitute(const Eigen::Matrix<T, N, N>& L, Eigen::Matrix<T, N, K>& B) {
  T inv[N];
  VSE_UNROLL for (int i = 0; i < N; ++i) inv[i] = T(1) / L(i, i);
  VSE_UNROLL for (int c = 0; c < K; ++c) {
    VSE_UNROLL for (int i = 0; i < N; ++i) {
      T s = B(i, c);
      VSE_UNROLL for (int k = 0; k < i; ++k) s -= L(i, k) * B(k, c);
      B(i, c) = s * inv[i];
    }
  }
}

// Solves L' X = Y in place (back substitution).
template <typename T, int N, int K>
void backSubstitute(const Eigen::Matrix<T, N, N>& L, Eigen::Matrix<T, N, K>& B) {
  T inv[N];
  VSE_UNROLL for (int i = 0; i < N; ++i) inv[i] = T(1) / L(i, i);
  VSE_UNROLL for (int c = 0; c < K; ++c) {
    VSE_UNROLL for (int i = N - 1; i >= 0; --i) {
      T s = B(i, c);
      VSE_UNROLL for (int k = i + 1; k < N; ++k) s -= L(k, i) * B(k, c);
      B(i, c) = s * inv[i];
    }
  }
}

// Solves (L L') X = B in place.
template <typename T, int N, int K>
void choleskySolve(const Eigen::Matrix<T, N, N>& L, Eigen::Matrix<T, N, K>& B) {
  forwardSubstitute(L, B);
  backSubstitute(L, B);
}

// Stores X' where (L L') X = B: the same operations, in the same order, as choleskySolve on a
// copy of B followed by a transpose, without the two copies (the EKF's gain K = (S^-1 H P)').
template <typename T, int N, int K>
void choleskySolveTransposed(const Eigen::Matrix<T, N, N>& L, const Eigen::Matrix<T, N, K>& B,
                             Eigen::Matrix<T, K, N>& Xt) {
  T inv[N];
  VSE_UNROLL for (int i = 0; i < N; ++i) inv[i] = T(1) / L(i, i);
  VSE_UNROLL for (int c = 0; c < K; ++c) {
    T y[N];
    VSE_UNROLL for (int i = 0; i < N; ++i) {
      T s = B(i, c);
      VSE_UNROLL for (int k = 0; k < i; ++k) s -= L(i, k) * y[k];
      y[i] = s * inv[i];
    }
    VSE_UNROLL for (int i = N - 1; i >= 0; --i) {
      T s = y[i];
      VSE_UNROLL for (int k = i + 1; k < N; ++k) s -= L(k, i) * Xt(c, k);
      Xt(c, i) = s * inv[i];
    }
  }
}

// Keeps a symmetric positive (semi)definite matrix inside per-diagonal bounds without losing
// definiteness: a diagonal above its ceiling is brought down by the congruence D A D with
// D = diag(sqrt(ceiling / A_ii)) (correlations kept), a diagonal below its floor is raised by
// adding to it (adding a non-negative diagonal keeps definiteness). Returns true if it changed A.
template <typename T, int N>
bool clampDiagonal(Eigen::Matrix<T, N, N>& A, const T* floor, const T* ceiling) {
  using std::sqrt;
  bool changed = false;
  VSE_UNROLL for (int i = 0; i < N; ++i) {
    if (ceiling != nullptr && A(i, i) > ceiling[i]) {
      const T s = sqrt(ceiling[i] / A(i, i));
      A.row(i) *= s;
      A.col(i) *= s;
      A(i, i) = ceiling[i];
      changed = true;
    }
    if (floor != nullptr && !(A(i, i) >= floor[i])) {
      A(i, i) = floor[i];
      changed = true;
    }
  }
  return changed;
}

// Positive definite with a margin: every Cholesky pivot at least `relative_margin` of its
// diagonal entry (for two variables, a correlation of at most sqrt(1 - margin)). A matrix that
// is definite only by a rounding error fails, so that sums built from it (S = H P H' + R) stay
// factorisable, in float too.
template <typename T, int N>
bool isPositiveDefinite(const Eigen::Matrix<T, N, N>& A, T relative_margin = T(0)) {
  using std::sqrt;
  T L[N][N];  // lower triangle only
  VSE_UNROLL for (int j = 0; j < N; ++j) {
    T d = A(j, j);
    VSE_UNROLL for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    if (!(d > relative_margin * A(j, j)) || !(d > T(0)) || !std::isfinite(d)) return false;
    L[j][j] = sqrt(d);
    VSE_UNROLL for (int i = j + 1; i < N; ++i) {
      T s = A(i, j);
      VSE_UNROLL for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      L[i][j] = s / L[j][j];
    }
  }
  return true;
}

}  // namespace vse::estimator
