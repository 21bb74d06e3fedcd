// The normal-equations KKT path (KktMethod::kNormalEquations) on SDPs: agreement with the dense
// path on a random strictly feasible problem with every cone type, on a Lovász-theta problem whose
// Schur complement mixes both of NormalKkt's assembly formulas (a dense column, svec(I), and many
// one-entry columns), the kAuto rule, and the time limit.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/test/conic_solver_test_util.h"

namespace contactplan::opt {
namespace {

using testing::ExpectOptimal;
using testing::Sparse;
using testing::WithKkt;

// A point in the interior of `cones` (zero-cone rows 0).
Eigen::VectorXd Interior(const ConeSpec& cones, std::mt19937* rng) {
  std::normal_distribution<double> normal;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(cones.rows());
  int row = cones.zero;
  for (int i = 0; i < cones.nonnegative; ++i) v[row++] = 0.5 + std::abs(normal(*rng));
  for (int k : cones.second_order) {
    double norm = 0.0;
    for (int i = 1; i < k; ++i) {
      v[row + i] = normal(*rng);
      norm += v[row + i] * v[row + i];
    }
    v[row] = std::sqrt(norm) + 0.5;
    row += k;
  }
  for (int p : cones.psd) {
    const Eigen::MatrixXd M = Eigen::MatrixXd::NullaryExpr(p, p, [&]() { return normal(*rng); });
    const Eigen::MatrixXd X = M * M.transpose() + 0.5 * Eigen::MatrixXd::Identity(p, p);
    for (int j = 0; j < p; ++j) {
      for (int i = j; i < p; ++i) v[row++] = i == j ? X(i, j) : std::sqrt(2.0) * X(i, j);
    }
  }
  return v;
}

// b = A x₀ + s₀, c = −Aᵀ y₀ with s₀, y₀ ∈ int K: (P) and (D) strictly feasible.
ConicProblem RandomSdp(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  ConicProblem pr;
  pr.cones.zero = 1;
  pr.cones.nonnegative = 3;
  pr.cones.second_order = {3};
  pr.cones.psd = {6, 4};
  const int m = pr.cones.rows(), n = 8;
  const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(m, n, [&]() { return normal(rng); });
  const Eigen::VectorXd x0 = Eigen::VectorXd::NullaryExpr(n, [&]() { return normal(rng); });
  pr.A = Sparse(A);
  pr.b = A * x0 + Interior(pr.cones, &rng);
  pr.c = -A.transpose() * Interior(pr.cones, &rng);
  return pr;
}

// Lovász theta of a random graph on p vertices in SDPA form: minimize x₀ subject to
// x₀ I + Σ_e x_e E_e − J ⪰ 0 (E_e = e_i e_jᵀ + e_j e_iᵀ for the edges e = (i, j)).
ConicProblem Theta(int p, double density, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform;
  std::vector<std::pair<int, int>> edges;
  for (int j = 0; j < p; ++j) {
    for (int i = j + 1; i < p; ++i) {
      if (uniform(rng) < density) edges.emplace_back(i, j);
    }
  }
  const int n = 1 + static_cast<int>(edges.size()), m = p * (p + 1) / 2;
  const auto svec_row = [p](int i, int j) { return j * p - j * (j - 1) / 2 + (i - j); };
  std::vector<Eigen::Triplet<double>> trips;
  for (int i = 0; i < p; ++i) trips.emplace_back(svec_row(i, i), 0, -1.0);
  for (size_t e = 0; e < edges.size(); ++e) {
    trips.emplace_back(svec_row(edges[e].first, edges[e].second), 1 + static_cast<int>(e),
                       -std::sqrt(2.0));
  }
  ConicProblem pr;
  pr.A.resize(m, n);
  pr.A.setFromTriplets(trips.begin(), trips.end());
  pr.b.resize(m);
  for (int j = 0; j < p; ++j) {
    for (int i = j; i < p; ++i) pr.b[svec_row(i, j)] = i == j ? -1.0 : -std::sqrt(2.0);
  }
  pr.c = Eigen::VectorXd::Zero(n);
  pr.c[0] = 1.0;
  pr.cones.psd = {p};
  return pr;
}

TEST(ConicSolverNormalEquations, AgreesWithTheDensePathOnRandomSdps) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const ConicProblem pr = RandomSdp(seed);
    const SolveResult dense = Solve(pr, WithKkt(KktMethod::kDense));
    const SolveResult normal = Solve(pr, WithKkt(KktMethod::kNormalEquations));
    ExpectOptimal(pr, dense, 1e-7);
    ExpectOptimal(pr, normal, 1e-7);
    EXPECT_NEAR(dense.primal_objective, normal.primal_objective,
                1e-7 * (1.0 + std::abs(dense.primal_objective)))
        << "seed " << seed;
    EXPECT_LE((dense.x - normal.x).lpNorm<Eigen::Infinity>(), 1e-5) << "seed " << seed;
  }
}

TEST(ConicSolverNormalEquations, ThetaMatchesTheDensePath) {
  const ConicProblem pr = Theta(14, 0.3, 5);
  const SolveResult dense = Solve(pr, WithKkt(KktMethod::kDense));
  const SolveResult normal = Solve(pr, WithKkt(KktMethod::kNormalEquations));
  ExpectOptimal(pr, dense, 1e-7);
  ExpectOptimal(pr, normal, 1e-7);
  EXPECT_NEAR(dense.primal_objective, normal.primal_objective, 1e-7 * dense.primal_objective);
  EXPECT_GE(normal.primal_objective, 1.0 - 1e-7);  // θ ≥ α(G) ≥ 1 and ≤ p.
  EXPECT_LE(normal.primal_objective, 14.0 + 1e-7);
}

TEST(ConicSolverNormalEquations, AutoPicksItForPsdDominatedProblemsWithoutP) {
  ConicSolver sdp, lp;
  sdp.Setup(Theta(8, 0.3, 1), SolverOptions());
  EXPECT_EQ(sdp.kkt_method(), KktMethod::kNormalEquations);
  EXPECT_FALSE(sdp.uses_dense_kkt());
  lp.Setup(testing::InfeasibleLp(), SolverOptions());
  EXPECT_EQ(lp.kkt_method(), KktMethod::kDense);
}

TEST(ConicSolverNormalEquations, TimeLimitIsReported) {
  SolverOptions o;
  o.time_limit_s = 0.0;
  const SolveResult r = Solve(Theta(30, 0.2, 2), o);
  EXPECT_EQ(r.status, SolveStatus::kTimeLimit);
  EXPECT_EQ(r.iterations, 0);
}

}  // namespace
}  // namespace contactplan::opt
