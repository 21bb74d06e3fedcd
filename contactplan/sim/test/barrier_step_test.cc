#include "contactplan/sim/barrier_step.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "contactplan/io/error.h"
#include "contactplan/sim/exact_step.h"
#include "contactplan/sim/step_problem.h"
#include "contactplan/sim/test/random_step_problem.h"

namespace contactplan::sim {
namespace {

// Tight enough that central differences of re-solved problems resolve the derivatives.
BarrierOptions AccurateOptions(ConeModel cone, double kappa = 100.0) {
  BarrierOptions options;
  options.cone = cone;
  options.kappa = kappa;
  options.newton_decrement_tol = 1e-22;
  return options;
}

BarrierResult SolveOrDie(const StepProblem& problem, const BarrierOptions& options,
                         BarrierWorkspace* workspace) {
  BarrierResult result;
  SolveBarrierStep(problem, options, workspace, &result);
  EXPECT_EQ(result.status, BarrierStatus::kConverged) << result.Summary();
  return result;
}

double RelativeError(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected) {
  return (actual - expected).norm() / std::max(expected.norm(), 1e-300);
}

// Independent constructions of the two cone forms from DESIGN.md (not the library's builders).
struct Cones {
  std::vector<Eigen::MatrixXd> J;  // Icecream J_i.
  std::vector<Eigen::VectorXd> e;  // Icecream e_i.
  std::vector<Eigen::MatrixXd> G;  // Pyramid rows G_ij of contact i (n_d × n_v).
  std::vector<Eigen::VectorXd> g;  // Pyramid right-hand sides.
  std::vector<Eigen::MatrixXd> D;  // Pyramid edge directions d_ij as columns (d × n_d).
};

Cones MakeCones(const StepProblem& p) {
  const int d = p.tangent_dim;
  Cones cones;
  for (int i = 0; i < p.num_contacts(); ++i) {
    const Eigen::RowVectorXd n_Jc = p.Jc.row((1 + d) * i);
    const Eigen::MatrixXd T_Jc = p.Jc.middleRows((1 + d) * i + 1, d);
    Eigen::MatrixXd J(1 + d, p.num_velocities());
    J << n_Jc / p.mu(i), T_Jc;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(1 + d);
    e(0) = p.phi(i) / (p.mu(i) * p.h);
    Eigen::MatrixXd D(d, 2 * d);
    D.setZero();
    for (int k = 0; k < d; ++k) {
      D(k, 2 * k) = 1.0;
      D(k, 2 * k + 1) = -1.0;
    }
    const Eigen::MatrixXd G =
        -(Eigen::VectorXd::Ones(2 * d) * n_Jc + p.mu(i) * D.transpose() * T_Jc);
    cones.J.push_back(J);
    cones.e.push_back(e);
    cones.G.push_back(G);
    cones.g.push_back(Eigen::VectorXd::Constant(2 * d, p.phi(i) / p.h));
    cones.D.push_back(D);
  }
  return cones;
}

// F(v) straight from the header's definition; +∞ outside the open cones.
double ReferenceObjective(const StepProblem& p, ConeModel cone, double kappa,
                          const Eigen::VectorXd& v) {
  const Cones cones = MakeCones(p);
  double value = kappa * (0.5 * v.dot(p.Q * v) - p.tau.dot(v));
  for (int i = 0; i < p.num_contacts(); ++i) {
    if (cone == ConeModel::kIcecream) {
      const Eigen::VectorXd w = cones.J[i] * v + cones.e[i];
      const double c = w(0) * w(0) - w.tail(p.tangent_dim).squaredNorm();
      if (!(w(0) > 0.0 && c > 0.0)) return std::numeric_limits<double>::infinity();
      value -= std::log(c);
    } else {
      const Eigen::VectorXd r = cones.g[i] - cones.G[i] * v;
      if (!(r.minCoeff() > 0.0)) return std::numeric_limits<double>::infinity();
      value -= r.array().log().sum();
    }
  }
  return value;
}

std::string Name(ConeModel cone) { return cone == ConeModel::kIcecream ? "icecream" : "pyramid"; }

struct ProblemCase {
  int n_v;
  int n_c;
  int tangent_dim;
  ConeModel cone;
  unsigned seed;
};

std::string CaseName(const testing::TestParamInfo<ProblemCase>& info) {
  const ProblemCase& c = info.param;
  return Name(c.cone) + (c.tangent_dim == 1 ? "_planar_" : "_3d_") + std::to_string(c.n_c) +
         "contacts_nv" + std::to_string(c.n_v);
}

class RandomProblemTest : public testing::TestWithParam<ProblemCase> {
 protected:
  StepProblem MakeProblem() const {
    const ProblemCase& c = GetParam();
    return RandomStepProblem(c.n_v, c.n_c, c.tangent_dim, c.seed);
  }
};

TEST_P(RandomProblemTest, ObjectiveMatchesDefinitionAndItsDerivativesMatchFiniteDifferences) {
  const StepProblem p = MakeProblem();
  const ConeModel cone = GetParam().cone;
  const double kappa = 100.0;
  const Eigen::VectorXd v = 0.01 * Eigen::VectorXd::LinSpaced(p.num_velocities(), -1.0, 1.0);
  Eigen::VectorXd gradient;
  Eigen::MatrixXd hessian;
  const double value = EvaluateBarrierObjective(p, cone, kappa, v, &gradient, &hessian);
  ASSERT_TRUE(std::isfinite(value));
  EXPECT_NEAR(value, ReferenceObjective(p, cone, kappa, v), 1e-10 * std::abs(value));

  const double delta = 1e-6;
  Eigen::VectorXd fd_gradient(p.num_velocities());
  Eigen::MatrixXd fd_hessian(p.num_velocities(), p.num_velocities());
  for (int j = 0; j < p.num_velocities(); ++j) {
    const Eigen::VectorXd step = delta * Eigen::VectorXd::Unit(p.num_velocities(), j);
    fd_gradient(j) = (ReferenceObjective(p, cone, kappa, v + step) -
                      ReferenceObjective(p, cone, kappa, v - step)) /
                     (2 * delta);
    Eigen::VectorXd g_plus, g_minus;
    EvaluateBarrierObjective(p, cone, kappa, v + step, &g_plus, nullptr);
    EvaluateBarrierObjective(p, cone, kappa, v - step, &g_minus, nullptr);
    fd_hessian.col(j) = (g_plus - g_minus) / (2 * delta);
  }
  EXPECT_LT(RelativeError(gradient, fd_gradient), 1e-6)
      << "analytic\n"
      << gradient.transpose() << "\nfinite differences\n"
      << fd_gradient.transpose();
  EXPECT_LT(RelativeError(hessian, fd_hessian), 1e-6) << "analytic\n"
                                                      << hessian << "\nfinite differences\n"
                                                      << fd_hessian;
}

TEST_P(RandomProblemTest, SolutionIsStrictlyFeasibleAndStationaryWithTheImpliedDual) {
  const StepProblem p = MakeProblem();
  const ConeModel cone = GetParam().cone;
  const double kappa = 100.0;
  BarrierWorkspace workspace;
  const BarrierResult result = SolveOrDie(p, AccurateOptions(cone, kappa), &workspace);
  const Cones cones = MakeCones(p);
  const int d = p.tangent_dim;
  Eigen::VectorXd contact_sum = Eigen::VectorXd::Zero(p.num_velocities());
  int active = 0;
  for (int i = 0; i < p.num_contacts(); ++i) {
    const Eigen::VectorXd lambda = result.lambda.segment((1 + d) * i, 1 + d);
    const Eigen::VectorXd w = cones.J[i] * result.v + cones.e[i];
    if (cone == ConeModel::kIcecream) {
      EXPECT_GT(w(0), w.tail(d).norm()) << "contact " << i;
      const double c = w(0) * w(0) - w.tail(d).squaredNorm();
      Eigen::VectorXd expected(1 + d);
      expected << w(0), -w.tail(d);
      expected *= 2.0 / (kappa * c);
      EXPECT_LT(RelativeError(lambda, expected), 1e-12) << "contact " << i;
    } else {
      const Eigen::VectorXd r = cones.g[i] - cones.G[i] * result.v;
      EXPECT_GT(r.minCoeff(), 0.0) << "contact " << i;
      const Eigen::VectorXd beta = (kappa * r.array()).inverse();
      EXPECT_LT(RelativeError(result.beta.segment(2 * d * i, 2 * d), beta), 1e-12);
      Eigen::VectorXd expected(1 + d);
      expected << beta.sum(), cones.D[i] * beta;
      expected *= p.mu(i);
      EXPECT_LT(RelativeError(lambda, expected), 1e-12) << "contact " << i;
    }
    EXPECT_GT(lambda(0), lambda.tail(d).norm()) << "λ in the interior of the cone, contact " << i;
    if (lambda(0) > 1e-2) ++active;
    contact_sum += cones.J[i].transpose() * lambda;
  }
  EXPECT_GE(active, 1) << "the random τ should press on at least one contact";
  const Eigen::VectorXd residual = p.Q * result.v - p.tau - contact_sum;
  EXPECT_LT(residual.lpNorm<Eigen::Infinity>(), 1e-10) << "Q v − τ − Σ J_iᵀ λ_i";
  EXPECT_LT(result.stationarity_residual, 1e-10);
  EXPECT_NEAR(result.objective, ReferenceObjective(p, cone, kappa, result.v),
              1e-10 * std::abs(result.objective));
  // v* minimizes F: every nearby point is worse.
  for (int j = 0; j < p.num_velocities(); ++j) {
    const Eigen::VectorXd step = 1e-4 * Eigen::VectorXd::Unit(p.num_velocities(), j);
    EXPECT_GT(ReferenceObjective(p, cone, kappa, result.v + step), result.objective);
    EXPECT_GT(ReferenceObjective(p, cone, kappa, result.v - step), result.objective);
  }
}

// Tangent with columns: ∂/∂τ_j (n_v), ∂/∂φ_i (n_c), then 3 random directions in (τ, φ, Jc).
StepProblemTangent MakeTangent(const StepProblem& p, unsigned seed) {
  const int n_v = p.num_velocities();
  const int n_c = p.num_contacts();
  const int k = n_v + n_c + 3;
  const StepProblem random = RandomStepProblem(n_v, 3 * n_c, p.tangent_dim, seed);
  StepProblemTangent t;
  t.dtau = Eigen::MatrixXd::Zero(n_v, k);
  t.dphi = Eigen::MatrixXd::Zero(n_c, k);
  t.dJc.assign(k, Eigen::MatrixXd::Zero(p.Jc.rows(), n_v));
  t.dtau.leftCols(n_v).setIdentity();
  t.dphi.middleCols(n_v, n_c).setIdentity();
  for (int c = 0; c < 3; ++c) {
    t.dtau.col(n_v + n_c + c) = random.Q.col(c % n_v) / random.Q.col(c % n_v).norm();
    t.dphi.col(n_v + n_c + c) = p.h * random.mu.segment(c * n_c, n_c);
    t.dJc[n_v + n_c + c] = random.Jc.middleRows(c * p.Jc.rows(), p.Jc.rows());
  }
  return t;
}

StepProblem Perturbed(const StepProblem& p, const StepProblemTangent& t, int c, double delta) {
  StepProblem q = p;
  q.tau += delta * t.dtau.col(c);
  q.phi += delta * t.dphi.col(c);
  if (!t.dJc.empty()) q.Jc += delta * t.dJc[c];
  return q;
}

TEST_P(RandomProblemTest, PrimalAndDualDerivativesMatchFiniteDifferencesOfResolvedSteps) {
  const StepProblem p = MakeProblem();
  const ConeModel cone = GetParam().cone;
  const BarrierOptions options = AccurateOptions(cone, 100.0);
  const StepProblemTangent tangent = MakeTangent(p, GetParam().seed + 1000);
  const int k = static_cast<int>(tangent.dtau.cols());
  BarrierWorkspace workspace;
  SolveOrDie(p, options, &workspace);
  StepDerivatives derivatives;
  ASSERT_TRUE(ComputeBarrierStepDerivatives(p, tangent, &workspace, &derivatives));
  ASSERT_EQ(derivatives.dv.cols(), k);

  const double delta = 1e-6;
  Eigen::MatrixXd fd_dv(p.num_velocities(), k);
  Eigen::MatrixXd fd_dlambda(p.Jc.rows(), k);
  BarrierWorkspace fd_workspace;
  for (int c = 0; c < k; ++c) {
    const BarrierResult plus = SolveOrDie(Perturbed(p, tangent, c, delta), options, &fd_workspace);
    const BarrierResult minus =
        SolveOrDie(Perturbed(p, tangent, c, -delta), options, &fd_workspace);
    fd_dv.col(c) = (plus.v - minus.v) / (2 * delta);
    fd_dlambda.col(c) = (plus.lambda - minus.lambda) / (2 * delta);
  }
  const int n_v = p.num_velocities();
  const int n_c = p.num_contacts();
  struct Block {
    const char* name;
    int first, count;
  };
  for (const Block& block : {Block{"tau", 0, n_v}, Block{"phi", n_v, n_c},
                             Block{"random (tau, phi, Jc)", n_v + n_c, 3}}) {
    const auto dv = derivatives.dv.middleCols(block.first, block.count);
    const auto dlambda = derivatives.dlambda.middleCols(block.first, block.count);
    const auto fd_v = fd_dv.middleCols(block.first, block.count);
    const auto fd_lambda = fd_dlambda.middleCols(block.first, block.count);
    EXPECT_LT(RelativeError(dv, fd_v), 1e-5) << "dv/dp, " << block.name << "\nanalytic\n"
                                             << dv << "\nfinite differences\n"
                                             << fd_v;
    EXPECT_LT(RelativeError(dlambda, fd_lambda), 1e-5) << "dλ/dp, " << block.name << "\nanalytic\n"
                                                       << dlambda << "\nfinite differences\n"
                                                       << fd_lambda;
  }
}

TEST_P(RandomProblemTest, DvDtauIsKappaTimesTheInverseHessian) {
  const StepProblem p = MakeProblem();
  const ConeModel cone = GetParam().cone;
  const double kappa = 100.0;
  BarrierWorkspace workspace;
  const BarrierResult result = SolveOrDie(p, AccurateOptions(cone, kappa), &workspace);
  StepProblemTangent tangent;
  tangent.dtau = Eigen::MatrixXd::Identity(p.num_velocities(), p.num_velocities());
  tangent.dphi = Eigen::MatrixXd::Zero(p.num_contacts(), p.num_velocities());
  StepDerivatives derivatives;
  ASSERT_TRUE(ComputeBarrierStepDerivatives(p, tangent, &workspace, &derivatives));
  Eigen::MatrixXd hessian;
  EvaluateBarrierObjective(p, cone, kappa, result.v, nullptr, &hessian);
  const Eigen::MatrixXd expected = kappa * hessian.llt().solve(Eigen::MatrixXd::Identity(
                                               p.num_velocities(), p.num_velocities()));
  EXPECT_LT(RelativeError(derivatives.dv, expected), 1e-10);
  EXPECT_LT(RelativeError(derivatives.dv, derivatives.dv.transpose()), 1e-12);
}

// ∂λ/∂p for the leading parameters only (the simulator's ∂λ/∂u) equals those columns of the full
// ∂λ/∂p, with and without the ∂Jc/∂p term, and ∂v*/∂p is unchanged.
TEST_P(RandomProblemTest, DualDerivativesOfLeadingParametersAreThoseColumnsOfTheFullOnes) {
  const StepProblem p = MakeProblem();
  BarrierWorkspace workspace;
  SolveOrDie(p, AccurateOptions(GetParam().cone), &workspace);
  StepProblemTangent tangent = MakeTangent(p, GetParam().seed + 2000);
  const int k = static_cast<int>(tangent.dtau.cols());
  for (const bool with_dJc : {true, false}) {
    if (!with_dJc) tangent.dJc.clear();
    StepDerivatives full;
    ASSERT_TRUE(ComputeBarrierStepDerivatives(p, tangent, &workspace, &full));
    ASSERT_EQ(full.dlambda.cols(), k);
    for (const int k_dual : {0, 1, p.num_velocities() + 1, k}) {
      StepDerivatives reduced;
      ASSERT_TRUE(ComputeBarrierStepDerivatives(p, tangent, &workspace, &reduced, k_dual));
      ASSERT_EQ(reduced.dlambda.rows(), full.dlambda.rows());
      ASSERT_EQ(reduced.dlambda.cols(), k_dual);
      EXPECT_LT(RelativeError(reduced.dv, full.dv), 1e-14) << "with ∂Jc/∂p " << with_dJc;
      EXPECT_LT(RelativeError(reduced.dlambda, full.dlambda.leftCols(k_dual)), 1e-12)
          << "with ∂Jc/∂p " << with_dJc << ", " << k_dual << " columns\nreduced\n"
          << reduced.dlambda << "\nfull\n"
          << full.dlambda.leftCols(k_dual);
    }
  }
  StepDerivatives too_many;
  EXPECT_THROW(ComputeBarrierStepDerivatives(p, tangent, &workspace, &too_many, k + 1),
               io::InputError);
}

// The transposed tangent (∂τ/∂pᵀ, ∂φ/∂pᵀ) gives the same derivatives as the tangent without
// ∂Jc/∂p, to the bit (the same arithmetic on the same transposed data), and is validated alike.
TEST_P(RandomProblemTest, TransposedTangentGivesTheSameDerivatives) {
  const StepProblem p = MakeProblem();
  BarrierWorkspace workspace;
  SolveOrDie(p, AccurateOptions(GetParam().cone), &workspace);
  StepProblemTangent tangent = MakeTangent(p, GetParam().seed + 3000);
  tangent.dJc.clear();
  tangent.dphi.leftCols(1).setZero();  // A leading parameter that moves no contact.
  StepProblemTangentTransposed transposed{tangent.dtau.transpose(), tangent.dphi.transpose()};
  const int k = static_cast<int>(tangent.dtau.cols());
  for (const int k_dual : {0, 1, k}) {
    StepDerivatives plain, from_transposed;
    ASSERT_TRUE(ComputeBarrierStepDerivatives(p, tangent, &workspace, &plain, k_dual));
    ASSERT_TRUE(ComputeBarrierStepDerivatives(p, transposed, &workspace, &from_transposed, k_dual));
    EXPECT_EQ(from_transposed.dv, plain.dv) << k_dual << " dual columns";
    EXPECT_EQ(from_transposed.dlambda, plain.dlambda) << k_dual << " dual columns";
  }
  StepDerivatives rejected;
  EXPECT_THROW(ComputeBarrierStepDerivatives(p, transposed, &workspace, &rejected, k + 1),
               io::InputError);
  transposed.dphi_t(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ComputeBarrierStepDerivatives(p, transposed, &workspace, &rejected), io::InputError);
  transposed.dphi_t.resize(k, p.num_contacts() + 1);
  transposed.dphi_t.setZero();
  EXPECT_THROW(ComputeBarrierStepDerivatives(p, transposed, &workspace, &rejected), io::InputError);
}

INSTANTIATE_TEST_SUITE_P(Cases, RandomProblemTest,
                         testing::Values(ProblemCase{5, 1, 1, ConeModel::kIcecream, 1},
                                         ProblemCase{6, 5, 1, ConeModel::kIcecream, 2},
                                         ProblemCase{8, 20, 1, ConeModel::kIcecream, 3},
                                         ProblemCase{6, 1, 2, ConeModel::kIcecream, 4},
                                         ProblemCase{8, 5, 2, ConeModel::kIcecream, 5},
                                         ProblemCase{12, 20, 2, ConeModel::kIcecream, 6},
                                         ProblemCase{5, 1, 1, ConeModel::kPyramid, 7},
                                         ProblemCase{6, 5, 1, ConeModel::kPyramid, 8},
                                         ProblemCase{8, 20, 1, ConeModel::kPyramid, 9},
                                         ProblemCase{6, 1, 2, ConeModel::kPyramid, 10},
                                         ProblemCase{8, 5, 2, ConeModel::kPyramid, 11},
                                         ProblemCase{12, 20, 2, ConeModel::kPyramid, 12}),
                         CaseName);

TEST(BarrierStep, PlanarPyramidAndIcecreamGiveTheSameStepDualAndDerivatives) {
  const StepProblem p = RandomStepProblem(7, 6, 1, 21);
  StepProblemTangent tangent;
  tangent.dtau = Eigen::MatrixXd::Identity(7, 7);
  tangent.dphi = Eigen::MatrixXd::Ones(6, 7);
  BarrierWorkspace icecream_workspace, pyramid_workspace;
  const BarrierResult icecream =
      SolveOrDie(p, AccurateOptions(ConeModel::kIcecream), &icecream_workspace);
  const BarrierResult pyramid =
      SolveOrDie(p, AccurateOptions(ConeModel::kPyramid), &pyramid_workspace);
  EXPECT_LT(RelativeError(pyramid.v, icecream.v), 1e-10);
  EXPECT_LT(RelativeError(pyramid.lambda, icecream.lambda), 1e-10);
  EXPECT_NEAR(icecream.objective - pyramid.objective, 2.0 * p.mu.array().log().sum(), 1e-9);
  StepDerivatives d_icecream, d_pyramid;
  ASSERT_TRUE(ComputeBarrierStepDerivatives(p, tangent, &icecream_workspace, &d_icecream));
  ASSERT_TRUE(ComputeBarrierStepDerivatives(p, tangent, &pyramid_workspace, &d_pyramid));
  EXPECT_LT(RelativeError(d_pyramid.dv, d_icecream.dv), 1e-9);
  EXPECT_LT(RelativeError(d_pyramid.dlambda, d_icecream.dlambda), 1e-9);
}

// A block (mass m) resting at φ = 0 on the ground under gravity, no tangential load. By
// symmetry v_t = 0 and, with u = v_n, the barrier is −ν log u + const (ν = 2 for the icecream
// cone and the planar pyramid, 4 for the 3D pyramid), so the step solves
// ε m u + h m g = ν / (κ u): the normal impulse f_n = ν / (κ u) = (h m g + √((h m g)² +
// 4 ν ε m / κ)) / 2 tends to the exact h m g from above as κ → ∞.
StepProblem RestingBlock(int tangent_dim) {
  const double m = 1.0, epsilon = 1e-2, g = 9.81;
  StepProblem p;
  p.tangent_dim = tangent_dim;
  p.h = 0.1;
  const int n_v = 1 + tangent_dim;  // (normal, tangents) translation of the block.
  p.Q = epsilon * m * Eigen::MatrixXd::Identity(n_v, n_v);
  p.tau = Eigen::VectorXd::Zero(n_v);
  p.tau(0) = -p.h * m * g;
  p.Jc = Eigen::MatrixXd::Identity(n_v, n_v);
  p.phi = Eigen::VectorXd::Zero(1);
  p.mu = Eigen::VectorXd::Constant(1, 0.5);
  return p;
}

TEST(BarrierStep, RestingBlockMatchesTheClosedFormAndApproachesTheWeightMonotonically) {
  const double weight_impulse = 0.1 * 1.0 * 9.81;
  const double epsilon_m = 1e-2;
  for (const int d : {1, 2}) {
    for (const ConeModel cone : {ConeModel::kIcecream, ConeModel::kPyramid}) {
      SCOPED_TRACE(Name(cone) + (d == 1 ? " planar" : " 3d"));
      const StepProblem p = RestingBlock(d);
      const double nu = cone == ConeModel::kPyramid && d == 2 ? 4.0 : 2.0;
      double previous_gap = std::numeric_limits<double>::infinity();
      for (const double kappa : {1e1, 1e2, 1e3, 1e4, 1e5, 1e6}) {
        BarrierWorkspace workspace;
        const BarrierResult result = SolveOrDie(p, AccurateOptions(cone, kappa), &workspace);
        EXPECT_GT(result.phase1_iterations, 0) << "v = 0 lies on the cone boundary";
        const double f_n = result.lambda(0) / p.mu(0);
        const double expected = 0.5 * (weight_impulse + std::sqrt(weight_impulse * weight_impulse +
                                                                  4.0 * nu * epsilon_m / kappa));
        EXPECT_NEAR(f_n, expected, 1e-10 * expected) << "kappa " << kappa;
        EXPECT_NEAR(result.v(0), nu / (kappa * expected), 1e-9 * result.v(0));
        EXPECT_NEAR(result.lambda.tail(d).norm(), 0.0, 1e-12);
        EXPECT_NEAR(result.v.tail(d).norm(), 0.0, 1e-12);
        const double gap = f_n - weight_impulse;
        EXPECT_GT(gap, 0.0);
        EXPECT_LT(gap, previous_gap) << "kappa " << kappa;
        previous_gap = gap;
      }
      EXPECT_LT(previous_gap, 1e-4 * weight_impulse) << "κ = 1e6 is close to the exact step";
    }
  }
}

TEST(BarrierStep, PenetratingContactsAreResolvedThroughPhase1) {
  for (const ConeModel cone : {ConeModel::kIcecream, ConeModel::kPyramid}) {
    StepProblem p = RandomStepProblem(8, 2, 2, 31);
    p.phi << -0.02, -0.01;
    BarrierWorkspace workspace;
    const BarrierResult result = SolveOrDie(p, AccurateOptions(cone), &workspace);
    EXPECT_GT(result.phase1_iterations, 0);
    EXPECT_TRUE(std::isfinite(ReferenceObjective(p, cone, 100.0, result.v)));
  }
}

TEST(BarrierStep, OpposingPenetrationsAreReportedInfeasibleNotCrashed) {
  // Two contacts with opposite normals, both penetrating: v_n ≥ 0.1 and −v_n ≥ 0.1.
  StepProblem p;
  p.tangent_dim = 1;
  p.h = 0.1;
  p.Q = Eigen::MatrixXd::Identity(2, 2);
  p.tau = Eigen::VectorXd::Zero(2);
  p.Jc.resize(4, 2);
  p.Jc << 1, 0, 0, 1, -1, 0, 0, 1;
  p.phi = Eigen::VectorXd::Constant(2, -0.01);
  p.mu = Eigen::VectorXd::Constant(2, 0.5);
  for (const ConeModel cone : {ConeModel::kIcecream, ConeModel::kPyramid}) {
    BarrierWorkspace workspace;
    BarrierResult result;
    SolveBarrierStep(p, AccurateOptions(cone), &workspace, &result);
    EXPECT_EQ(result.status, BarrierStatus::kInfeasibleStart) << result.Summary();
    EXPECT_TRUE(result.v.array().isNaN().all());
    EXPECT_GT(result.phase1_iterations, 0);
    StepProblemTangent tangent;
    tangent.dtau = Eigen::MatrixXd::Identity(2, 2);
    tangent.dphi = Eigen::MatrixXd::Zero(2, 2);
    StepDerivatives derivatives;
    EXPECT_FALSE(ComputeBarrierStepDerivatives(p, tangent, &workspace, &derivatives));
  }
}

TEST(BarrierStep, KappaContinuationRecoversAStalledSolve) {
  const StepProblem p = RandomStepProblem(10, 12, 2, 41);
  BarrierOptions options = AccurateOptions(ConeModel::kIcecream, 1e4);
  options.max_newton_iterations = 200;
  options.continuation = ContinuationMode::kNever;
  BarrierWorkspace workspace;
  const BarrierResult reference = SolveOrDie(p, options, &workspace);
  ASSERT_GT(reference.newton_iterations, 12) << "the direct solve must need many steps";

  options.max_newton_iterations = 12;
  BarrierResult stalled;
  SolveBarrierStep(p, options, &workspace, &stalled);
  EXPECT_EQ(stalled.status, BarrierStatus::kMaxIterations);
  EXPECT_EQ(stalled.continuation_stages, 0);

  std::vector<int> steps;
  for (const ContinuationMode mode : {ContinuationMode::kOnStall, ContinuationMode::kAlways}) {
    options.continuation = mode;
    const BarrierResult continued = SolveOrDie(p, options, &workspace);
    EXPECT_EQ(continued.continuation_stages, 15) << "κ = 1, 2, …, 2¹³, 10⁴";
    EXPECT_EQ(continued.kappa, 1e4);
    EXPECT_LT(RelativeError(continued.v, reference.v), 1e-9);
    EXPECT_LT(RelativeError(continued.lambda, reference.lambda), 1e-7);
    steps.push_back(continued.newton_iterations);
  }
  EXPECT_GE(steps[0], steps[1] + 12) << "kAlways skips the stalled direct attempt";
}

TEST(BarrierStep, AFeasibleGuessWarmStartsAndAnInfeasibleOneIsIgnored) {
  const StepProblem p = RandomStepProblem(10, 8, 2, 45);
  const BarrierOptions options = AccurateOptions(ConeModel::kIcecream);
  BarrierWorkspace workspace;
  const BarrierResult cold = SolveOrDie(p, options, &workspace);
  BarrierResult warm;
  SolveBarrierStep(p, options, &workspace, &warm, &cold.v);
  EXPECT_EQ(warm.status, BarrierStatus::kConverged);
  EXPECT_EQ(warm.newton_iterations, 0) << "the guess is already v*";
  EXPECT_EQ(warm.v, cold.v);

  StepProblem next = p;  // The next step of a rollout: slightly different τ.
  next.tau *= 1.05;
  const BarrierResult next_cold = SolveOrDie(next, options, &workspace);
  BarrierResult next_warm;
  SolveBarrierStep(next, options, &workspace, &next_warm, &cold.v);
  EXPECT_EQ(next_warm.status, BarrierStatus::kConverged);
  EXPECT_LT(next_warm.newton_iterations, next_cold.newton_iterations);
  EXPECT_LT(RelativeError(next_warm.v, next_cold.v), 1e-10);

  const Eigen::VectorXd infeasible = -1e3 * Eigen::VectorXd::Ones(10);
  ASSERT_FALSE(std::isfinite(ReferenceObjective(p, ConeModel::kIcecream, 100.0, infeasible)));
  BarrierResult ignored;
  SolveBarrierStep(p, options, &workspace, &ignored, &infeasible);
  EXPECT_EQ(ignored.newton_iterations, cold.newton_iterations);
  EXPECT_EQ(ignored.v, cold.v);

  const Eigen::VectorXd wrong_size = Eigen::VectorXd::Zero(9);
  EXPECT_THROW(SolveBarrierStep(p, options, &workspace, &ignored, &wrong_size), io::InputError);
}

TEST(BarrierStep, WithoutContactsTheStepIsTheUnconstrainedMinimizer) {
  StepProblem p = RandomStepProblem(6, 0, 2, 51);
  BarrierWorkspace workspace;
  const BarrierResult result = SolveOrDie(p, AccurateOptions(ConeModel::kIcecream), &workspace);
  EXPECT_LT(RelativeError(result.v, p.Q.llt().solve(p.tau)), 1e-14);
  EXPECT_EQ(result.newton_iterations, 0);
  EXPECT_EQ(result.lambda.size(), 0);
}

TEST(BarrierStep, DerivativesNeedAConvergedSolveOnTheWorkspace) {
  const StepProblem p = RandomStepProblem(4, 2, 1, 61);
  StepProblemTangent tangent;
  tangent.dtau = Eigen::MatrixXd::Identity(4, 4);
  tangent.dphi = Eigen::MatrixXd::Zero(2, 4);
  BarrierWorkspace workspace;
  StepDerivatives derivatives;
  EXPECT_FALSE(ComputeBarrierStepDerivatives(p, tangent, &workspace, &derivatives));
  SolveOrDie(p, AccurateOptions(ConeModel::kPyramid), &workspace);
  EXPECT_TRUE(ComputeBarrierStepDerivatives(p, tangent, &workspace, &derivatives));
  // A solve that throws on bad input leaves no converged solve behind.
  StepProblem bad = p;
  bad.h = 0.0;
  BarrierResult ignored;
  EXPECT_THROW(SolveBarrierStep(bad, AccurateOptions(ConeModel::kPyramid), &workspace, &ignored),
               io::InputError);
  EXPECT_FALSE(ComputeBarrierStepDerivatives(p, tangent, &workspace, &derivatives));
  SolveOrDie(p, AccurateOptions(ConeModel::kPyramid), &workspace);
  tangent.dphi.resize(3, 4);
  EXPECT_THROW(ComputeBarrierStepDerivatives(p, tangent, &workspace, &derivatives), io::InputError);
}

// Runs `mutate` on a valid problem/options pair and expects an InputError naming `field`.
template <typename Mutate>
void ExpectInputError(const std::string& field, Mutate mutate) {
  StepProblem p = RandomStepProblem(4, 2, 2, 71);
  BarrierOptions options;
  mutate(&p, &options);
  BarrierWorkspace workspace;
  BarrierResult result;
  try {
    SolveBarrierStep(p, options, &workspace, &result);
    ADD_FAILURE() << "expected InputError for " << field;
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(BarrierStep, BadInputIsAnInputErrorNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ExpectInputError("tau", [&](StepProblem* p, BarrierOptions*) { p->tau(1) = nan; });
  ExpectInputError("phi", [&](StepProblem* p, BarrierOptions*) {
    p->phi(0) = std::numeric_limits<double>::infinity();
  });
  ExpectInputError("Jc", [&](StepProblem* p, BarrierOptions*) { p->Jc(2, 1) = nan; });
  ExpectInputError("Jc", [](StepProblem* p, BarrierOptions*) { p->Jc.conservativeResize(5, 4); });
  ExpectInputError("Q", [](StepProblem* p, BarrierOptions*) { p->Q(0, 1) += 1.0; });
  ExpectInputError("Q", [](StepProblem* p, BarrierOptions*) { p->Q = -p->Q; });
  ExpectInputError("mu", [](StepProblem* p, BarrierOptions*) { p->mu(1) = 0.0; });
  ExpectInputError("h", [](StepProblem* p, BarrierOptions*) { p->h = 0.0; });
  ExpectInputError("tangent_dim", [](StepProblem* p, BarrierOptions*) { p->tangent_dim = 3; });
  ExpectInputError("kappa", [](StepProblem*, BarrierOptions* o) { o->kappa = 0.0; });
  ExpectInputError("kappa", [](StepProblem*, BarrierOptions* o) { o->kappa = -5.0; });
  ExpectInputError("kappa", [&](StepProblem*, BarrierOptions* o) { o->kappa = nan; });
  ExpectInputError("armijo_fraction",
                   [](StepProblem*, BarrierOptions* o) { o->armijo_fraction = 0.5; });
}

// With BarrierOptions::check_entries off, sizes and μ are still checked, a non-finite entry of τ, φ
// or Jc ends the solve with a failure status (no exception, no converged step), and one of Q the
// positive-definiteness check's InputError.
TEST(BarrierStep, UncheckedNonFiniteEntriesEndInAFailureStatus) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::function<void(StepProblem*)>> mutations = {
      [&](StepProblem* p) { p->tau(1) = nan; }, [&](StepProblem* p) { p->phi(0) = nan; },
      [&](StepProblem* p) { p->Jc(2, 1) = nan; }};
  BarrierOptions options;
  options.check_entries = false;
  for (size_t k = 0; k < mutations.size(); ++k) {
    StepProblem p = RandomStepProblem(4, 2, 2, 71);
    mutations[k](&p);
    BarrierWorkspace workspace;
    BarrierResult result;
    ASSERT_NO_THROW(SolveBarrierStep(p, options, &workspace, &result)) << "mutation " << k;
    EXPECT_NE(result.status, BarrierStatus::kConverged) << "mutation " << k;
  }
  StepProblem p = RandomStepProblem(4, 2, 2, 71);
  BarrierWorkspace workspace;
  BarrierResult result;
  p.Q(1, 1) = nan;
  EXPECT_THROW(SolveBarrierStep(p, options, &workspace, &result), io::InputError);
  p = RandomStepProblem(4, 2, 2, 71);
  p.mu(0) = nan;
  EXPECT_THROW(SolveBarrierStep(p, options, &workspace, &result), io::InputError);
  p = RandomStepProblem(4, 2, 2, 71);
  p.Jc.conservativeResize(5, 4);
  EXPECT_THROW(SolveBarrierStep(p, options, &workspace, &result), io::InputError);
}

// The exact step's conic options apply to every solve, also when the structure is unchanged and
// the solver keeps its symbolic analysis: a cap of 2 interior-point iterations stops the solve
// there, as it does on a new solver, and the default cap solves again.
TEST(ExactStep, NewConicOptionsApplyToAProblemOfTheSameStructure) {
  const StepProblem p = RandomStepProblem(10, 6, 2, 3);
  ExactStepOptions solving, capped;
  capped.conic.max_iterations = 2;
  ExactStepSolver fresh;
  EXPECT_EQ(fresh.Solve(p, capped).status, opt::SolveStatus::kMaxIterations);
  ExactStepSolver solver;
  const ExactStepResult first = solver.Solve(p, solving);
  ASSERT_EQ(first.status, opt::SolveStatus::kSolved);
  ASSERT_GT(first.iterations, 2);
  const ExactStepResult& stopped = solver.Solve(p, capped);
  EXPECT_EQ(stopped.status, opt::SolveStatus::kMaxIterations);
  EXPECT_EQ(stopped.iterations, 2);
  const ExactStepResult& again = solver.Solve(p, solving);
  EXPECT_EQ(again.status, opt::SolveStatus::kSolved);
  EXPECT_EQ(again.v, first.v);
}

// ExactStepSolver::Differentiate checks the tangent's sizes as the barrier step's derivatives do.
TEST(ExactStep, DerivativesOfAMisshapenTangentAreInputErrors) {
  const StepProblem p = RandomStepProblem(4, 2, 1, 61);
  ExactStepSolver solver;
  ASSERT_EQ(solver.Solve(p, ExactStepOptions()).status, opt::SolveStatus::kSolved);
  StepProblemTangent tangent;
  tangent.dtau = Eigen::MatrixXd::Identity(4, 4);
  tangent.dphi = Eigen::MatrixXd::Zero(2, 4);
  StepDerivatives derivatives;
  EXPECT_TRUE(solver.Differentiate(p, tangent, &derivatives));
  tangent.dphi.resize(1, 4);
  EXPECT_THROW(solver.Differentiate(p, tangent, &derivatives), io::InputError);
  tangent.dphi = Eigen::MatrixXd::Zero(2, 3);
  EXPECT_THROW(solver.Differentiate(p, tangent, &derivatives), io::InputError);
  tangent.dphi = Eigen::MatrixXd::Zero(2, 4);
  tangent.dJc.assign(3, Eigen::MatrixXd::Zero(p.Jc.rows(), p.Jc.cols()));
  EXPECT_THROW(solver.Differentiate(p, tangent, &derivatives), io::InputError);
  tangent.dJc.assign(4, Eigen::MatrixXd::Zero(p.Jc.rows() + 1, p.Jc.cols()));
  EXPECT_THROW(solver.Differentiate(p, tangent, &derivatives), io::InputError);
}

TEST(StepProblem, ConeFormsFollowTheDesignFormulas) {
  StepProblem p;
  p.tangent_dim = 2;
  p.h = 0.5;
  p.Q = Eigen::MatrixXd::Identity(2, 2);
  p.tau = Eigen::VectorXd::Zero(2);
  p.Jc.resize(3, 2);
  p.Jc << 1, 2,  //
      3, 4,      //
      5, 6;
  p.phi = Eigen::VectorXd::Constant(1, 0.1);
  p.mu = Eigen::VectorXd::Constant(1, 0.25);
  Eigen::MatrixXd J, G;
  Eigen::VectorXd e, g;
  BuildIcecreamCones(p, &J, &e);
  Eigen::MatrixXd expected_J(3, 2);
  expected_J << 4, 8, 3, 4, 5, 6;
  EXPECT_TRUE(J.isApprox(expected_J));
  EXPECT_TRUE(e.isApprox(Eigen::Vector3d(0.8, 0, 0)));
  BuildPyramidRows(p, &G, &g);
  Eigen::MatrixXd expected_G(4, 2);
  expected_G << -(1 + 0.75), -(2 + 1.0),  // n + μ t1
      -(1 - 0.75), -(2 - 1.0),            // n − μ t1
      -(1 + 1.25), -(2 + 1.5),            // n + μ t2
      -(1 - 1.25), -(2 - 1.5);            // n − μ t2
  EXPECT_TRUE(G.isApprox(expected_G)) << G;
  EXPECT_TRUE(g.isApprox(Eigen::Vector4d::Constant(0.2)));
}

}  // namespace
}  // namespace contactplan::sim
