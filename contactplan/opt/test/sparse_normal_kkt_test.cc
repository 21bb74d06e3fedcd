// SparseNormalKkt (kkt.h): the sparse reduced matrix solves the regularized full system (compared
// with a pivoted LU of the full matrix) on every cone kind, kAuto picks it when the cones touch
// few columns and the full matrix when a cone row is dense, and the solver's answers on it agree
// with the full sparse matrix's.
#include <SuiteSparse_config.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cstdlib>
#include <random>
#include <vector>

#include "contactplan/opt/cones.h"
#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/kkt.h"
#include "contactplan/opt/test/conic_solver_test_util.h"
#include "contactplan/opt/test/kkt_test_util.h"
#include "contactplan/testing/counting_allocator.h"

namespace contactplan::opt {
namespace {

using testing::DenseH;
using testing::Gaussian;
using testing::ScaleAtRandomInteriorPoint;

// A random m × n matrix in which each cone block (and each zero or nonnegative row) touches only
// `cols_per_block` random columns.
Eigen::MatrixXd BlockSparse(const ConeSet& cones, int n, int cols_per_block, std::mt19937* gen) {
  const int m = cones.rows();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, n);
  std::vector<int> order(n);
  for (int j = 0; j < n; ++j) order[j] = j;
  const auto fill = [&](int first, int rows) {
    std::shuffle(order.begin(), order.end(), *gen);
    const Eigen::MatrixXd values = Gaussian(rows, cols_per_block, gen);
    for (int c = 0; c < cols_per_block; ++c) A.block(first, order[c], rows, 1) = values.col(c);
  };
  for (int i = 0; i < cones.zero_rows() + cones.nonnegative_rows(); ++i) fill(i, 1);
  for (const auto* blocks : {&cones.second_order_blocks(), &cones.psd_blocks()}) {
    for (const ConeSet::Block& b : *blocks) fill(b.offset, b.dim);
  }
  return A;
}

TEST(SparseNormalKkt, SolvesTheRegularizedFullSystemOnEveryConeKind) {
  // The reduced matrix carries δ on the x block and −δ on the zero-cone rows, none on the rows it
  // eliminates: it solves K = [P + δI, Aᵀ; A, −diag(δI, H_I)]. δ = 1e-3 rather than the solver's
  // 1e-8: AMD may eliminate a zero-cone row (pivot −δ) before the columns it couples, and the
  // rounding of that quasi-definite factorization grows like ‖A_0‖²/δ (the solver refines it
  // away); here it stays at the level of rounding.
  KktRegularization reg;
  reg.static_delta = 1e-3;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    std::mt19937 gen(seed);
    const int n = 30;
    ConeSet cones;
    cones.Init(3, 5, {3, 4, 5}, {3, 2});
    const int m = cones.rows(), m0 = cones.zero_rows();
    const Eigen::MatrixXd B = Gaussian(n, n, &gen);
    const Eigen::MatrixXd P = 0.1 * (B * B.transpose() / n + Eigen::MatrixXd::Identity(n, n));
    const Eigen::MatrixXd A = BlockSparse(cones, n, 6, &gen);
    ScaleAtRandomInteriorPoint(&cones, &gen);

    const Eigen::SparseMatrix<double> P_upper = testing::SparseUpper(P),
                                      A_sparse = testing::Sparse(A);
    SparseNormalKkt kkt;
    kkt.Analyze(P_upper, A_sparse, cones);
    ASSERT_TRUE(kkt.Factor(P_upper, A_sparse, P, A, cones, reg));
    const Eigen::VectorXd r_x = Gaussian(n, 1, &gen), r_z = Gaussian(m, 1, &gen);
    Eigen::VectorXd dx(n), dz(m);
    kkt.Solve(cones, r_x, r_z, &dx, &dz);

    Eigen::MatrixXd H = DenseH(cones);
    H.topLeftCorner(m0, m0).diagonal().setConstant(reg.static_delta);
    Eigen::MatrixXd K(n + m, n + m);
    K << P + reg.static_delta * Eigen::MatrixXd::Identity(n, n), A.transpose(), A, -H;
    Eigen::VectorXd rhs(n + m), ours(n + m);
    rhs << r_x, r_z;
    ours << dx, dz;
    const Eigen::VectorXd reference = K.fullPivLu().solve(rhs);
    EXPECT_LE((ours - reference).lpNorm<Eigen::Infinity>(),
              1e-11 * reference.lpNorm<Eigen::Infinity>())
        << "seed " << seed;
  }
}

// A trajectory-optimization-shaped problem (the shape of plan/local's subproblems): T knots of
// inputs u_t ∈ R^nu and states q_t ∈ R^nq, dynamics q_{t+1} = A_t q_t + B_t u_t (zero cone), box
// limits on u (nonnegative), ‖u_t‖ ≤ ε (second order) and two cones on each knot's inputs; the
// cost Σ ‖q_t − r_t‖² + ‖u_t − u_{t−1}‖². `dense_row` adds one nonnegative row on every input.
ConicProblem Trajopt(unsigned seed, bool dense_row) {
  constexpr int T = 12, nu = 8, nq = 10;
  const int n = T * (nu + nq);
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> uniform(0.1, 1.0);
  const auto u = [](int t) { return t * nu; };
  const auto q = [&](int t) { return T * nu + (t - 1) * nq; };  // t = 1 … T.
  std::vector<Eigen::Triplet<double>> a, p;
  std::vector<double> b;
  int row = 0;
  for (int t = 0; t < T; ++t) {
    const Eigen::MatrixXd At = 0.3 * Gaussian(nq, nq, &gen), Bt = Gaussian(nq, nu, &gen);
    for (int i = 0; i < nq; ++i) {
      a.emplace_back(row + i, q(t + 1) + i, 1.0);
      for (int j = 0; j < nu; ++j) a.emplace_back(row + i, u(t) + j, -Bt(i, j));
      if (t > 0) {
        for (int j = 0; j < nq; ++j) a.emplace_back(row + i, q(t) + j, -At(i, j));
      }
      b.push_back(0.0);
    }
    row += nq;
  }
  const int zero = row;
  for (int j = 0; j < T * nu; ++j) {
    for (double sign : {1.0, -1.0}) {
      a.emplace_back(row++, j, sign);
      b.push_back(uniform(gen));
    }
  }
  if (dense_row) {
    for (int j = 0; j < T * nu; ++j) a.emplace_back(row, j, 1.0);
    b.push_back(T * nu);
    ++row;
  }
  const int nonnegative = row - zero;
  std::vector<int> second_order;
  for (int t = 0; t < T; ++t) {
    b.push_back(0.5);
    for (int j = 0; j < nu; ++j) a.emplace_back(row + 1 + j, u(t) + j, -1.0);
    b.insert(b.end(), nu, 0.0);
    second_order.push_back(1 + nu);
    row += 1 + nu;
    for (int c = 0; c < 2; ++c) {
      const Eigen::MatrixXd G = Gaussian(3, nu, &gen);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < nu; ++j) a.emplace_back(row + i, u(t) + j, -0.1 * G(i, j));
      }
      b.insert(b.end(), {1.0, 0.2 * uniform(gen), 0.2 * uniform(gen)});
      second_order.push_back(3);
      row += 3;
    }
  }
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  for (int t = 1; t <= T; ++t) {
    for (int i = 0; i < nq; ++i) p.emplace_back(q(t) + i, q(t) + i, 2.0);
    c.segment(q(t), nq) = -2.0 * Gaussian(nq, 1, &gen);
  }
  for (int t = 0; t < T; ++t) {
    for (int j = 0; j < nu; ++j) {
      p.emplace_back(u(t) + j, u(t) + j, t + 1 < T ? 4.0 : 2.0);
      if (t + 1 < T) p.emplace_back(u(t) + j, u(t + 1) + j, -2.0);
    }
  }
  ConicProblem pr;
  pr.P.resize(n, n);
  pr.P.setFromTriplets(p.begin(), p.end());
  pr.A.resize(row, n);
  pr.A.setFromTriplets(a.begin(), a.end());
  pr.b = Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size()));
  pr.c = c;
  pr.cones.zero = zero;
  pr.cones.nonnegative = nonnegative;
  pr.cones.second_order = second_order;
  return pr;
}

TEST(SparseNormalKkt, AutoPicksItWhenConesTouchFewColumnsAndAgreesWithTheFullMatrix) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const ConicProblem pr = Trajopt(seed, false);
    ASSERT_GT(pr.c.size() + pr.b.size(), SolverOptions().dense_max_dimension);
    ConicSolver automatic, full;
    automatic.Setup(pr, SolverOptions());
    full.Setup(pr, testing::WithKkt(KktMethod::kSparse));
    EXPECT_EQ(automatic.kkt_method(), KktMethod::kSparseNormal);
    const SolveResult& ra = automatic.Solve();
    const SolveResult& rf = full.Solve();
    testing::ExpectOptimal(pr, ra, 1e-7);
    testing::ExpectOptimal(pr, rf, 1e-7);
    EXPECT_NEAR(ra.primal_objective, rf.primal_objective,
                1e-7 * (1.0 + std::abs(rf.primal_objective)))
        << "seed " << seed;
    EXPECT_LE((ra.x - rf.x).lpNorm<Eigen::Infinity>(), 1e-5) << "seed " << seed;
  }
}

TEST(SparseNormalKkt, AutoKeepsTheFullMatrixWhenAConeRowIsDense) {
  // One nonnegative row on all T·nu inputs makes the reduced matrix's input block dense.
  const ConicProblem pr = Trajopt(1, true);
  ConicSolver automatic;
  automatic.Setup(pr, SolverOptions());
  EXPECT_EQ(automatic.kkt_method(), KktMethod::kSparse);
  EXPECT_EQ(automatic.Solve().status, SolveStatus::kSolved) << automatic.result().summary();
}

// CHOLMOD allocates and frees a few work blocks in every factorization and solve (through
// SuiteSparse_config's allocation functions): counted here, so that everything else must be 0.
std::atomic<long> cholmod_allocations{0};
void* CountedMalloc(size_t size) {
  ++cholmod_allocations;
  return std::malloc(size);
}
void* CountedCalloc(size_t count, size_t size) {
  ++cholmod_allocations;
  return std::calloc(count, size);
}
void* CountedRealloc(void* p, size_t size) {
  ++cholmod_allocations;
  return std::realloc(p, size);
}

TEST(SparseNormalKkt, AllocatesNothingBesidesCholmodsWorkOnceSetUp) {
  const ConicProblem pr = Trajopt(2, false);
  ConicProblem next = pr;
  next.c *= 1.1;
  ConicSolver solver;
  solver.Setup(pr, testing::WithKkt(KktMethod::kSparseNormal));
  const SolveResult first = solver.Solve();
  ASSERT_EQ(first.status, SolveStatus::kSolved);
  const SuiteSparse_config_struct saved = SuiteSparse_config;
  SuiteSparse_config.malloc_func = CountedMalloc;
  SuiteSparse_config.calloc_func = CountedCalloc;
  SuiteSparse_config.realloc_func = CountedRealloc;
  cholmod_allocations = 0;
  SolveStatus status = SolveStatus::kNumericalError;
  const long allocations = contactplan::testing::CountAllocations([&] {
    solver.Solve();
    solver.UpdateData(next);
    solver.Solve(first.x, first.s, first.y);
    status = solver.result().status;
  });
  SuiteSparse_config = saved;
  EXPECT_EQ(status, SolveStatus::kSolved);
  // Under sanitizers only operator new is counted, and CHOLMOD allocates with malloc.
  EXPECT_EQ(allocations, contactplan::testing::CountsMalloc() ? cholmod_allocations.load() : 0);
}

}  // namespace
}  // namespace contactplan::opt
