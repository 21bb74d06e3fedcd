// contactplan/opt/test/conic_solver_test_util.h
//
// Independent checks for the conic solver tests: KKT residuals, cone membership (the test's own
// eigenvalue computations, not the solver's) and certificates, plus seeded random problems.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "contactplan/opt/conic_problem.h"
#include "contactplan/opt/conic_solver.h"

namespace contactplan::opt::testing {

// Default options with the given KKT path.
inline SolverOptions WithKkt(KktMethod method) {
  SolverOptions o;
  o.kkt_method = method;
  return o;
}

// Every KKT path, and their test-name suffixes (INSTANTIATE_TEST_SUITE_P(Kkt, Suite, kAllKkt,
// KktName)).
inline const auto kAllKkt = ::testing::Values(
    KktMethod::kDense, KktMethod::kSparse, KktMethod::kNormalEquations, KktMethod::kSparseNormal);
inline std::string KktName(const ::testing::TestParamInfo<KktMethod>& info) {
  switch (info.param) {
    case KktMethod::kDense:
      return "Dense";
    case KktMethod::kSparse:
      return "Sparse";
    case KktMethod::kSparseNormal:
      return "SparseNormal";
    default:
      return "NormalEquations";
  }
}

inline Eigen::SparseMatrix<double> Sparse(const Eigen::MatrixXd& M) {
  Eigen::SparseMatrix<double> S = M.sparseView(0.0, 0.0);
  S.makeCompressed();
  return S;
}

inline Eigen::SparseMatrix<double> SparseUpper(const Eigen::MatrixXd& M) {
  Eigen::MatrixXd U = M.triangularView<Eigen::Upper>();
  return Sparse(U);
}

// max x1 + x2 s.t. x1 + 2x2 ≤ 4, 3x1 + x2 ≤ 6, x ≥ 0: optimum at (8/5, 6/5), value 14/5.
inline ConicProblem SmallLp() {
  ConicProblem pr;
  pr.c = Eigen::Vector2d(-1.0, -1.0);
  Eigen::MatrixXd A(4, 2);
  A << 1, 2, 3, 1, -1, 0, 0, -1;
  pr.A = Sparse(A);
  pr.b = Eigen::Vector4d(4.0, 6.0, 0.0, 0.0);
  pr.cones.nonnegative = 4;
  return pr;
}

// Smallest eigenvalue of each cone block of u (as the problem's ConeSpec lays it out), minimum
// over all cones; the zero cone is skipped. Rotated: min(t1, t2, t1 + t2 − √((t1 − t2)² + 2‖u‖²)).
inline double ConeMinEigenvalue(const ConeSpec& k, const Eigen::VectorXd& u) {
  double result = 1e300;
  int r = k.zero;
  for (int i = 0; i < k.nonnegative; ++i) result = std::min(result, u[r++]);
  for (int d : k.second_order) {
    result = std::min(result, u[r] - u.segment(r + 1, d - 1).norm());
    r += d;
  }
  for (int d : k.rotated) {
    const double t1 = u[r], t2 = u[r + 1], un = u.segment(r + 2, d - 2).norm();
    const double lam = 0.5 * (t1 + t2 - std::sqrt((t1 - t2) * (t1 - t2) + 2.0 * un * un));
    result = std::min({result, t1, t2, lam});
    r += d;
  }
  for (int p : k.psd) {
    Eigen::MatrixXd X(p, p);
    int idx = r;
    for (int j = 0; j < p; ++j) {
      for (int i = j; i < p; ++i, ++idx) {
        X(i, j) = X(j, i) = i == j ? u[idx] : u[idx] / std::sqrt(2.0);
      }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(X);
    result = std::min(result, eig.eigenvalues().minCoeff());
    r += p * (p + 1) / 2;
  }
  return result;
}

inline Eigen::VectorXd FullPx(const ConicProblem& pr, const Eigen::VectorXd& x) {
  if (pr.P.nonZeros() == 0) return Eigen::VectorXd::Zero(x.size());
  return pr.P.selfadjointView<Eigen::Upper>() * x;
}

// Optimality conditions of a returned solution, computed from the problem data.
inline void ExpectOptimal(const ConicProblem& pr, const SolveResult& r, double tol) {
  ASSERT_EQ(r.status, SolveStatus::kSolved) << r.summary();
  const Eigen::VectorXd Px = FullPx(pr, r.x);
  const Eigen::VectorXd rp = pr.A * r.x + r.s - pr.b;
  const Eigen::VectorXd rd = Px + pr.A.transpose() * r.y + pr.c;
  const double scale = 1.0 + std::max({r.x.lpNorm<Eigen::Infinity>(), r.y.lpNorm<Eigen::Infinity>(),
                                       r.s.lpNorm<Eigen::Infinity>()});
  EXPECT_LE(rp.lpNorm<Eigen::Infinity>(), tol * scale) << "primal residual";
  EXPECT_LE(rd.lpNorm<Eigen::Infinity>(), tol * scale) << "dual residual";
  EXPECT_GE(ConeMinEigenvalue(pr.cones, r.s), -tol * scale) << "s ∉ K";
  EXPECT_GE(ConeMinEigenvalue(pr.cones, r.y), -tol * scale) << "y ∉ K*";
  EXPECT_LE(std::abs(r.s.dot(r.y)), tol * scale * scale) << "complementarity";
  const double pobj = 0.5 * r.x.dot(Px) + pr.c.dot(r.x);
  const double dobj = -0.5 * r.x.dot(Px) - pr.b.dot(r.y);
  EXPECT_NEAR(pobj, dobj, tol * (1.0 + std::abs(pobj))) << "duality gap";
  EXPECT_NEAR(pobj, r.primal_objective, 1e-12 * (1.0 + std::abs(pobj)));
}

// Aᵀy = 0, bᵀy < 0, y ∈ K*.
inline void ExpectPrimalInfeasibleCertificate(const ConicProblem& pr, const SolveResult& r,
                                              double tol) {
  ASSERT_EQ(r.status, SolveStatus::kPrimalInfeasible) << r.summary();
  const double bty = pr.b.dot(r.y);
  EXPECT_LT(bty, 0.0);
  const Eigen::VectorXd aty = pr.A.transpose() * r.y;
  EXPECT_LE(aty.lpNorm<Eigen::Infinity>(), tol * std::abs(bty) * (1.0 + r.y.lpNorm<1>()));
  EXPECT_GE(ConeMinEigenvalue(pr.cones, r.y), -tol * r.y.lpNorm<Eigen::Infinity>());
}

// Px = 0, Ax + s = 0, s ∈ K, cᵀx < 0.
inline void ExpectDualInfeasibleCertificate(const ConicProblem& pr, const SolveResult& r,
                                            double tol) {
  ASSERT_EQ(r.status, SolveStatus::kDualInfeasible) << r.summary();
  const double ctx = pr.c.dot(r.x);
  EXPECT_LT(ctx, 0.0);
  const double scale = std::abs(ctx) * (1.0 + r.x.lpNorm<1>() + r.s.lpNorm<1>());
  EXPECT_LE(FullPx(pr, r.x).lpNorm<Eigen::Infinity>(), tol * scale);
  EXPECT_LE((pr.A * r.x + r.s).lpNorm<Eigen::Infinity>(), tol * scale);
  EXPECT_GE(ConeMinEigenvalue(pr.cones, r.s), -tol * r.s.lpNorm<Eigen::Infinity>());
}

// min x s.t. x ≥ 1 and x ≤ 0: primal infeasible.
inline ConicProblem InfeasibleLp() {
  ConicProblem pr;
  pr.c = Eigen::VectorXd::Ones(1);
  Eigen::MatrixXd A(2, 1);
  A << -1, 1;
  pr.A = Sparse(A);
  pr.b = Eigen::Vector2d(-1.0, 0.0);
  pr.cones.nonnegative = 2;
  return pr;
}

// A CQDC-shaped step: min ½vᵀQv − τᵀv s.t. J v + e ∈ Q³ × … (A = −J, b = e), Q ≻ 0, e = (φ, 0, 0)
// with φ > 0, so v = 0 is strictly feasible and the problem has a unique solution.
inline ConicProblem RandomCqdcProblem(int n, int cones, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.01, 0.2);
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) M(i, j) = normal(gen);
  }
  const Eigen::MatrixXd Q = M * M.transpose() / n + Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd J(3 * cones, n);
  for (int i = 0; i < 3 * cones; ++i) {
    for (int j = 0; j < n; ++j) J(i, j) = normal(gen);
  }
  ConicProblem pr;
  pr.P = SparseUpper(Q);
  pr.c.resize(n);
  for (int i = 0; i < n; ++i) pr.c[i] = 3.0 * normal(gen);
  pr.A = Sparse(-J);
  pr.b = Eigen::VectorXd::Zero(3 * cones);
  for (int i = 0; i < cones; ++i) pr.b[3 * i] = uniform(gen);
  pr.cones.second_order.assign(cones, 3);
  return pr;
}

}  // namespace contactplan::opt::testing
