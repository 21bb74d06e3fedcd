// Tangent bases: orthonormal and right-handed for every normal; the planar basis is ẑ × n for
// in-plane normals and falls back (flagged) otherwise.
#include "contactplan/contact/tangent_basis.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

namespace contactplan::contact {
namespace {

using Eigen::Vector3d;

void ExpectRightHandedOrthonormal(const Vector3d& n, const Vector3d& t1, const Vector3d& t2) {
  Eigen::Matrix3d frame;
  frame << n, t1, t2;
  EXPECT_LT((frame.transpose() * frame - Eigen::Matrix3d::Identity()).norm(), 1e-12)
      << "n = " << n.transpose() << "\nframe =\n"
      << frame;
  EXPECT_NEAR(frame.determinant(), 1.0, 1e-12) << "n = " << n.transpose();
}

std::vector<Vector3d> Normals() {
  std::vector<Vector3d> normals = {Vector3d::UnitX(),
                                   Vector3d::UnitY(),
                                   Vector3d::UnitZ(),
                                   -Vector3d::UnitX(),
                                   -Vector3d::UnitY(),
                                   -Vector3d::UnitZ(),
                                   Vector3d(1, 1, 1).normalized(),
                                   Vector3d(1, -1, 0).normalized()};
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 200; ++i) {
    normals.push_back(Vector3d(normal(rng), normal(rng), normal(rng)).normalized());
  }
  return normals;
}

TEST(TangentBasisTest, GeneralBasisIsRightHandedOrthonormal) {
  for (const Vector3d& n : Normals()) {
    Vector3d t1, t2;
    TangentBasis(n, &t1, &t2);
    ExpectRightHandedOrthonormal(n, t1, t2);
  }
}

TEST(TangentBasisTest, PlanarBasisUsesInPlaneTangent) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int i = 0; i < 100; ++i) {
    const double a = angle(rng);
    const Vector3d n(std::cos(a), std::sin(a), i % 2 ? 0.0 : 0.5 * kInPlaneTolerance);
    const Vector3d n_unit = n.normalized();
    Vector3d t1, t2;
    ASSERT_TRUE(PlanarTangentBasis(n_unit, &t1, &t2)) << n_unit.transpose();
    ExpectRightHandedOrthonormal(n_unit, t1, t2);
    EXPECT_LT((t1 - Vector3d(-std::sin(a), std::cos(a), 0.0)).norm(), 1e-6) << "t1 = ẑ × n";
    EXPECT_EQ(t1.z(), 0.0);
    EXPECT_LT((t2 - Vector3d::UnitZ()).norm(), 1e-6);
  }
}

TEST(TangentBasisTest, PlanarBasisFlagsNormalsOutOfThePlane) {
  for (const Vector3d& n :
       std::vector<Vector3d>{Vector3d::UnitZ(), Vector3d(1, 0, 1).normalized(),
                             Vector3d(0, 1, 10 * kInPlaneTolerance).normalized()}) {
    Vector3d t1, t2;
    EXPECT_FALSE(PlanarTangentBasis(n, &t1, &t2)) << n.transpose();
    ExpectRightHandedOrthonormal(n, t1, t2);
  }
}

}  // namespace
}  // namespace contactplan::contact
