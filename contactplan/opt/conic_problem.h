// contactplan/opt/conic_problem.h
//
// The conic program every contactplan solver path shares:
//
//   minimize    ½ xᵀ P x + cᵀ x
//   subject to  A x + s = b,   s ∈ K = {0}^z × R₊^l × Q^{q_1} × … × Q_r^{r_1} × … × S₊^{p_1} × …
//
// with x ∈ Rⁿ, A ∈ R^{m×n} sparse, P ⪰ 0 sparse (upper triangle stored). The rows of A and s are
// ordered cone by cone in the order of `ConeSpec`: zero cone, nonnegative orthant, second-order
// cones Q^k = {(t, u) : t ≥ ‖u‖}, rotated cones Q_r^k = {(t1, t2, u) : 2 t1 t2 ≥ ‖u‖², t1, t2 ≥ 0},
// then PSD cones of side p stored as svec: the lower triangle column by column with off-diagonal
// entries scaled by √2, so that ⟨X, Y⟩ = svec(X)ᵀ svec(Y). The dual is
//
//   maximize  −½ xᵀ P x − bᵀ y   subject to  P x + Aᵀ y + c = 0,   y ∈ K* = K.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace contactplan::opt {

struct ConeSpec {
  int zero = 0;                   // Rows of the zero cone (equalities).
  int nonnegative = 0;            // Rows of the nonnegative orthant.
  std::vector<int> second_order;  // Dimension of each second-order cone (≥ 1).
  std::vector<int> rotated;       // Dimension of each rotated second-order cone (≥ 2).
  std::vector<int> psd;           // Side p of each PSD cone (p(p+1)/2 rows each).

  // Total number of rows m.
  int rows() const;
};

struct ConicProblem {
  Eigen::SparseMatrix<double> P;  // n×n, upper triangle (may be empty: an LP/SOCP).
  Eigen::VectorXd c;              // n.
  Eigen::SparseMatrix<double> A;  // m×n.
  Eigen::VectorXd b;              // m.
  ConeSpec cones;

  int num_variables() const { return static_cast<int>(c.size()); }
  int num_constraints() const { return static_cast<int>(b.size()); }
};

}  // namespace contactplan::opt
