// LP / QP / SOCP cases with known optima, infeasibility certificates, dense vs sparse agreement and
// input validation of the conic interior-point solver.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <utility>

#include "contactplan/io/error.h"
#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/test/conic_solver_test_util.h"

namespace contactplan::opt {
namespace {

using testing::ExpectDualInfeasibleCertificate;
using testing::ExpectOptimal;
using testing::ExpectPrimalInfeasibleCertificate;
using testing::InfeasibleLp;
using testing::SmallLp;
using testing::Sparse;
using testing::SparseUpper;
using testing::WithKkt;

class ConicSolverBothPaths : public ::testing::TestWithParam<KktMethod> {};

INSTANTIATE_TEST_SUITE_P(Kkt, ConicSolverBothPaths, testing::kAllKkt, testing::KktName);

TEST_P(ConicSolverBothPaths, LpReachesTheVertexOptimum) {
  const ConicProblem pr = SmallLp();
  const SolveResult r = Solve(pr, WithKkt(GetParam()));
  ExpectOptimal(pr, r, 1e-7);
  EXPECT_NEAR(r.x[0], 1.6, 1e-7);
  EXPECT_NEAR(r.x[1], 1.2, 1e-7);
  EXPECT_NEAR(r.primal_objective, -2.8, 1e-7);
  // Duals of the two active constraints: y = (2/5, 1/5) solves Aᵀ_act y = −c.
  EXPECT_NEAR(r.y[0], 0.4, 1e-7);
  EXPECT_NEAR(r.y[1], 0.2, 1e-7);
}

// min ½‖x‖² s.t. x1 + x2 = 1, x1 ≥ 0.7: x = (0.7, 0.3), value 0.29.
TEST_P(ConicSolverBothPaths, QpWithEqualityAndActiveBound) {
  ConicProblem pr;
  pr.P = SparseUpper(Eigen::Matrix2d::Identity());
  pr.c = Eigen::Vector2d::Zero();
  Eigen::MatrixXd A(2, 2);
  A << 1, 1, -1, 0;
  pr.A = Sparse(A);
  pr.b = Eigen::Vector2d(1.0, -0.7);
  pr.cones.zero = 1;
  pr.cones.nonnegative = 1;
  const SolveResult r = Solve(pr, WithKkt(GetParam()));
  ExpectOptimal(pr, r, 1e-7);
  EXPECT_NEAR(r.x[0], 0.7, 1e-7);
  EXPECT_NEAR(r.x[1], 0.3, 1e-7);
  EXPECT_NEAR(r.primal_objective, 0.29, 1e-8);
}

// min cᵀu s.t. ‖u‖ ≤ ρ: u* = −ρ c/‖c‖, value −ρ‖c‖.
TEST_P(ConicSolverBothPaths, SocpLinearObjectiveOnABall) {
  ConicProblem pr;
  pr.c = Eigen::Vector2d(3.0, -4.0);
  Eigen::MatrixXd A(3, 2);
  A << 0, 0, -1, 0, 0, -1;
  pr.A = Sparse(A);
  pr.b = Eigen::Vector3d(2.0, 0.0, 0.0);
  pr.cones.second_order = {3};
  const SolveResult r = Solve(pr, WithKkt(GetParam()));
  ExpectOptimal(pr, r, 1e-7);
  EXPECT_NEAR(r.primal_objective, -10.0, 1e-7);
  EXPECT_NEAR(r.x[0], -1.2, 1e-6);
  EXPECT_NEAR(r.x[1], 1.6, 1e-6);
}

// min t s.t. (t, 1, u) ∈ Q_r (2t ≥ ‖u‖²) with u = (1, 2): t* = 5/2. The free variable t enters
// only through the rotated cone.
TEST_P(ConicSolverBothPaths, RotatedConeGivesHalfSquaredNorm) {
  ConicProblem pr;
  pr.c = Eigen::VectorXd::Ones(1);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 1);
  A(0, 0) = -1.0;
  pr.A = Sparse(A);
  pr.b = Eigen::Vector4d(0.0, 1.0, 1.0, 2.0);
  pr.cones.rotated = {4};
  const SolveResult r = Solve(pr, WithKkt(GetParam()));
  ExpectOptimal(pr, r, 1e-7);
  EXPECT_NEAR(r.x[0], 2.5, 1e-7);
}

TEST_P(ConicSolverBothPaths, InfeasibleLpGivesCertificate) {
  const ConicProblem pr = InfeasibleLp();
  const SolveResult r = Solve(pr, WithKkt(GetParam()));
  ExpectPrimalInfeasibleCertificate(pr, r, 1e-8);
}

// min −x1 s.t. x ≥ 0, x2 ≤ 1: unbounded along x1.
TEST_P(ConicSolverBothPaths, UnboundedLpGivesCertificate) {
  ConicProblem pr;
  pr.c = Eigen::Vector2d(-1.0, 0.0);
  Eigen::MatrixXd A(3, 2);
  A << -1, 0, 0, -1, 0, 1;
  pr.A = Sparse(A);
  pr.b = Eigen::Vector3d(0.0, 0.0, 1.0);
  pr.cones.nonnegative = 3;
  const SolveResult r = Solve(pr, WithKkt(GetParam()));
  ExpectDualInfeasibleCertificate(pr, r, 1e-8);
}

// ‖u‖ ≤ 1 and u1 ≥ 2.
TEST_P(ConicSolverBothPaths, InfeasibleSocpGivesCertificate) {
  ConicProblem pr;
  pr.c = Eigen::Vector2d(1.0, 1.0);
  Eigen::MatrixXd A(4, 2);
  A << -1, 0, 0, 0, -1, 0, 0, -1;
  pr.A = Sparse(A);
  pr.b = Eigen::Vector4d(-2.0, 1.0, 0.0, 0.0);
  pr.cones.nonnegative = 1;
  pr.cones.second_order = {3};
  const SolveResult r = Solve(pr, WithKkt(GetParam()));
  ExpectPrimalInfeasibleCertificate(pr, r, 1e-8);
}

// min −t + u1 s.t. t ≥ ‖u‖ is unbounded (t → ∞ along the cone's axis).
TEST_P(ConicSolverBothPaths, UnboundedSocpGivesCertificate) {
  ConicProblem pr;
  pr.c = Eigen::Vector3d(-1.0, 1.0, 0.0);
  pr.A = Sparse(-Eigen::MatrixXd::Identity(3, 3));
  pr.b = Eigen::Vector3d::Zero();
  pr.cones.second_order = {3};
  const SolveResult r = Solve(pr, WithKkt(GetParam()));
  ExpectDualInfeasibleCertificate(pr, r, 1e-8);
}

TEST_P(ConicSolverBothPaths, CqdcShapedSocpSatisfiesKkt) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const ConicProblem pr = testing::RandomCqdcProblem(22, 20, seed);
    const SolveResult r = Solve(pr, WithKkt(GetParam()));
    ExpectOptimal(pr, r, 1e-7);
    EXPECT_LE(r.iterations, 30) << "seed " << seed;
  }
}

TEST(ConicSolver, DenseAndSparsePathsAgree) {
  for (unsigned seed = 11; seed <= 14; ++seed) {
    ConicProblem pr = testing::RandomCqdcProblem(15, 12, seed);
    // Add an equality and two bounds so that every cone type of the LP/SOC path is exercised.
    const int n = 15, m_soc = 36;
    Eigen::MatrixXd A = Eigen::MatrixXd(pr.A);
    Eigen::MatrixXd A2 = Eigen::MatrixXd::Zero(m_soc + 3, n);
    A2.row(0).setOnes();
    A2(1, 0) = -1.0;
    A2(2, 1) = 1.0;
    A2.bottomRows(m_soc) = A;
    Eigen::VectorXd b2(m_soc + 3);
    b2 << 0.0, 0.2, 0.3, pr.b;  // x = 0 is feasible.
    pr.A = Sparse(A2);
    pr.b = b2;
    pr.cones.zero = 1;
    pr.cones.nonnegative = 2;
    ConicSolver dense, sparse;
    dense.Setup(pr, WithKkt(KktMethod::kDense));
    sparse.Setup(pr, WithKkt(KktMethod::kSparse));
    EXPECT_TRUE(dense.uses_dense_kkt());
    EXPECT_FALSE(sparse.uses_dense_kkt());
    const SolveResult& rd = dense.Solve();
    const SolveResult& rs = sparse.Solve();
    ExpectOptimal(pr, rd, 1e-7);
    ExpectOptimal(pr, rs, 1e-7);
    EXPECT_LE((rd.x - rs.x).lpNorm<Eigen::Infinity>(), 1e-6) << "seed " << seed;
    EXPECT_LE((rd.y - rs.y).lpNorm<Eigen::Infinity>(), 1e-6) << "seed " << seed;
    EXPECT_NEAR(rd.primal_objective, rs.primal_objective,
                1e-7 * (1 + std::abs(rd.primal_objective)));
  }
}

TEST(ConicSolver, CqdcShapedSocpsTakeTheDensePath) {
  for (const auto& [n, contacts] : {std::pair{22, 20}, std::pair{60, 40}}) {
    ConicSolver solver;
    solver.Setup(testing::RandomCqdcProblem(n, contacts, 1), SolverOptions());
    EXPECT_EQ(solver.kkt_method(), KktMethod::kDense) << "n " << n << ", contacts " << contacts;
    EXPECT_EQ(solver.Solve().status, SolveStatus::kSolved) << solver.result().summary();
  }
}

TEST(ConicSolver, BadlyScaledLpStillSolves) {
  ConicProblem pr = SmallLp();
  Eigen::MatrixXd A = Eigen::MatrixXd(pr.A);
  A.row(0) *= 1e4;
  pr.b[0] *= 1e4;
  A.col(1) *= 1e-3;
  pr.c[1] *= 1e-3;
  pr.A = Sparse(A);
  const SolveResult r = Solve(pr);
  ExpectOptimal(pr, r, 1e-7);
  EXPECT_NEAR(r.primal_objective, -2.8, 1e-6);
  EXPECT_NEAR(r.x[1], 1.2e3, 1e-3);
}

TEST(ConicSolver, IterationLimitIsReported) {
  SolverOptions o;
  o.max_iterations = 2;
  const SolveResult r = Solve(testing::RandomCqdcProblem(10, 5, 3), o);
  EXPECT_EQ(r.status, SolveStatus::kMaxIterations);
  EXPECT_EQ(r.iterations, 2);
}

TEST(ConicSolver, TimeLimitIsReported) {
  SolverOptions o;
  o.time_limit_s = 0.0;
  const SolveResult r = Solve(testing::RandomCqdcProblem(10, 5, 3), o);
  EXPECT_EQ(r.status, SolveStatus::kTimeLimit);
}

TEST(ConicSolver, StatusNamesMatchTheCliVocabulary) {
  EXPECT_STREQ(ToString(SolveStatus::kSolved), "solved");
  EXPECT_STREQ(ToString(SolveStatus::kPrimalInfeasible), "primal_infeasible");
  EXPECT_STREQ(ToString(SolveStatus::kDualInfeasible), "dual_infeasible");
  EXPECT_STREQ(ToString(SolveStatus::kMaxIterations), "max_iterations");
  EXPECT_STREQ(ToString(SolveStatus::kTimeLimit), "time_limit");
  EXPECT_STREQ(ToString(SolveStatus::kNumericalError), "numerical_error");
}

std::string FieldOfError(const ConicProblem& pr, const SolverOptions& options = {}) {
  try {
    ConicSolver solver;
    solver.Setup(pr, options);
  } catch (const io::InputError& e) {
    return e.field();
  }
  return "";
}

TEST(ConicSolver, SetupRejectsMalformedInput) {
  ConicProblem pr = SmallLp();
  pr.b[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(FieldOfError(pr), "b");
  pr = SmallLp();
  pr.b.resize(3);
  EXPECT_EQ(FieldOfError(pr), "b");
  pr = SmallLp();
  pr.A.coeffRef(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(FieldOfError(pr), "A");
  pr = SmallLp();
  pr.c.resize(3);
  EXPECT_EQ(FieldOfError(pr), "A");
  pr = SmallLp();
  pr.P = Sparse(Eigen::Matrix2d::Ones());  // Has an entry below the diagonal.
  EXPECT_EQ(FieldOfError(pr), "P");
  pr = SmallLp();
  pr.cones.nonnegative = 2;
  pr.cones.rotated = {1, 1};
  EXPECT_EQ(FieldOfError(pr), "cones");
  pr = SmallLp();
  EXPECT_EQ(FieldOfError(pr), "");
}

TEST(ConicSolver, SetupRejectsOptionsOutOfRange) {
  const ConicProblem pr = SmallLp();
  const auto field = [&pr](const std::function<void(SolverOptions*)>& change) {
    SolverOptions o;
    change(&o);
    return FieldOfError(pr, o);
  };
  EXPECT_EQ(field([](SolverOptions* o) { o->tol_feas = 0.0; }), "tolerances");
  EXPECT_EQ(field([](SolverOptions* o) { o->tol_gap_rel = std::nan(""); }), "tolerances");
  EXPECT_EQ(field([](SolverOptions* o) { o->max_iterations = 0; }), "max_iterations");
  EXPECT_EQ(field([](SolverOptions* o) { o->time_limit_s = -1.0; }), "time_limit_s");
  EXPECT_EQ(field([](SolverOptions* o) { o->step_fraction = 1.0; }), "step_fraction");
  EXPECT_EQ(field([](SolverOptions* o) { o->refinement_stop_ratio = 0.5; }),
            "refinement_stop_ratio");
  EXPECT_EQ(field([](SolverOptions* o) { o->equilibrate_max_scaling = 0.5; }),
            "equilibrate_min_scaling");
  EXPECT_EQ(field([](SolverOptions* o) { o->warm_start_margin = 0.0; }), "warm_start_margin");
  EXPECT_EQ(field([](SolverOptions*) {}), "");
  ConicSolver solver;
  solver.Setup(pr, {});
  EXPECT_THROW(solver.set_time_limit_s(-1.0), io::InputError);
}

}  // namespace
}  // namespace contactplan::opt
