// SparseNormalKkt (kkt.h): the sparse reduced matrix solves the regularized full system (compared
// with a pivoted LU of the full matrix) on every cone kind, kAuto picks it when the cones touch
// few columns and the full matrix when a cone row is dense, and the solver's answers on it agree
// with the full sparse matrix's (and the dense path's, with a PSD cone beside the others); the
// entry counts behind that choice against counts on dense boolean patterns. Its allocations:
// conic_solver_alloc_test.cc.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <string>
#include <vector>

#include "contactplan/opt/cones.h"
#include "contactplan/opt/conic_solver.h"
#include "contactplan/opt/kkt.h"
#include "contactplan/opt/test/conic_solver_test_util.h"
#include "contactplan/opt/test/kkt_test_util.h"
#include "contactplan/opt/test/trajopt_problem.h"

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

// A trajectory-optimization-shaped problem above the dense threshold: 6 knots, 8 joints, 10
// configurations, 2 motion-set cones per knot.
ConicProblem Trajopt(unsigned seed) { return testing::RandomTrajoptProblem(6, 8, 10, 2, seed); }

// `pr` with one more nonnegative row, Σ_j x_j ≤ n, on every variable: a cone row on all columns.
ConicProblem WithDenseRow(const ConicProblem& pr) {
  const int n = static_cast<int>(pr.c.size());
  const int row = pr.cones.zero + pr.cones.nonnegative;  // The new row's index.
  std::vector<Eigen::Triplet<double>> a;
  for (int j = 0; j < pr.A.outerSize(); ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(pr.A, j); it; ++it) {
      const int i = static_cast<int>(it.row());
      a.emplace_back(i < row ? i : i + 1, j, it.value());
    }
  }
  for (int j = 0; j < n; ++j) a.emplace_back(row, j, 1.0);
  ConicProblem out = pr;
  out.A.resize(pr.A.rows() + 1, n);
  out.A.setFromTriplets(a.begin(), a.end());
  out.b.resize(pr.b.size() + 1);
  out.b << pr.b.head(row), n, pr.b.tail(pr.b.size() - row);
  ++out.cones.nonnegative;
  return out;
}

// kAuto takes the reduced sparse matrix for `pr`, and its solution agrees with `reference`'s.
void ExpectAutoPicksItAndAgreesWith(const ConicProblem& pr, KktMethod reference,
                                    const std::string& label) {
  ASSERT_GT(pr.c.size() + pr.b.size(), SolverOptions().dense_max_dimension) << label;
  ConicSolver automatic, other;
  automatic.Setup(pr, SolverOptions());
  other.Setup(pr, testing::WithKkt(reference));
  EXPECT_EQ(automatic.kkt_method(), KktMethod::kSparseNormal) << label;
  const SolveResult& ra = automatic.Solve();
  const SolveResult& ro = other.Solve();
  testing::ExpectOptimal(pr, ra, 1e-7);
  testing::ExpectOptimal(pr, ro, 1e-7);
  EXPECT_NEAR(ra.primal_objective, ro.primal_objective,
              1e-7 * (1.0 + std::abs(ro.primal_objective)))
      << label;
  EXPECT_LE((ra.x - ro.x).lpNorm<Eigen::Infinity>(), 1e-5) << label;
}

TEST(SparseNormalKkt, AutoPicksItWhenConesTouchFewColumnsAndAgreesWithTheFullMatrix) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    ExpectAutoPicksItAndAgreesWith(Trajopt(seed), KktMethod::kSparse,
                                   "seed " + std::to_string(seed));
  }
}

TEST(SparseNormalKkt, AutoKeepsTheFullMatrixWhenAConeRowIsDense) {
  // One nonnegative row on every variable makes the reduced matrix dense.
  const ConicProblem pr = WithDenseRow(Trajopt(1));
  ConicSolver automatic;
  automatic.Setup(pr, SolverOptions());
  EXPECT_EQ(automatic.kkt_method(), KktMethod::kSparse);
  EXPECT_EQ(automatic.Solve().status, SolveStatus::kSolved) << automatic.result().summary();
}

// The upper-triangle entries of the full and of the reduced matrix, counted on dense boolean
// patterns: P's stored entries, every diagonal, A (full) or each cone's columns × columns and A_0
// (reduced), the cones' H blocks (full).
struct Counts {
  int64_t full = 0, reduced = 0;
};
Counts CountOnDensePatterns(const Eigen::SparseMatrix<double>& P,
                            const Eigen::SparseMatrix<double>& A, const ConeSet& cones) {
  const int n = static_cast<int>(A.cols()), m = static_cast<int>(A.rows());
  const int m0 = cones.zero_rows();
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> full(n + m, n + m), reduced(n + m0, n + m0);
  full.setConstant(false);
  reduced.setConstant(false);
  for (int j = 0; j < n; ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(P, j); it; ++it) {
      full(it.row(), j) = reduced(it.row(), j) = true;
    }
  }
  full.diagonal().setConstant(true);
  reduced.diagonal().setConstant(true);
  std::vector<std::vector<int>> cols_of_row(m);
  for (int j = 0; j < n; ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, j); it; ++it) {
      const int i = static_cast<int>(it.row());
      full(j, n + i) = true;
      if (i < m0) reduced(j, n + i) = true;
      cols_of_row[i].push_back(j);
    }
  }
  const auto clique = [&](int first, int rows) {
    for (int r1 = first; r1 < first + rows; ++r1) {
      for (int r2 = first; r2 < first + rows; ++r2) {
        if (r1 <= r2) full(n + r1, n + r2) = true;
        for (int a : cols_of_row[r1]) {
          for (int b : cols_of_row[r2]) reduced(std::min(a, b), std::max(a, b)) = true;
        }
      }
    }
  };
  for (int i = m0; i < m0 + cones.nonnegative_rows(); ++i) clique(i, 1);
  for (const auto* blocks : {&cones.second_order_blocks(), &cones.psd_blocks()}) {
    for (const ConeSet::Block& b : *blocks) clique(b.offset, b.dim);
  }
  return {full.count(), reduced.count()};
}

TEST(SparseNormalKkt, CountsMatchTheMatricesPatterns) {
  std::mt19937 gen(7);
  ConeSet mixed;
  mixed.Init(3, 5, {3, 4, 5}, {3, 2});
  const Eigen::MatrixXd B = Gaussian(30, 30, &gen);
  Eigen::MatrixXd P = B * B.transpose();
  P.diagonal().head(10).setZero();  // Some columns without a diagonal entry in P.
  const Eigen::MatrixXd A = BlockSparse(mixed, 30, 6, &gen);
  const ConicProblem trajopt = Trajopt(1), dense_row = WithDenseRow(trajopt);
  struct Case {
    const char* name;
    Eigen::SparseMatrix<double> P, A;
    ConeSet cones;
  };
  const auto cones_of = [](const ConicProblem& pr) {
    ConeSet cones;
    cones.Init(pr.cones.zero, pr.cones.nonnegative, pr.cones.second_order, pr.cones.psd);
    return cones;
  };
  std::vector<Case> cases = {
      {"mixed cones", testing::SparseUpper(P), testing::Sparse(A), mixed},
      {"mixed cones, empty P", Eigen::SparseMatrix<double>(30, 30), testing::Sparse(A), mixed},
      {"trajopt", trajopt.P, trajopt.A, cones_of(trajopt)},
      {"trajopt with a dense row", dense_row.P, dense_row.A, cones_of(dense_row)}};
  for (Case& c : cases) {
    c.P.makeCompressed();
    c.A.makeCompressed();
    const Counts counts = CountOnDensePatterns(c.P, c.A, c.cones);
    EXPECT_EQ(FullKktNonzeros(c.P, c.A, c.cones), counts.full) << c.name;
    ReducedPattern pattern;
    pattern.BuildCliques(c.A, c.cones);
    EXPECT_GE(pattern.Contributions(c.P, c.A, c.cones), counts.reduced) << c.name;
    pattern.BuildEntries(c.P, c.A, c.cones);
    EXPECT_EQ(static_cast<int64_t>(pattern.row_idx.size()), counts.reduced) << c.name;
    ReducedPattern decided;
    EXPECT_EQ(ReducedKktIsSmaller(c.P, c.A, c.cones, &decided), counts.reduced <= counts.full)
        << c.name;
  }
  ReducedPattern decided;
  EXPECT_TRUE(ReducedKktIsSmaller(cases[2].P, cases[2].A, cases[2].cones, &decided));
  EXPECT_FALSE(ReducedKktIsSmaller(cases[3].P, cases[3].A, cases[3].cones, &decided));
}

TEST(SparseNormalKkt, AutoPicksItWithAPsdConeBesideTheOthersAndAgreesWithTheDensePath) {
  // The trajopt problem with P ≠ 0 and one S₊³ cone on 4 inputs, svec(I) − A_k x ∈ S₊ (x = 0
  // feasible): too few PSD rows for the normal equations, so kAuto compares the sparse matrices.
  ConicProblem pr = Trajopt(3);
  const int n = static_cast<int>(pr.c.size()), m = static_cast<int>(pr.b.size());
  std::mt19937 gen(11);
  std::vector<Eigen::Triplet<double>> a;
  for (int j = 0; j < n; ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(pr.A, j); it; ++it) {
      a.emplace_back(static_cast<int>(it.row()), j, it.value());
    }
  }
  const Eigen::MatrixXd Ak = 0.3 * Gaussian(6, 4, &gen);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 4; ++c) a.emplace_back(m + r, 3 * c, Ak(r, c));
  }
  pr.A.resize(m + 6, n);
  pr.A.setFromTriplets(a.begin(), a.end());
  pr.b.conservativeResize(m + 6);
  pr.b.tail(6) << 1.0, 0.0, 0.0, 1.0, 0.0, 1.0;  // svec(I₃), by columns of the lower triangle.
  pr.cones.psd = {3};
  ExpectAutoPicksItAndAgreesWith(pr, KktMethod::kDense, "with S₊³");
}

}  // namespace
}  // namespace contactplan::opt
