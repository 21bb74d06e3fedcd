// contactplan/opt/test/trajopt_problem.h
//
// A seeded trajectory-optimization-shaped SOCP for the conic solver's tests and benchmarks
// (bench/conic_kernels.cc, sparse_normal_kkt_test.cc).
#pragma once

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <random>
#include <vector>

#include "contactplan/opt/conic_problem.h"

namespace contactplan::opt::testing {

// Trust-region subproblem of trajectory optimization (plan/local/trajopt.cc) for a hand with nr
// joints and nq configurations over T steps, x = (δu_0 … δu_{T−1}, δq_1 … δq_T):
//   min ½xᵀPx + cᵀx  s.t.  δq_{t+1} − A_t δq_t − B_t δu_t = 0              (zero, T·nq rows),
//                          |δu_t,j + ū_t,j| ≤ 1, |δu_t,j − δq_t,j + o_t,j| ≤ 0.5,
//                          |δq_t,j| ≤ 1 on the object rows                  (nonnegative),
//                          (ε, δu_t) ∈ Q^{1+nr}                              (trust region),
//                          λ̄_tk + B_λ,tk δu_t ∈ Q³, k < contacts           (motion-set cones),
// with P = input-difference and goal terms on δq_t, dense random A_t, B_t, B_λ,tk.
// Allegro: T = 10, nr = 16, nq = 23 (n = 390, 1360 rows).
inline ConicProblem RandomTrajoptProblem(int T, int nr, int nq, int contacts, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  const int n = T * (nr + nq);
  const auto du = [&](int t) { return t * nr; };
  const auto dq = [&](int t) { return T * nr + (t - 1) * nq; };  // t = 1 … T.
  std::vector<Eigen::Triplet<double>> a, p;
  std::vector<double> b;
  int row = 0;
  for (int t = 0; t < T; ++t) {
    for (int i = 0; i < nq; ++i) {
      a.emplace_back(row + i, dq(t + 1) + i, 1.0);
      for (int j = 0; j < nr; ++j) a.emplace_back(row + i, du(t) + j, -0.1 * normal(gen));
      for (int j = 0; j < nq && t > 0; ++j) {
        a.emplace_back(row + i, dq(t) + j, -(i == j ? 1.0 : 0.0) - 0.05 * normal(gen));
      }
      b.push_back(0.0);
    }
    row += nq;
  }
  const int zero = row;
  const auto bound = [&](int col_a, double sign_a, int col_b, double sign_b, double rhs) {
    a.emplace_back(row, col_a, sign_a);
    if (col_b >= 0) a.emplace_back(row, col_b, sign_b);
    b.push_back(rhs);
    ++row;
  };
  for (int t = 0; t < T; ++t) {
    for (int j = 0; j < nr; ++j) {
      const double u = uniform(gen);
      bound(du(t) + j, 1.0, -1, 0.0, 1.0 - u);
      bound(du(t) + j, -1.0, -1, 0.0, 1.0 + u);
    }
  }
  for (int t = 0; t < T; ++t) {
    for (int j = 0; j < nr; ++j) {
      const double o = 0.2 * uniform(gen);
      const int q = t > 0 ? dq(t) + j : -1;
      bound(du(t) + j, 1.0, q, -1.0, 0.5 - o);
      bound(du(t) + j, -1.0, q, 1.0, 0.5 + o);
    }
  }
  for (int t = 1; t <= T; ++t) {
    for (int j = nr; j < nq; ++j) {
      bound(dq(t) + j, 1.0, -1, 0.0, 1.0);
      bound(dq(t) + j, -1.0, -1, 0.0, 1.0);
    }
  }
  const int nonnegative = row - zero;
  ConicProblem pr;
  for (int t = 0; t < T; ++t) {
    b.push_back(0.1);
    for (int j = 0; j < nr; ++j) {
      a.emplace_back(row + 1 + j, du(t) + j, -1.0);
      b.push_back(0.0);
    }
    pr.cones.second_order.push_back(1 + nr);
    row += 1 + nr;
  }
  for (int t = 0; t < T; ++t) {
    for (int k = 0; k < contacts; ++k) {
      const Eigen::Vector2d lambda_t(0.3 * normal(gen), 0.3 * normal(gen));
      b.push_back(lambda_t.norm() + 0.1 + std::abs(normal(gen)));
      b.push_back(lambda_t[0]);
      b.push_back(lambda_t[1]);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < nr; ++j) a.emplace_back(row + i, du(t) + j, -normal(gen));
      }
      pr.cones.second_order.push_back(3);
      row += 3;
    }
  }
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
  for (int t = 0; t < T; ++t) {  // Input differences, weight 1: Σ ‖δu_t − δu_{t−1} + d_t‖².
    for (int j = 0; j < nr; ++j) {
      p.emplace_back(du(t) + j, du(t) + j, 2.0);
      if (t > 0) {
        p.emplace_back(du(t - 1) + j, du(t - 1) + j, 2.0);
        p.emplace_back(du(t - 1) + j, du(t) + j, -2.0);
      }
      c[du(t) + j] += 0.2 * normal(gen);
    }
  }
  for (int t = 1; t <= T; ++t) {  // Goal on the object rows of δq_t: 2 w CᵀC, C dense.
    const int no = nq - nr;
    const Eigen::MatrixXd C = Eigen::MatrixXd::NullaryExpr(no, no, [&] { return normal(gen); });
    const Eigen::MatrixXd G = (t == T ? 2.0 : 0.2) * C.transpose() * C;
    for (int j = 0; j < no; ++j) {
      for (int i = 0; i <= j; ++i) p.emplace_back(dq(t) + nr + i, dq(t) + nr + j, G(i, j));
      c[dq(t) + nr + j] = (t == T ? 2.0 : 0.2) * normal(gen);
    }
  }
  pr.P.resize(n, n);
  pr.P.setFromTriplets(p.begin(), p.end());
  pr.A.resize(row, n);
  pr.A.setFromTriplets(a.begin(), a.end());
  pr.b = Eigen::Map<const Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size()));
  pr.c = c;
  pr.cones.zero = zero;
  pr.cones.nonnegative = nonnegative;
  return pr;
}

}  // namespace contactplan::opt::testing
