// DenseKkt (kkt.h) without zero-cone rows factors P + GᵀG without static regularization when it is
// numerically positive definite, so that one solve (no refinement) already solves the full
// quasi-definite system [P Aᵀ; A −H] (compared with a pivoted LU of the full matrix); a singular
// reduced matrix falls back to the regularized factorization.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "contactplan/opt/cones.h"
#include "contactplan/opt/kkt.h"
#include "contactplan/opt/test/conic_solver_test_util.h"
#include "contactplan/opt/test/kkt_test_util.h"

namespace contactplan::opt {
namespace {

using testing::DenseH;
using testing::Gaussian;
using testing::ScaleAtRandomInteriorPoint;

// Analyze and Factor with the default regularization; false when the factorization fails.
bool AnalyzeAndFactor(const Eigen::MatrixXd& P, const Eigen::MatrixXd& A, const ConeSet& cones,
                      DenseKkt* kkt) {
  const Eigen::SparseMatrix<double> P_upper = testing::SparseUpper(P),
                                    A_sparse = testing::Sparse(A);
  kkt->Analyze(P_upper, A_sparse, cones);
  return kkt->Factor(P_upper, A_sparse, P, A, cones, KktRegularization());
}

TEST(DenseKkt, PositiveDefiniteReducedMatrixIsSolvedWithoutRefinement) {
  // P ⪰ 0.1 I dominates GᵀG (A small): a static δ = 1e-8 in the factor would leave a relative
  // error of about δ/λ_min(P + GᵀG) ≈ 1e-7 in the solve.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    std::mt19937 gen(seed);
    const int n = 22;
    ConeSet cones;
    cones.Init(0, 4, std::vector<int>(20, 3), {});
    const int m = cones.rows();
    const Eigen::MatrixXd B = Gaussian(n, n, &gen);
    const Eigen::MatrixXd P = 0.1 * (B * B.transpose() / n + Eigen::MatrixXd::Identity(n, n));
    const Eigen::MatrixXd A = 0.01 * Gaussian(m, n, &gen);
    ScaleAtRandomInteriorPoint(&cones, &gen);
    DenseKkt kkt;
    ASSERT_TRUE(AnalyzeAndFactor(P, A, cones, &kkt));
    const Eigen::VectorXd r_x = Gaussian(n, 1, &gen), r_z = Gaussian(m, 1, &gen);
    Eigen::VectorXd dx(n), dz(m);
    kkt.Solve(cones, r_x, r_z, &dx, &dz);

    Eigen::MatrixXd K(n + m, n + m);
    K << P, A.transpose(), A, -DenseH(cones);
    Eigen::VectorXd rhs(n + m), ours(n + m);
    rhs << r_x, r_z;
    ours << dx, dz;
    const Eigen::VectorXd reference = K.fullPivLu().solve(rhs);
    const double error = (ours - reference).lpNorm<Eigen::Infinity>();
    EXPECT_LE(error, 1e-11 * reference.lpNorm<Eigen::Infinity>())
        << "seed " << seed << ": ‖ours − LU‖∞ = " << error
        << ", ‖LU‖∞ = " << reference.lpNorm<Eigen::Infinity>();
  }
}

TEST(DenseKkt, SingularReducedMatrixFallsBackToStaticRegularization) {
  // P = 0 and fewer cone rows than variables: P + GᵀG has rank m < n.
  std::mt19937 gen(7);
  const int n = 10;
  ConeSet cones;
  cones.Init(0, 2, {3}, {});
  const int m = cones.rows();
  const Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n), A = Gaussian(m, n, &gen);
  ScaleAtRandomInteriorPoint(&cones, &gen);
  DenseKkt kkt;
  ASSERT_TRUE(AnalyzeAndFactor(P, A, cones, &kkt));
  const Eigen::VectorXd r_x = A.transpose() * Gaussian(m, 1, &gen), r_z = Gaussian(m, 1, &gen);
  Eigen::VectorXd dx(n), dz(m);
  kkt.Solve(cones, r_x, r_z, &dx, &dz);
  EXPECT_TRUE(dx.allFinite() && dz.allFinite());
  // r_x lies in the range of Aᵀ, so the system is consistent: the z rows hold exactly.
  const Eigen::VectorXd z_rows = A * dx - DenseH(cones) * dz - r_z;
  EXPECT_LE(z_rows.lpNorm<Eigen::Infinity>(), 1e-6) << "‖A Δx − H Δz − r_z‖∞";
}

}  // namespace
}  // namespace contactplan::opt
