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
// regularization). Without zero-cone rows the matrix is M = P + GᵀG ⪰ 0 and is first factored
// with δ = 0: the first solve then carries rounding only, not the O(δ‖M⁻¹‖) error that the
// caller's refinement against K would have to remove with extra solves. Only when a pivot d_j
// falls to kRelativePivot·M_jj or below (M numerically singular) is it factored again with δ.
// No heap allocation after Analyze.
//
// SparseKkt (large problems): assembles the upper triangle of the full matrix (second-order and PSD
// cones as dense H blocks) and factors it with CHOLMOD's simplicial LDLᵀ under an AMD ordering p;
// the ordering and symbolic analysis are done once per sparsity pattern and reused by every
// numeric factorization. The values are scattered straight into the upper triangle of K(p, p),
// which CHOLMOD factors in its natural order (no permuted transpose, no allocation per Factor);
// a solve is K⁻¹r = pᵀ K(p, p)⁻¹ r(p).
// CHOLMOD's `dbound` bounds |d| from below (dynamic regularization) and a pivot of the wrong
// inertia makes Factor fail, so the caller can raise δ.
//
// NormalKkt (problems dominated by PSD cones, e.g. SDPA files, where a PSD cone of side p would
// be a dense p(p+1)/2 block in the sparse matrix): the same elimination as DenseKkt, but the Schur
// complement (normal equations) matrix
//
//   M = P + δI + A_Iᵀ H_I⁻¹ A_I = P + δI + Σ_cones A_kᵀ H_k⁻¹ A_k          (n × n, dense)
//
// is assembled cone by cone from the sparse columns of A, without forming G:
//   R₊ row i:   a_iᵀ a_i / h_i (a_i: row i of A);
//   Q cone:     H⁻¹ = η⁻² (2 u uᵀ − J), u = J w̄:  A_kᵀ H⁻¹ A_k = η⁻² (2 g gᵀ − A_kᵀ J A_k), g =
//   A_kᵀ u; S₊ cone:    H⁻¹(X) = T X T with T = (R Rᵀ)⁻¹, so with F_j = smat(column j of A on the
//   cone),
//               M_ij += ⟨F_i, T F_j T⟩, exploiting the sparsity of the F_j as Fujisawa, Kojima and
//               Nakata (1997): the columns are taken by decreasing number of nonzeros; for a dense
//               column j, G_j = T F_j T is formed densely (as T_J (F_j T)_J over the rows J of F_j,
//               "F1") and M_ij = svec(F_i)ᵀ svec(G_j) read at the entries of each sparser F_i; for
//               a sparse column j the sum runs over pairs of entries ("F3"),
//                 M_ij = Σ_{(a,b) ∈ F_i} Σ_{(c,d) ∈ F_j} f_ab g_cd κ_ab κ_cd (T_ac T_bd + T_ad
//                 T_bc),
//               f, g the svec values, κ = 1/√2 on diagonal entries and 1 off it; whichever costs
//               fewer operations (counted from the pattern at Analyze).
// With zero-cone rows the reduced matrix is [M A_0ᵀ; A_0 −δI]. It is factored by a blocked
// right-looking LDLᵀ without pivoting (first block pivots positive, second negative; dynamic
// regularization of tiny or wrong-sign pivots as in DenseKkt). All work matrices are allocated at
// Analyze.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "contactplan/opt/cones.h"

namespace contactplan::opt {

// A pivot d_j at or below kRelativePivot times its diagonal entry marks a numerically dependent
// column of a positive semidefinite reduced matrix (DenseKkt, NormalKkt).
constexpr double kRelativePivot = 1e-13;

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
  // L_ ← lower triangle of the reduced matrix with static regularization `delta`.
  void Assemble(const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
                double delta);
  // LDLᵀ of L_ in place; false on a non-finite pivot or, when `unregularized`, on a pivot
  // d_j ≤ kRelativePivot·diag_j.
  bool Ldlt(const KktRegularization& reg, bool unregularized);

  int n_ = 0, m_ = 0, m0_ = 0;
  Eigen::MatrixXd G_;  // W⁻ᵀ A_I, (m − m0) × n.
  Eigen::MatrixXd L_;  // Reduced matrix, overwritten by its unit lower factor (strict part) and D.
  Eigen::VectorXd d_;  // D.
  Eigen::VectorXd diag_;  // Diagonal of the unregularized P + GᵀG (no zero-cone rows).
  Eigen::VectorXd t_, u_, rhs_;
};

class NormalKkt final : public KktSolver {
 public:
  void Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
               const ConeSet& cones) override;
  bool Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
              const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
              const KktRegularization& reg) override;
  // Uses the A given to the last Factor (which must outlive the solves).
  void Solve(const ConeSet& cones, const Eigen::VectorXd& r_x, const Eigen::VectorXd& r_z,
             Eigen::VectorXd* dx, Eigen::VectorXd* dz) override;
  // out = M⁻¹ r with the regularized factor (no zero-cone rows: n × n), as a preconditioner: a
  // pivot replaced by kHugePivot counts as the diagonal M_jj here, so that no component of the
  // solution is fixed at 0.
  void SolveSchur(const Eigen::VectorXd& r, Eigen::VectorXd* out) const;

 private:
  struct Entry {
    int a, b;   // Matrix position in the cone, a ≥ b.
    int value;  // Index into A's values.
  };
  struct Column {
    int col;                   // Column j of A.
    int begin, end;            // Its entries in psd_entries_.
    int rows_begin, rows_end;  // The distinct matrix rows of F_j in psd_rows_.
    bool dense;                // F1 (G_j formed) rather than F3.
  };
  struct PsdCone {
    int side;
    std::vector<Column> columns;  // By decreasing number of entries.
  };
  void AddPsdCone(int c, const PsdCone& cone, const double* values, const ConeSet& cones);
  bool FactorLdlt(const KktRegularization& reg);

  int n_ = 0, m_ = 0, m0_ = 0;
  const Eigen::SparseMatrix<double>* A_ = nullptr;
  std::vector<PsdCone> psd_;
  std::vector<Entry> psd_entries_;
  std::vector<int> psd_rows_;
  Eigen::VectorXd scaled_;  // Per entry of psd_entries_: f κ (F3) at the current values.
  // Rows of A on the nonnegative and second-order rows: (column, value index), by row.
  std::vector<int> row_ptr_, row_col_, row_val_;
  Eigen::MatrixXd L_;        // Reduced matrix, overwritten by its unit lower factor (strict part).
  Eigen::VectorXd d_;        // D.
  Eigen::VectorXd d_schur_;  // D for SolveSchur (M_jj in place of kHugePivot).
  Eigen::VectorXd diag_;     // The diagonal of M before factorization.
  static constexpr int kLdltBlock = 64;
  // A pivot d_j ≤ max(dynamic_eps, kRelativePivot·M_jj) (relative to its own diagonal, since the
  // diagonal of M spans many orders of magnitude near a solution) means that column j of M is
  // numerically dependent on the previous ones; it is replaced by kHugePivot, which sets that
  // component of the solution to 0 (the rest is left to iterative refinement).
  static constexpr double kHugePivot = 1e100;
  Eigen::MatrixXd Tj_, Y_, G_, panel_;  // F1 work (T_J, (F_j T)_J, G_j); LDLᵀ panel L₂₁ D₁.
  std::vector<int> pos_;                // Matrix row → its position in J.
  std::vector<char> touched_;           // Q cones: columns of A_k, as flags and as a list.
  std::vector<int> touched_list_;
  Eigen::VectorXd g_, u_, t_, w_, rhs_;  // Work vectors.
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
  std::vector<int> perm_;       // AMD ordering p: row k of K(p, p) is row perm_[k] of K.
  std::vector<int> k_pos_;      // Position in K → position in the upper triangle of K(p, p).
  std::vector<double> kx_;      // Values of K (upper triangle, K's own column order).
  Eigen::MatrixXd H_block_;     // Largest cone's dim × dim (allocated at Analyze).
};

}  // namespace contactplan::opt
