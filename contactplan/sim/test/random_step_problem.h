// contactplan/sim/test/random_step_problem.h
//
// Random well-conditioned step problems for the sim tests: Q = B Bᵀ / n_v + I (eigenvalues
// in [1, ~5]), τ ~ N(0, I) (pushes into several contacts), Jc entries ~ N(0, 1/n_v),
// φ_i / h ∈ [0.02, 0.12] (so v = 0 is strictly feasible), μ_i ∈ [0.3, 1], h = 0.1.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>

#include "contactplan/sim/step_problem.h"

namespace contactplan::sim {

inline StepProblem RandomStepProblem(int n_v, int n_c, int tangent_dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform;
  const auto random_matrix = [&](int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int j = 0; j < cols; ++j) {
      for (int i = 0; i < rows; ++i) m(i, j) = normal(rng);
    }
    return m;
  };
  StepProblem p;
  p.tangent_dim = tangent_dim;
  p.h = 0.1;
  const Eigen::MatrixXd B = random_matrix(n_v, n_v);
  p.Q = B * B.transpose() / n_v + Eigen::MatrixXd::Identity(n_v, n_v);
  p.tau = random_matrix(n_v, 1);
  p.Jc = random_matrix(n_c * (1 + tangent_dim), n_v) / std::sqrt(static_cast<double>(n_v));
  p.phi.resize(n_c);
  p.mu.resize(n_c);
  for (int i = 0; i < n_c; ++i) {
    p.phi(i) = p.h * (0.02 + 0.1 * uniform(rng));
    p.mu(i) = 0.3 + 0.7 * uniform(rng);
  }
  return p;
}

}  // namespace contactplan::sim
