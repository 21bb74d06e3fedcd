// Solution derivatives of the conic solver: forward (JVP) against central finite differences of
// re-solved problems, adjoint (VJP) consistency ⟨VJP(g), d⟩ = ⟨g, JVP(d)⟩, and an analytic LP case.
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <vector>

#include "contactplan/io/error.h"
#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/test/conic_solver_test_util.h"

namespace contactplan::opt {
namespace {

using testing::InfeasibleLp;
using testing::SmallLp;
using testing::Sparse;
using testing::SparseUpper;

SolverOptions TightOptions(KktMethod method) {
  SolverOptions o;
  o.kkt_method = method;
  o.tol_gap_abs = o.tol_gap_rel = o.tol_feas = 1e-9;
  return o;
}

// A random perturbation on the patterns of P and A.
ConicDerivative RandomDirection(const ConicProblem& pr, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal;
  ConicDerivative d;
  d.dP = pr.P;
  for (int k = 0; k < d.dP.nonZeros(); ++k) d.dP.valuePtr()[k] = 0.3 * normal(gen);
  d.dA = pr.A;
  for (int k = 0; k < d.dA.nonZeros(); ++k) d.dA.valuePtr()[k] = normal(gen);
  d.db.resize(pr.b.size());
  for (int i = 0; i < d.db.size(); ++i) d.db[i] = normal(gen);
  d.dc.resize(pr.c.size());
  for (int i = 0; i < d.dc.size(); ++i) d.dc[i] = normal(gen);
  return d;
}

ConicProblem Perturbed(const ConicProblem& pr, const ConicDerivative& d, double h) {
  ConicProblem q = pr;
  for (int k = 0; k < q.P.nonZeros(); ++k) q.P.valuePtr()[k] += h * d.dP.valuePtr()[k];
  for (int k = 0; k < q.A.nonZeros(); ++k) q.A.valuePtr()[k] += h * d.dA.valuePtr()[k];
  q.b += h * d.db;
  q.c += h * d.dc;
  return q;
}

double Inner(const ConicDerivative& a, const ConicDerivative& b) {
  double v = a.db.dot(b.db) + a.dc.dot(b.dc);
  for (int k = 0; k < a.dA.nonZeros(); ++k) v += a.dA.valuePtr()[k] * b.dA.valuePtr()[k];
  for (int k = 0; k < a.dP.nonZeros(); ++k) v += a.dP.valuePtr()[k] * b.dP.valuePtr()[k];
  return v;
}

// A CQDC-shaped SOCP with a box bound, an equality and a rotated cone (every cone of the LP/SOC
// path).
ConicProblem MixedProblem(unsigned seed) {
  ConicProblem pr = testing::RandomCqdcProblem(6, 4, seed);
  const int n = 6, m_soc = 12;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 + m_soc + 3, n);
  A(0, 0) = 1.0;
  A(0, 1) = 1.0;  // x0 + x1 = 0.1
  A(1, 2) = 1.0;  // x2 ≤ 0.05 (active for most seeds or not; both are fine)
  A.middleRows(2, m_soc) = Eigen::MatrixXd(pr.A);
  A(2 + m_soc, 3) = 1.0;  // (1 − x3, 1, x4) ∈ Q_r: 2(1 − x3) ≥ x4².
  A(2 + m_soc + 2, 4) = -1.0;
  Eigen::VectorXd b(2 + m_soc + 3);
  b << 0.1, 0.05, pr.b, 1.0, 1.0, 0.0;
  pr.A = Sparse(A);
  pr.b = b;
  pr.cones.zero = 1;
  pr.cones.nonnegative = 1;
  pr.cones.rotated = {3};
  return pr;
}

class ConicDerivativeBothPaths : public ::testing::TestWithParam<KktMethod> {};

INSTANTIATE_TEST_SUITE_P(Kkt, ConicDerivativeBothPaths, testing::kAllKkt, testing::KktName);

TEST_P(ConicDerivativeBothPaths, ForwardMatchesCentralFiniteDifferences) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const ConicProblem pr = MixedProblem(seed);
    const SolverOptions o = TightOptions(GetParam());
    ConicSolver solver;
    solver.Setup(pr, o);
    ASSERT_EQ(solver.Solve().status, SolveStatus::kSolved) << solver.result().summary();
    const ConicDerivative d = RandomDirection(pr, 100 + seed);
    const ConicSolutionDerivative jvp = solver.Derivative(d);
    const double h = 2e-5;
    const SolveResult plus = Solve(Perturbed(pr, d, h), o);
    const SolveResult minus = Solve(Perturbed(pr, d, -h), o);
    ASSERT_EQ(plus.status, SolveStatus::kSolved);
    ASSERT_EQ(minus.status, SolveStatus::kSolved);
    const Eigen::VectorXd fd_x = (plus.x - minus.x) / (2 * h);
    const Eigen::VectorXd fd_y = (plus.y - minus.y) / (2 * h);
    const Eigen::VectorXd fd_s = (plus.s - minus.s) / (2 * h);
    const double tol = 3e-3;
    EXPECT_LE((jvp.dx - fd_x).lpNorm<Eigen::Infinity>(), tol * (1 + fd_x.lpNorm<Eigen::Infinity>()))
        << "seed " << seed << "\nJVP dx " << jvp.dx.transpose() << "\nFD  dx " << fd_x.transpose();
    EXPECT_LE((jvp.dy - fd_y).lpNorm<Eigen::Infinity>(), tol * (1 + fd_y.lpNorm<Eigen::Infinity>()))
        << "seed " << seed << "\nJVP dy " << jvp.dy.transpose() << "\nFD  dy " << fd_y.transpose();
    EXPECT_LE((jvp.ds - fd_s).lpNorm<Eigen::Infinity>(), tol * (1 + fd_s.lpNorm<Eigen::Infinity>()))
        << "seed " << seed << "\nJVP ds " << jvp.ds.transpose() << "\nFD  ds " << fd_s.transpose();
  }
}

TEST_P(ConicDerivativeBothPaths, AdjointIsTheTransposeOfForward) {
  for (unsigned seed = 4; seed <= 6; ++seed) {
    const ConicProblem pr = MixedProblem(seed);
    ConicSolver solver;
    solver.Setup(pr, TightOptions(GetParam()));
    ASSERT_EQ(solver.Solve().status, SolveStatus::kSolved);
    const ConicDerivative d = RandomDirection(pr, 200 + seed);
    std::mt19937 gen(300 + seed);
    std::normal_distribution<double> normal;
    ConicSolutionDerivative g;
    g.dx = Eigen::VectorXd::NullaryExpr(pr.c.size(), [&] { return normal(gen); });
    g.dy = Eigen::VectorXd::NullaryExpr(pr.b.size(), [&] { return normal(gen); });
    g.ds = Eigen::VectorXd::NullaryExpr(pr.b.size(), [&] { return normal(gen); });
    const ConicSolutionDerivative jvp = solver.Derivative(d);
    const ConicDerivative vjp = solver.AdjointDerivative(g);
    const double lhs = Inner(vjp, d);
    const double rhs = g.dx.dot(jvp.dx) + g.dy.dot(jvp.dy) + g.ds.dot(jvp.ds);
    EXPECT_NEAR(lhs, rhs, 1e-7 * (1 + std::abs(rhs))) << "seed " << seed;
    ASSERT_EQ(vjp.dA.nonZeros(), pr.A.nonZeros());
    ASSERT_EQ(vjp.dP.nonZeros(), pr.P.nonZeros());
  }
}

// Derivatives (k perturbations of b and c side by side) column by column against central finite
// differences of the re-solved problems, with a perturbation of A folded in as dc + dAᵀy, db − dA
// x.
TEST_P(ConicDerivativeBothPaths, BatchedForwardMatchesCentralFiniteDifferences) {
  const ConicProblem pr = MixedProblem(7);
  const SolverOptions o = TightOptions(GetParam());
  ConicSolver solver;
  solver.Setup(pr, o);
  ASSERT_EQ(solver.Solve().status, SolveStatus::kSolved) << solver.result().summary();
  const int k = 3;
  std::vector<ConicDerivative> directions;
  Eigen::MatrixXd dc(pr.c.size(), k), db(pr.b.size(), k);
  for (int j = 0; j < k; ++j) {
    ConicDerivative d = RandomDirection(pr, 400 + j);
    d.dP *= 0.0;
    if (j < 2) d.dA *= 0.0;
    dc.col(j) = d.dc + d.dA.transpose() * solver.result().y;
    db.col(j) = d.db - d.dA * solver.result().x;
    directions.push_back(d);
  }
  ConicSolutionDerivatives batch;
  solver.Derivatives(dc, db, &batch);
  ASSERT_EQ(batch.dx.cols(), k);
  const double h = 2e-5, tol = 3e-3;
  for (int j = 0; j < k; ++j) {
    const SolveResult plus = Solve(Perturbed(pr, directions[j], h), o);
    const SolveResult minus = Solve(Perturbed(pr, directions[j], -h), o);
    ASSERT_EQ(plus.status, SolveStatus::kSolved);
    ASSERT_EQ(minus.status, SolveStatus::kSolved);
    const Eigen::VectorXd fd_x = (plus.x - minus.x) / (2 * h);
    const Eigen::VectorXd fd_y = (plus.y - minus.y) / (2 * h);
    const Eigen::VectorXd fd_s = (plus.s - minus.s) / (2 * h);
    EXPECT_LE((batch.dx.col(j) - fd_x).lpNorm<Eigen::Infinity>(),
              tol * (1 + fd_x.lpNorm<Eigen::Infinity>()))
        << "column " << j;
    EXPECT_LE((batch.dy.col(j) - fd_y).lpNorm<Eigen::Infinity>(),
              tol * (1 + fd_y.lpNorm<Eigen::Infinity>()))
        << "column " << j;
    EXPECT_LE((batch.ds.col(j) - fd_s).lpNorm<Eigen::Infinity>(),
              tol * (1 + fd_s.lpNorm<Eigen::Infinity>()))
        << "column " << j;
  }
  // Only b perturbed (dc with no columns): the same columns as with dc = 0.
  ConicSolutionDerivatives b_only;
  solver.Derivatives(Eigen::MatrixXd(), db, &b_only);
  solver.Derivatives(Eigen::MatrixXd::Zero(pr.c.size(), k), db, &batch);
  EXPECT_TRUE(b_only.dx.isApprox(batch.dx));
  // Wrong sizes and NaN are input errors.
  EXPECT_THROW(solver.Derivatives(dc.topRows(2), db, &batch), io::InputError);
  EXPECT_THROW(solver.Derivatives(dc, db.leftCols(2), &batch), io::InputError);
  Eigen::MatrixXd nan_db = db;
  nan_db(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solver.Derivatives(dc, nan_db, &batch), io::InputError);
}

// At the LP vertex x* = A_act⁻¹ b_act: ∂x*/∂b_0 = A_act⁻¹ e_0 = (−1/5, 3/5), and y, s of the
// inactive rows do not move.
TEST_P(ConicDerivativeBothPaths, LpVertexMovesWithTheActiveRightHandSide) {
  const ConicProblem pr = SmallLp();
  ConicSolver solver;
  solver.Setup(pr, TightOptions(GetParam()));
  ASSERT_EQ(solver.Solve().status, SolveStatus::kSolved);
  ConicDerivative d;
  d.db = Eigen::Vector4d(1.0, 0.0, 0.0, 0.0);
  const ConicSolutionDerivative jvp = solver.Derivative(d);
  EXPECT_NEAR(jvp.dx[0], -0.2, 1e-6);
  EXPECT_NEAR(jvp.dx[1], 0.6, 1e-6);
  EXPECT_NEAR(jvp.dy.norm(), 0.0, 1e-6);
  EXPECT_NEAR(jvp.ds[0], 0.0, 1e-6);
  EXPECT_NEAR(jvp.ds[2], -0.2, 1e-6);  // s_2 = x_0.
  // Adjoint of ℓ = x_0 + x_1: ∂ℓ/∂b = A_act⁻ᵀ 1 on the active rows = (2/5, 1/5, 0, 0) = y*.
  ConicSolutionDerivative g;
  g.dx = Eigen::Vector2d(1.0, 1.0);
  const ConicDerivative vjp = solver.AdjointDerivative(g);
  EXPECT_NEAR(vjp.db[0], 0.4, 1e-6);
  EXPECT_NEAR(vjp.db[1], 0.2, 1e-6);
  EXPECT_NEAR(vjp.db[2], 0.0, 1e-6);
  EXPECT_NEAR(vjp.db[3], 0.0, 1e-6);
}

// min x₀ + x₁ s.t. x₀ + x₁ = 1, x ≥ 0: every point of the segment is optimal, so the solution map
// is not differentiable there (the IPM returns its analytic centre, where neither bound is active
// and the multipliers vanish: strict complementarity fails) and M is singular.
TEST_P(ConicDerivativeBothPaths, ASingularDerivativeSystemThrowsRatherThanReturningNaN) {
  ConicProblem pr;
  pr.P.resize(2, 2);
  pr.c = Eigen::Vector2d(1.0, 1.0);
  Eigen::MatrixXd A(3, 2);
  A << 1, 1, -1, 0, 0, -1;
  pr.A = Sparse(A);
  pr.b = Eigen::Vector3d(1.0, 0.0, 0.0);
  pr.cones.zero = 1;
  pr.cones.nonnegative = 2;
  ConicSolver solver;
  solver.Setup(pr, TightOptions(GetParam()));
  ASSERT_EQ(solver.Solve().status, SolveStatus::kSolved);
  ConicDerivative d;
  d.db = Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_THROW(solver.Derivative(d), std::runtime_error);
}

TEST(ConicDerivative, RequiresASolvedProblem) {
  const ConicProblem pr = InfeasibleLp();
  ConicSolver solver;
  solver.Setup(pr, {});
  ASSERT_EQ(solver.Solve().status, SolveStatus::kPrimalInfeasible);
  EXPECT_THROW(solver.Derivative(ConicDerivative{}), std::logic_error);
}

}  // namespace
}  // namespace contactplan::opt
