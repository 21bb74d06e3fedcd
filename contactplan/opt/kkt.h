// contactplan/opt/kkt.h
//
// Linear algebra of the interior-point Newton step (internal to contactplan/opt). Each iteration
// solves the quasi-definite KKT system
//
//   [ P + δI     Aᵀ        ] [Δx]   [r_x]
//   [ A       −(H + δI)    ] [Δz] = [r_z],      H = WᵀW (NT scaling, block diagonal by cone),
//
// with a static regularization δ > 0; the caller refines iteratively against the unregularized
// matrix.
//
// DenseKkt (small problems): eliminates the rows I of the nonzero cones, Δz_I = H_I⁻¹ (A_I Δx −
// r_z,I) with H_I⁻¹ = W⁻¹W⁻ᵀ, and factors the reduced quasi-definite matrix
//
//   [ P + δI + GᵀG   A_0ᵀ ]        G = W⁻ᵀ A_I,
//   [ A_0            −δI  ]        (A_0: zero-cone rows)
//
// by an in-place LDLᵀ without pivoting: pivots of the first block are positive, of the second
// negative; a pivot of the wrong sign or with |d| < ε is replaced by ±δ_dyn (dynamic
// regularization). No heap allocation after Analyze.
//
// SparseKkt (large problems): assembles the upper triangle of the full matrix (second-order and PSD
// cones as dense H blocks) and factors it with CHOLMOD's simplicial LDLᵀ under an AMD ordering; the
// symbolic analysis is done once per sparsity pattern and reused by every numeric factorization.
// CHOLMOD's `dbound` bounds |d| from below (dynamic regularization) and a pivot of the wrong
// inertia makes Factor fail, so the caller can raise δ.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "contactplan/opt/cones.h"

namespace contactplan::opt {

struct KktRegularization {
  double static_delta = 1e-8;   // δ.
  double dynamic_eps = 1e-13;   // Pivots with |d| < ε (or of the wrong sign) are replaced...
  double dynamic_delta = 2e-7;  // ...by ±δ_dyn.
};

class KktSolver {
 public:
  virtual ~KktSolver() = default;
  // Symbolic work for the patterns of P (upper triangle, n×n) and A (m×n) and the cone structure.
  virtual void Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                       const ConeSet& cones) = 0;
  // Numeric factorization with the values of P and A (patterns as analysed; the dense path reads
  // the dense copies Pd, Ad instead) and the current scaling of `cones`. False on breakdown.
  virtual bool Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                      const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
                      const KktRegularization& reg) = 0;
  // One solve with the regularized factor (no refinement). Outputs must not alias inputs.
  virtual void Solve(const ConeSet& cones, const Eigen::VectorXd& r_x, const Eigen::VectorXd& r_z,
                     Eigen::VectorXd* dx, Eigen::VectorXd* dz) = 0;
};

class DenseKkt final : public KktSolver {
 public:
  void Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
               const ConeSet& cones) override;
  bool Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
              const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
              const KktRegularization& reg) override;
  void Solve(const ConeSet& cones, const Eigen::VectorXd& r_x, const Eigen::VectorXd& r_z,
             Eigen::VectorXd* dx, Eigen::VectorXd* dz) override;

 private:
  int n_ = 0, m_ = 0, m0_ = 0;
  Eigen::MatrixXd G_;  // W⁻ᵀ A_I, (m − m0) × n.
  Eigen::MatrixXd L_;  // Reduced matrix, overwritten by its unit lower factor (strict part) and D.
  Eigen::VectorXd d_;  // D.
  Eigen::VectorXd t_, u_, rhs_;
};

class SparseKkt final : public KktSolver {
 public:
  SparseKkt();
  ~SparseKkt() override;
  SparseKkt(const SparseKkt&) = delete;
  SparseKkt& operator=(const SparseKkt&) = delete;

  void Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
               const ConeSet& cones) override;
  bool Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
              const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
              const KktRegularization& reg) override;
  void Solve(const ConeSet& cones, const Eigen::VectorXd& r_x, const Eigen::VectorXd& r_z,
             Eigen::VectorXd* dx, Eigen::VectorXd* dz) override;

 private:
  struct Cholmod;
  Cholmod* cm_;
  int n_ = 0, m_ = 0;
  std::vector<int> p_pos_;      // Value k of P → position in K.
  std::vector<int> a_pos_;      // Value k of A (column-major order) → position in K.
  std::vector<int> diag_pos_;   // Diagonal (j, j) of K → position.
  std::vector<int> block_pos_;  // Per dense H block column: position of its first in-block entry.
  Eigen::MatrixXd H_block_;
};

}  // namespace contactplan::opt
