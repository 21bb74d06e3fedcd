// contactplan/sim/step_problem.h
//
// One quasi-dynamic step after the model has been evaluated at q (DESIGN.md, "The CQDC step"):
//
//   minimize_v  ½ vᵀ Q v − τᵀ v,
//
// v ∈ R^{n_v}, Q = blkdiag(ε M_o, h² K_r) symmetric positive definite, subject to one
// friction-cone constraint per contact candidate i = 0 … n_c − 1, in one of two forms:
//
//   icecream (second-order cone):  w_i = J_i v + e_i ∈ K = {w : w_0 ≥ ‖w_t‖},
//       J_i = [n_iᵀ J_c,i / μ_i ; T_iᵀ J_c,i],  e_i = [φ_i / (μ_i h) ; 0];
//   pyramid (polyhedral):  G_ij v ≤ e_ij,  j = 0 … n_d − 1,
//       G_ij = −(n_i + μ_i d_ij)ᵀ J_c,i,  e_ij = φ_i / h,
//       d_ij ∈ {+t_i1, −t_i1, +t_i2, −t_i2}.
//
// Both forms derive from the same stored data: per contact the contact Jacobian in the
// contact frame, normal row first,
//
//   Jc_i = [n_iᵀ J_c,i ; t_i1ᵀ J_c,i ; t_i2ᵀ J_c,i]   ((1 + d) × n_v),
//
// with d = 1 tangent for planar systems (n_d = 2) and d = 2 in 3D (n_d = 4); J_c,i is the
// Jacobian of the relative translational velocity of the two contact points. With the
// contact-frame velocity u_i = Jc_i v + [φ_i / h; 0] (normal gap rate, tangential velocity)
// the icecream constraint reads u_in ≥ μ_i ‖u_it‖ and the pyramid one
// u_in + μ_i d_ijᵀ u_it ≥ 0 for all j (the box ‖u_it‖_∞ ≤ u_in / μ_i); for d = 1 the two
// are the same set.
//
// Contact impulses. Stationarity of either form reads Q v − τ = Σ_i Jc_iᵀ f_i, where
// f_i = [f_in; f_it] is the impulse in the contact frame (the physical force is
// (n_i f_in + T_i f_it) / h). The cone coordinates of the icecream dual are
// λ_i = [μ_i f_in ; f_it] ∈ K, so that Q v − τ = Σ_i J_iᵀ λ_i; every contactplan step
// solver reports λ in these coordinates, for either constraint form.
#pragma once

#include <Eigen/Core>

namespace contactplan::sim {

// Which friction-cone form the step imposes.
enum class ConeModel {
  kIcecream,  // Second-order (Lorentz) cone per contact.
  kPyramid,   // n_d = 2 d halfspaces per contact (exact for d = 1).
};

struct StepProblem {
  Eigen::MatrixXd Q;    // n_v × n_v, symmetric positive definite.
  Eigen::VectorXd tau;  // n_v: τ = [h τ_ext,o ; h (K_r (u − q_r) + τ_ext,r)].
  int tangent_dim = 2;  // d: 1 for planar systems, 2 in 3D.
  // n_c (1 + d) × n_v: the contact-frame Jacobians Jc_i stacked, contact i in rows (1 + d) i … .
  Eigen::MatrixXd Jc;
  Eigen::VectorXd phi;  // n_c signed distances φ_i (negative: penetration).
  Eigen::VectorXd mu;   // n_c friction coefficients μ_i > 0.
  double h = 0.0;       // Time step (s), > 0.

  int num_velocities() const { return static_cast<int>(tau.size()); }
  int num_contacts() const { return static_cast<int>(phi.size()); }
  int rows_per_contact() const { return 1 + tangent_dim; }
  int num_pyramid_edges() const { return 2 * tangent_dim; }  // n_d.
};

// Throws io::InputError (field named "Q", "tau", "Jc", "phi", "mu", "h" or "tangent_dim") unless
// the sizes agree, every entry is finite, Q is symmetric (to Eigen's dummy precision, relative),
// μ_i > 0, h > 0 and d ∈ {1, 2}. Positive definiteness of Q is checked by the solvers. With
// `check_entries` false the entries of τ, Q, Jc and φ are not scanned (finite, Q symmetric): for
// callers that build them from validated inputs (BarrierOptions::check_entries).
void ValidateStepProblem(const StepProblem& problem, bool check_entries = true);

// The icecream form stacked over contacts: J (n_c (1 + d) × n_v, block i = J_i) and e (block i =
// e_i).
void BuildIcecreamCones(const StepProblem& problem, Eigen::MatrixXd* J, Eigen::VectorXd* e);

// The pyramid form stacked over contacts: G (n_c n_d × n_v) and e (n_c n_d); the rows of contact i
// are n_d i … n_d i + n_d − 1 with edges ordered d_i0 = +t_i1, d_i1 = −t_i1, d_i2 = +t_i2, d_i3 =
// −t_i2.
void BuildPyramidRows(const StepProblem& problem, Eigen::MatrixXd* G, Eigen::VectorXd* e);

}  // namespace contactplan::sim
