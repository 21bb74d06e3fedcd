// contactplan/opt/test/cone_checks.h
//
// Test-only cone membership, computed from the definitions in conic_problem.h and independent of
// the solver's cone code: for each cone the smallest "eigenvalue" of a vector v,
//
//   R₊: v_i;   Q: t − ‖u‖;   Q_r (t₁, t₂, u): (t₁ + t₂)/√2 − ‖((t₁ − t₂)/√2, u)‖;   S₊:
//   λ_min(smat(v)),
//
// so that v ∈ K (less the zero cone) iff the minimum is ≥ 0. λ_min comes from a symmetric
// eigendecomposition (Eigen::SelfAdjointEigenSolver) of the matrix unpacked from svec.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "contactplan/opt/conic_problem.h"

namespace contactplan::opt::test {

// The symmetric p×p matrix whose svec (lower triangle by columns, off-diagonals ×√2) is `v`.
inline Eigen::MatrixXd Smat(const Eigen::Ref<const Eigen::VectorXd>& v, int p) {
  Eigen::MatrixXd S(p, p);
  int k = 0;
  for (int j = 0; j < p; ++j) {
    for (int i = j; i < p; ++i, ++k) {
      S(i, j) = S(j, i) = i == j ? v[k] : v[k] / std::sqrt(2.0);
    }
  }
  return S;
}

inline double MinEigenvalue(const Eigen::MatrixXd& S) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly)
      .eigenvalues()
      .minCoeff();
}

// Smallest eigenvalue of `v` over the cones after the zero cone; +∞ when there are none.
inline double MinConeEigenvalue(const Eigen::VectorXd& v, const ConeSpec& cones) {
  double lowest = std::numeric_limits<double>::infinity();
  int row = cones.zero;
  for (int i = 0; i < cones.nonnegative; ++i) lowest = std::min(lowest, v[row++]);
  for (int k : cones.second_order) {
    lowest = std::min(lowest, v[row] - v.segment(row + 1, k - 1).norm());
    row += k;
  }
  for (int k : cones.rotated) {
    const double t1 = v[row], t2 = v[row + 1];
    const double u2 = v.segment(row + 2, k - 2).squaredNorm();
    const double d = (t1 - t2) / std::sqrt(2.0);
    lowest = std::min(lowest, (t1 + t2) / std::sqrt(2.0) - std::sqrt(d * d + u2));
    row += k;
  }
  for (int p : cones.psd) {
    lowest = std::min(lowest, MinEigenvalue(Smat(v.segment(row, p * (p + 1) / 2), p)));
    row += p * (p + 1) / 2;
  }
  return lowest;
}

}  // namespace contactplan::opt::test
