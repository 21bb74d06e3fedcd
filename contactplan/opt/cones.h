// contactplan/opt/cones.h
//
// Symmetric-cone algebra of the interior-point solver (internal to contactplan/opt) on the product
//
//   K = {0}^z × R₊^l × Q^{q_1} × … × S₊^{p_1} × …
//
// (rotated cones are mapped to Q by the solver before they get here). Each cone carries the
// Euclidean Jordan algebra used by the Nesterov–Todd method:
//
//   R₊:  u ∘ v = (u_i v_i),                 e = 1,           degree 1 per row
//   Q:   u ∘ v = (uᵀv, u₀ v₁ + v₀ u₁),      e = (1, 0),      degree 1 per cone
//   S₊:  U ∘ V = (UV + VU) / 2 (on svec),   e = svec(I),     degree p per cone
//
// Nesterov–Todd scaling W for s, z ∈ int K: W z = W⁻ᵀ s = λ (the scaled point); H = WᵀW maps z to
// s.
//
//   R₊:  W = diag(√(s_i / z_i)),  λ_i = √(s_i z_i).
//   Q:   with J = diag(1, −I), s̄ = s / √(sᵀJs), z̄ = z / √(zᵀJz), γ = √((1 + s̄ᵀz̄) / 2),
//        w̄ = (s̄ + J z̄) / (2γ) (so w̄ᵀJw̄ = 1), η = (sᵀJs / zᵀJz)^{1/4} and
//        v = (w̄ + e) / √(2(w̄₀ + 1)) (vᵀJv = 1):
//        W = Wᵀ = η (2 v vᵀ − J),  W⁻¹ = η⁻¹ (2 J v vᵀ J − J),  H = W² = η² (2 w̄ w̄ᵀ − J).
//   S₊:  with S = L_s L_sᵀ, Z = L_z L_zᵀ (Cholesky) and L_zᵀ L_s = U Λ Vᵀ (SVD):
//        R = L_s V Λ^{−1/2}, R⁻¹ = Λ^{−1/2} Uᵀ L_zᵀ,  W(X) = Rᵀ X R,  Wᵀ(X) = R X Rᵀ,
//        so that W(Z) = W⁻ᵀ(S) = Λ (λ is diagonal in the scaled frame).
//
// All vectors have the full row count m; rows of the zero cone carry no scaling and every operator
// below writes 0 there.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace contactplan::opt {

class ConeSet {
 public:
  // `zero` and `nonnegative` rows, then one second-order cone per entry of `second_order` (its
  // dimension) and one PSD cone per entry of `psd` (its side p; p(p+1)/2 rows).
  void Init(int zero, int nonnegative, const std::vector<int>& second_order,
            const std::vector<int>& psd);

  int rows() const { return m_; }
  int zero_rows() const { return zero_; }
  int nonnegative_rows() const { return nonnegative_; }
  // ν: the degree of K (the number of "eigenvalues"), so that μ = sᵀz / ν on the central path.
  int degree() const { return degree_; }
  bool has_psd() const { return !psd_.empty(); }

  struct Block {
    int offset;  // First row.
    int dim;     // Rows.
    int side;    // p for a PSD cone, 0 otherwise.
  };
  const std::vector<Block>& second_order_blocks() const { return soc_; }
  const std::vector<Block>& psd_blocks() const { return psd_; }

  // e: the identity of the Jordan algebra (0 on zero-cone rows).
  void Identity(Eigen::VectorXd* e) const;
  // Smallest eigenvalue of u over all cones (+∞ when K has no nonzero cones).
  double MinEigenvalue(const Eigen::VectorXd& u) const;
  // u ← u + (target − λ_min(u))·e on each cone where λ_min(u) < threshold (the nonnegative orthant
  // counts as one cone); threshold ≤ target.
  void ShiftToInterior(Eigen::VectorXd* u, double threshold, double target) const;

  // DΠ_K*(v): Jacobian of the projection onto the dual cone (the zero cone's dual is R, Π =
  // identity) as a block-diagonal m×m matrix that stores every entry of each cone's block (a
  // pattern fixed by the cones: a D already holding it is refilled without allocation). R₊: 1 if
  // v_i > 0 else 0. Q: I if v ∈ Q, 0 if v ∈ −Q, else ½[1, ūᵀ; ū, (1 + v₀/‖v₁‖) I − (v₀/‖v₁‖) ūūᵀ]
  // (ū = v₁/‖v₁‖). S₊: with V = Q diag(θ) Qᵀ, dV ↦ Q (B ∘ (Qᵀ dV Q)) Qᵀ, B_ij = (θ_i⁺ − θ_j⁺)/(θ_i
  // − θ_j) (1 or 0 where θ_i = θ_j).
  void ProjectionJacobian(const Eigen::VectorXd& v, Eigen::SparseMatrix<double>* D) const;

  // Computes the NT scaling of (s, z); false if either is not strictly interior.
  bool UpdateScaling(const Eigen::VectorXd& s, const Eigen::VectorXd& z);
  const Eigen::VectorXd& lambda() const { return lambda_; }

  // out = W v, Wᵀ v, W⁻¹ v, W⁻ᵀ v, H v = WᵀW v, H⁻¹ v = W⁻¹W⁻ᵀ v. `out` must not alias `v`.
  void ApplyW(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;
  void ApplyWt(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;
  void ApplyWinv(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;
  void ApplyWinvT(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;
  void ApplyH(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;
  void ApplyHinv(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;

  // out = u ∘ v (the Jordan product); out = λ ∘ λ; out = λ \ r (solves λ ∘ out = r).
  void JordanProduct(const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                     Eigen::VectorXd* out) const;
  void LambdaSquared(Eigen::VectorXd* out) const;
  void LambdaDivide(const Eigen::VectorXd& r, Eigen::VectorXd* out) const;

  // Largest α ≤ alpha_max with λ + α d ∈ K, for a direction d in the scaled frame.
  double StepLength(const Eigen::VectorXd& d, double alpha_max) const;

  // G = W⁻ᵀ A_I for the rows I of the nonzero cones (A has m rows; G has m − z rows).
  void ScaleRowsWinvT(const Eigen::MatrixXd& A, Eigen::MatrixXd* G) const;
  // Dense H block (dim × dim, written into H of that size) of second-order cone `c` / PSD cone `c`
  // (indices into the block lists). Second order: H = η² W̄², W̄ = 2wwᵀ − J, evaluated as
  // η² (4‖w‖² wwᵀ − 2 w (Jw)ᵀ − 2 (Jw) wᵀ + I) (J² = I) without temporaries.
  void SecondOrderHBlock(int c, Eigen::Ref<Eigen::MatrixXd> H) const;
  void PsdHBlock(int c, Eigen::Ref<Eigen::MatrixXd> H) const;
  // H_ii of nonnegative row i (w_i²).
  double NonnegativeH(int i) const { return w_[i] * w_[i]; }
  // Second-order cone `c`: H⁻¹ = η⁻² (2 u uᵀ − J) with u = J w̄ (w̄ = 2 v₀ v − e from v of the
  // scaling above); writes u (dim values) and returns η⁻².
  double SecondOrderHinv(int c, double* u) const;
  // PSD cone `c`: T = R⁻ᵀ R⁻¹ = (R Rᵀ)⁻¹, so that H⁻¹(X) = T X T (p × p).
  const Eigen::MatrixXd& PsdHinvFactor(int c) const { return psd_scaling_[c].T; }

  // svec / smat for a side-p PSD cone (lower triangle by columns, off-diagonals scaled by √2).
  static void Smat(const double* v, int p, Eigen::MatrixXd* X);
  static void Svec(const Eigen::MatrixXd& X, double* v);

 private:
  enum class ScalingKind { kW, kWt, kWinv, kWinvT };
  void ApplyScaling(ScalingKind kind, const Eigen::VectorXd& v, Eigen::VectorXd* out) const;

  struct PsdScaling {
    Eigen::MatrixXd R, Rinv, Q, T, work1, work2, work3;  // Q = R Rᵀ, T = Q⁻¹ = R⁻ᵀ R⁻¹.
    Eigen::VectorXd lambda;
  };
  // Cones of side ≤ this use the Jacobi SVD in UpdateScaling, larger ones BDCSVD.
  static constexpr int kJacobiSvdMaxSide = 32;
  template <typename Svd>
  static bool SetNtScaling(const Svd& svd, const Eigen::MatrixXd& Ls, const Eigen::MatrixXd& Lz,
                           PsdScaling* sc);

  int m_ = 0, zero_ = 0, nonnegative_ = 0, degree_ = 0;
  std::vector<Block> soc_, psd_;
  Eigen::VectorXd w_;                    // R₊: √(s/z); Q: v (per cone, at the cone's rows).
  std::vector<double> eta_;              // Q: η per cone.
  std::vector<double> inv_eta_;          // Q: η⁻¹ per cone.
  std::vector<double> lambda_residual_;  // Q: λ₀² − ‖λ₁‖² per cone.
  mutable std::vector<PsdScaling> psd_scaling_;  // Work matrices are scratch for const methods.
  Eigen::VectorXd lambda_;
};

}  // namespace contactplan::opt
