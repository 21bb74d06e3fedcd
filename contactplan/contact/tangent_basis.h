// contactplan/contact/tangent_basis.h
//
// Tangent bases for a unit contact normal n (world frame). Both return t1, t2 such that
// (n, t1, t2) is right-handed and orthonormal:  n × t1 = t2,  t1 × t2 = n.
//
//   General:  t1 = (e × n) / ‖e × n‖,  t2 = n × t1,  e = the world axis least aligned with n
//             (smallest |n_k|, lowest k on ties), so ‖e × n‖ ≥ √(2/3).
//   Planar:   for a normal in the world x-y plane (|n_z| ≤ kInPlaneTolerance),
//             t1 = (ẑ × n) / ‖ẑ × n‖ = (−n_y, n_x, 0) / ‖(n_x, n_y)‖ (the in-plane tangent) and
//             t2 = n × t1 (= ẑ when n_z = 0). A normal out of the plane (e.g. an object resting on
//             a table in a planar-pushing scene, n = ẑ) gets the general basis instead, and the
//             caller is told so: such a contact has no in-plane tangent, and a planar simulator
//             must treat it separately (for planar joints its normal velocity nᵀ J_c v vanishes).
#pragma once

#include <Eigen/Core>

namespace contactplan::contact {

constexpr double kInPlaneTolerance = 1e-6;

void TangentBasis(const Eigen::Vector3d& n_W, Eigen::Vector3d* t1_W, Eigen::Vector3d* t2_W);

// Returns whether n_W is in the x-y plane (planar basis); otherwise fills the general basis.
bool PlanarTangentBasis(const Eigen::Vector3d& n_W, Eigen::Vector3d* t1_W, Eigen::Vector3d* t2_W);

}  // namespace contactplan::contact
