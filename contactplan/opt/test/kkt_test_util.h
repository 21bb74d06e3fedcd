// contactplan/opt/test/kkt_test_util.h
//
// For the KKT solver tests (dense_kkt_test.cc, sparse_normal_kkt_test.cc): seeded Gaussian
// matrices, a scaling at a random interior point and the dense H = WᵀW it gives.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <random>

#include "contactplan/opt/cones.h"

namespace contactplan::opt::testing {

inline Eigen::MatrixXd Gaussian(int rows, int cols, std::mt19937* gen) {
  std::normal_distribution<double> normal;
  return Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return normal(*gen); });
}

// H = WᵀW of the current scaling, column by column.
inline Eigen::MatrixXd DenseH(const ConeSet& cones) {
  const int m = cones.rows();
  Eigen::MatrixXd H(m, m);
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(m), column(m);
  for (int j = 0; j < m; ++j) {
    unit[j] = 1.0;
    cones.ApplyH(unit, &column);
    H.col(j) = column;
    unit[j] = 0.0;
  }
  return H;
}

// Random s, z in the interior of K (λ_min = 1 on every cone) and their NT scaling.
inline void ScaleAtRandomInteriorPoint(ConeSet* cones, std::mt19937* gen) {
  Eigen::VectorXd s = Gaussian(cones->rows(), 1, gen), z = Gaussian(cones->rows(), 1, gen);
  cones->ShiftToInterior(&s, 1.0, 1.0);
  cones->ShiftToInterior(&z, 1.0, 1.0);
  ASSERT_TRUE(cones->UpdateScaling(s, z));
}

}  // namespace contactplan::opt::testing
