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
// cones as dense H blocks) and factors it with CHOLMOD's simplicial LDLᵀ under an AMD ordering p
// (CholmodLdlt); the ordering and symbolic analysis are done once per sparsity pattern and reused
// by every numeric factorization. CHOLMOD's `dbound` bounds |d| from below (dynamic
// regularization) and a pivot of the wrong inertia makes Factor fail, so the caller can raise δ.
//
// SparseNormalKkt (large problems whose cones each touch few columns, the default there):
// DenseKkt's reduced matrix kept sparse, through the same CholmodLdlt. On the
// trajectory-optimization subproblems of plan/local (n = 390, m ≈ 1200, 230 zero-cone rows) it has
// 620 rows instead of about 1600 and its factorization costs 0.29–0.43 ms instead of 0.57–0.63 ms
// here.
//
// CHOLMOD allocates and frees a few work blocks of its own in the sparse paths' factorizations or
// solves (conic_solver_alloc_test.cc counts them apart).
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
#include <cstdint>
#include <vector>

#include "contactplan/opt/cones.h"

namespace contactplan::opt {

// A pivot d_j at or below kRelativePivot times its diagonal entry marks a numerically dependent
// column of a positive semidefinite reduced matrix (DenseKkt, NormalKkt).
constexpr double kRelativePivot = 1e-13;

struct KktRegularization {
  double static_delta = 1e-8;   // δ.
  double dynamic_eps = 1e-13;   // Pivots with |d| < ε (or of the wrong sign) are replaced...
  double dynamic_delta = 2e-7;  // ...by ±δ_dyn (dense paths; CHOLMOD, in the sparse ones, raises
                                // |d| < ε to ±ε and fails on a wrong sign).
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

// CHOLMOD's simplicial LDLᵀ of a quasi-definite matrix K (SparseKkt, SparseNormalKkt), given by
// the pattern of its upper triangle: an AMD (postordered) ordering p and the symbolic analysis
// once per pattern; each Factor scatters the values straight into the upper triangle of K(p, p),
// which CHOLMOD factors in its natural order (no permuted transpose, no allocation). The pivots
// of the first `num_positive` columns of K must come out positive, the others negative.
class CholmodLdlt {
 public:
  CholmodLdlt();
  ~CholmodLdlt();
  CholmodLdlt(const CholmodLdlt&) = delete;
  CholmodLdlt& operator=(const CholmodLdlt&) = delete;

  // Entry k of the pattern is (row_idx[k], j) for col_ptr[j] ≤ k < col_ptr[j + 1], with
  // row_idx[k] ≤ j, each entry once, any order within a column.
  void Analyze(const std::vector<int>& col_ptr, const std::vector<int>& row_idx, int num_positive);
  // LDLᵀ with values[k] at entry k; a pivot |d| < dbound is replaced by ±dbound (CHOLMOD's
  // `dbound`). False on breakdown or a pivot of the wrong sign.
  bool Factor(const std::vector<double>& values, double dbound);
  // x = K⁻¹ b = pᵀ K(p, p)⁻¹ b(p) (length N each; x must not alias b).
  void Solve(const Eigen::VectorXd& b, Eigen::VectorXd* x);

 private:
  struct Cholmod;
  Cholmod* cm_;
  int num_positive_ = 0;
  std::vector<int> perm_;   // Row k of K(p, p) is row perm_[k] of K.
  std::vector<int> k_pos_;  // Entry k of the pattern → position in the upper triangle of K(p, p).
};

class SparseKkt final : public KktSolver {
 public:
  void Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
               const ConeSet& cones) override;
  bool Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
              const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
              const KktRegularization& reg) override;
  void Solve(const ConeSet& cones, const Eigen::VectorXd& r_x, const Eigen::VectorXd& r_z,
             Eigen::VectorXd* dx, Eigen::VectorXd* dz) override;

 private:
  CholmodLdlt ldlt_;
  int n_ = 0, m_ = 0;
  std::vector<int> p_pos_;      // Value k of P → entry of K.
  std::vector<int> a_pos_;      // Value k of A (column-major order) → entry of K.
  std::vector<int> diag_pos_;   // Diagonal (j, j) of K → entry.
  std::vector<int> block_pos_;  // Per dense H block column: entry of its first in-block row.
  std::vector<double> kx_;      // Values of K's entries.
  Eigen::MatrixXd H_block_;     // Largest cone's dim × dim (allocated at Analyze).
  Eigen::VectorXd rhs_, sol_;   // [r_x; r_z] and K⁻¹ of it.
};

// The pattern of SparseNormalKkt's reduced matrix (below), with the entry of K that each
// contribution goes to.
struct ReducedPattern {
  enum class Kind { kNonnegative, kSecondOrder, kPsd };
  struct Clique {
    Kind kind;
    int cone;                      // Its row (R₊) or index into the block list (Q, S₊).
    int rows;                      // Rows of A_k.
    int cols_begin, cols;          // Columns of A_k, increasing, in `cols`.
    int gather_begin, gather_end;  // Its entries of A, in `gather`.
    int pos_begin;                 // Entries of K for the lower triangle of C_k by columns
                                   // (cols (cols + 1) / 2 of them), in `clique_pos`.
  };
  struct Gather {
    int row, col;  // In the dense A_k (rows × cols).
    int value;     // Index into A's values.
  };
  std::vector<Clique> cliques;
  std::vector<int> cols;
  std::vector<Gather> gather;
  std::vector<int> clique_pos;
  std::vector<int> p_pos;     // Value k of P → entry of K.
  std::vector<int> a0_pos;    // Value k of A → entry of K (zero-cone rows), −1 elsewhere.
  std::vector<int> diag_pos;  // Diagonal (j, j) of K → entry.
  std::vector<int> col_ptr, row_idx;  // Upper triangle of K (CholmodLdlt::Analyze).
  int max_rows = 0, max_cols = 0;     // Largest clique.

  // The cliques, their columns and gathers, O(nnz(A)); clears the entries.
  void BuildCliques(const Eigen::SparseMatrix<double>& A, const ConeSet& cones);
  // Contributions to K's upper triangle counting duplicates (P, the diagonal, the cliques, A_0):
  // an upper bound on K's entries. After BuildCliques.
  int64_t Contributions(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                        const ConeSet& cones) const;
  // The entries of K and where each contribution goes, after BuildCliques; throws
  // std::length_error when the contributions would overflow 32-bit indices.
  void BuildEntries(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                    const ConeSet& cones);
};

// The reduced matrix of DenseKkt, K = [P + δI + A_Iᵀ H_I⁻¹ A_I, A_0ᵀ; A_0, −δI] ((n + m_0)²,
// H_I⁻¹ = W⁻¹W⁻ᵀ), kept sparse and factored by CHOLMOD (CholmodLdlt). Cone k (a nonnegative row,
// a second-order or a PSD cone) adds the dense block C_k = A_kᵀ H_k⁻¹ A_k on the columns its rows
// touch (a clique of the pattern):
//   R₊ row i: a_i a_iᵀ / h_i;
//   Q cone:   η⁻² (2 g gᵀ + Ãᵀ A_k), g = A_kᵀ u, Ã = A_k with its first row negated (Ãᵀ A_k =
//             −A_kᵀ J A_k, from H⁻¹ = η⁻² (2 u uᵀ − J) as in NormalKkt);
//   S₊ cone:  A_kᵀ [svec(T smat(a_j) T)]_j, a_j column j of A_k (H⁻¹(X) = T X T).
// Against SparseKkt's full matrix it has n + m_0 rather than n + m rows, and its factorization
// is cheaper when each cone touches few columns (trajectory optimization: one knot's inputs per
// cone); a cone with a dense row makes a dense n × n block (kAuto: ReducedKktIsSmaller). After
// Analyze it allocates nothing itself; Eigen's products of large cliques take heap blocking
// buffers (none at 100 columns, some at 300), and CHOLMOD allocates work blocks of its own.
class SparseNormalKkt final : public KktSolver {
 public:
  void Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
               const ConeSet& cones) override;
  // The same with `pattern` already built for these P, A and cones: its cliques, and its entries
  // too unless col_ptr is empty (ReducedKktIsSmaller's, so that kAuto builds it once).
  void Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
               const ConeSet& cones, ReducedPattern pattern);
  bool Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
              const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
              const KktRegularization& reg) override;
  // Uses the A given to the last Factor (which must outlive the solves).
  void Solve(const ConeSet& cones, const Eigen::VectorXd& r_x, const Eigen::VectorXd& r_z,
             Eigen::VectorXd* dx, Eigen::VectorXd* dz) override;

 private:
  CholmodLdlt ldlt_;
  ReducedPattern pattern_;
  int n_ = 0, m_ = 0, m0_ = 0;
  const Eigen::SparseMatrix<double>* A_ = nullptr;
  std::vector<double> kx_;  // Values of K's entries.
  struct PsdWork {
    Eigen::MatrixXd X, TX, TXT;  // smat(a_j), T X, T X T (p × p).
  };
  Eigen::MatrixXd Ak_, At_, Ck_;       // A_k, Ã (Q) or H⁻¹ A_k (S₊), C_k (largest clique).
  std::vector<PsdWork> psd_work_;      // Per PSD cone.
  Eigen::VectorXd u_, g_;              // Q work.
  Eigen::VectorXd w_, t_, rhs_, sol_;  // Solve work.
};

// Entries of the upper triangle of SparseKkt's full matrix for the patterns of P (upper triangle,
// n × n, possibly without entries) and A.
int64_t FullKktNonzeros(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                        const ConeSet& cones);
// Whether SparseNormalKkt's reduced matrix has no more upper-triangle entries than the full one
// (kAuto's choice between them). Bounds decide first, in O(nnz(A)): a clique alone with more
// entries than the full matrix says no (a dense cone row), all contributions within it say yes;
// only otherwise is the reduced pattern formed and counted. *pattern gets what was built (the
// cliques, and the entries when counted), for SparseNormalKkt::Analyze.
bool ReducedKktIsSmaller(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                         const ConeSet& cones, ReducedPattern* pattern);

}  // namespace contactplan::opt
