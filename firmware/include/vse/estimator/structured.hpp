// The EKF's covariance algebra written for this model's structure (issue 6): the random-walk
// rows of F are unit rows, measurement rows that read one state are unit rows of H, and P is
// symmetric, so each product computes only what is not known in advance, and only one triangle
// of each symmetric result (mirrored, so P stays exactly symmetric). Each function equals its
// dense formula up to rounding (tests/structured_test.cpp checks them against Eigen).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "vse/estimator/linalg.hpp"

namespace vse::estimator {

// P <- F P F' + Q (eq 22) for a symmetric P and Q and an F with the structure Model declares:
// rows D = Model::kRandomWalkStart to N-1 are unit rows (random-walk states), and bit k of
// Model::kTransitionColumns[i] says whether F(i, k) can be non-zero; the products skip the
// entries that cannot. With G = F[0:D,:] P: the top-left block is G F[0:D,:]', the top-right
// block is G[:, D:N], the bottom-right block is P's own.
template <typename Model, typename T, int N>
[[gnu::always_inline]] inline void propagateCovariance(const Eigen::Matrix<T, N, N>& F,
                                                       Eigen::Matrix<T, N, N>& P,
                                                       const Eigen::Matrix<T, N, N>& Q) {
  constexpr int D = Model::kRandomWalkStart;
  constexpr const auto& columns = Model::kTransitionColumns;
  T G[D][N];
  VSE_UNROLL for (int i = 0; i < D; ++i) {
    VSE_UNROLL for (int j = 0; j < N; ++j) {
      T s = T(0);
      VSE_UNROLL for (int k = 0; k < N; ++k) {
        if (((columns[i] >> k) & 1u) != 0) s += F(i, k) * P(k, j);
      }
      G[i][j] = s;
    }
  }
  VSE_UNROLL for (int i = 0; i < D; ++i) {
    VSE_UNROLL for (int j = i; j < D; ++j) {
      T s = T(0);
      VSE_UNROLL for (int k = 0; k < N; ++k) {
        if (((columns[j] >> k) & 1u) != 0) s += G[i][k] * F(j, k);
      }
      P(i, j) = s + Q(i, j);
    }
    VSE_UNROLL for (int j = D; j < N; ++j) P(i, j) = G[i][j] + Q(i, j);
  }
  VSE_UNROLL for (int i = D; i < N; ++i) {
    VSE_UNROLL for (int j = i; j < N; ++j) P(i, j) += Q(i, j);
  }
  mirrorUpper(P);
}

// HP = H P for a symmetric P and an H with the structure Model declares: row i reads state
// Model::kUnitMeasurement[i] alone (that row of H is h * e_k, h taken from H itself), or, for a
// dense row (-1), the states whose bits are set in Model::kMeasurementColumns[i].
template <typename Model, typename T, int N, int M>
[[gnu::always_inline]] inline void multiplyHP(const Eigen::Matrix<T, M, N>& H,
                                              const Eigen::Matrix<T, N, N>& P,
                                              Eigen::Matrix<T, M, N>& HP) {
  constexpr const auto& unit = Model::kUnitMeasurement;
  constexpr const auto& columns = Model::kMeasurementColumns;
  VSE_UNROLL for (int i = 0; i < M; ++i) {
    if (unit[i] >= 0) {
      const T h = H(i, unit[i]);
      VSE_UNROLL for (int j = 0; j < N; ++j) HP(i, j) = h * P(unit[i], j);
    } else {
      VSE_UNROLL for (int j = 0; j < N; ++j) {
        T s = T(0);
        VSE_UNROLL for (int k = 0; k < N; ++k) {
          if (((columns[i] >> k) & 1u) != 0) s += H(i, k) * P(k, j);
        }
        HP(i, j) = s;
      }
    }
  }
}

// S = (H P) H' + R, symmetric (eq 23's innovation covariance), H structured as for multiplyHP.
template <typename Model, typename T, int N, int M>
[[gnu::always_inline]] inline void innovationCovariance(const Eigen::Matrix<T, M, N>& HP,
                                                        const Eigen::Matrix<T, M, N>& H,
                                                        const Eigen::Matrix<T, M, M>& R,
                                                        Eigen::Matrix<T, M, M>& S) {
  constexpr const auto& unit = Model::kUnitMeasurement;
  constexpr const auto& columns = Model::kMeasurementColumns;
  VSE_UNROLL for (int j = 0; j < M; ++j) {
    VSE_UNROLL for (int i = 0; i <= j; ++i) {
      T s;
      if (unit[j] >= 0) {
        s = HP(i, unit[j]) * H(j, unit[j]);
      } else {
        s = T(0);
        VSE_UNROLL for (int k = 0; k < N; ++k) {
          if (((columns[j] >> k) & 1u) != 0) s += HP(i, k) * H(j, k);
        }
      }
      S(i, j) = s + R(i, j);
    }
  }
  mirrorUpper(S);
}

// The Joseph form of eq 25, P <- (I - K H) P (I - K H)' + K R K', expanded with S = H P H' + R:
//   P <- A + C K',  A = P - K (H P),  C = K S - (H P)'.
// This is the same function of K (so it keeps the Joseph form's first-order insensitivity to an
// error in K: C is that error times S, and vanishes for the exact gain), at about a third of the
// dense form's multiplications; only the upper triangle is computed. HP carries zero rows and K
// zero columns for measurements not fused; S is the factorised (masked) innovation covariance.
template <typename T, int N, int M>
inline void josephUpdate(Eigen::Matrix<T, N, N>& P, const Eigen::Matrix<T, N, M>& K,
                         const Eigen::Matrix<T, M, N>& HP, const Eigen::Matrix<T, M, M>& S) {
  T C[N][M];
  VSE_UNROLL for (int i = 0; i < N; ++i) {
    VSE_UNROLL for (int m = 0; m < M; ++m) {
      T s = -HP(m, i);
      VSE_UNROLL for (int l = 0; l < M; ++l) s += K(i, l) * S(l, m);
      C[i][m] = s;
    }
  }
  VSE_UNROLL for (int j = 0; j < N; ++j) {
    VSE_UNROLL for (int i = 0; i <= j; ++i) {
      T s = P(i, j);
      VSE_UNROLL for (int m = 0; m < M; ++m) s += C[i][m] * K(j, m) - K(i, m) * HP(m, j);
      P(i, j) = s;
    }
  }
  mirrorUpper(P);
}

}  // namespace vse::estimator
