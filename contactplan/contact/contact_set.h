// contactplan/contact/contact_set.h
//
// Contact candidates between two geoms A and B at one configuration q (DESIGN.md, "The CQDC step").
//
// Convention: the unit normal n_W points from A to B; the witness points p_WA on A's surface and
// p_WB on B's surface satisfy
//
//   p_WB − p_WA = φ n_W,
//
// with φ the signed distance (φ > 0 a gap, φ < 0 a penetration of depth −φ). The contact Jacobian
// J_c (3 × n_v, columns in contactplan's v ordering, world frame) gives the relative translational
// velocity of the two witness points taken as material points of their bodies:
//
//   J_c v = v_WB(p_WB) − v_WA(p_WA),
//
// so nᵀ J_c v > 0 separates the geoms and φ(q ⊕ v dt) ≈ φ + dt nᵀ J_c v. The tangents t1_W, t2_W
// complete a right-handed orthonormal frame (n_W, t1_W, t2_W): n × t1 = t2
// (contact/tangent_basis.h). A simulator builds per contact  J_i = [nᵀ J_c / μ; t1ᵀ J_c; t2ᵀ J_c],
// e_i = [φ / (μ h), 0, 0].
//
// Which geom is A: each geom belongs to the environment, the robot or one object (see
// contact/contact_query.h); A is the lower-ranked side in  environment < robot < object 0 <
// object 1 < …  (task order), so B is an object whenever the pair involves one.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <vector>

namespace contactplan::contact {

enum class PairCategory {
  kObjectEnvironment,  // A: environment, B: object.
  kObjectRobot,        // A: robot, B: object.
  kObjectObject,       // A: the object listed first in the task, B: the other.
  kRobotEnvironment,   // A: environment, B: robot (only with contact.robot_environment).
};

const char* PairCategoryName(PairCategory category);

struct Contact {
  int geom_a = -1, geom_b = -1;      // MuJoCo geom ids.
  int body_a = -1, body_b = -1;      // MuJoCo body ids of the geoms.
  int object_a = -1, object_b = -1;  // Index into Model::objects(), −1 for robot or environment.
  PairCategory category = PairCategory::kObjectEnvironment;
  double phi = 0.0;                                // Signed distance φ [m], φ < δ.
  double mu = 0.0;                                 // Friction coefficient μ of the pair.
  Eigen::Vector3d p_WA = Eigen::Vector3d::Zero();  // Witness point on A.
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  // Witness point on B.
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();  // Unit normal, from A to B.
  Eigen::Vector3d t1_W = Eigen::Vector3d::UnitX();
  Eigen::Vector3d t2_W = Eigen::Vector3d::UnitY();
  // Planar tasks only: n_W lies in the world x-y plane (|n_z| ≤ kInPlaneTolerance), t1_W is the
  // in-plane tangent ẑ × n / ‖ẑ × n‖ and t2_W = n × t1 (≈ ẑ). False for every contact of a
  // non-planar task.
  bool in_plane = false;
  // 3 × n_v; meaningful only when ContactSet::has_jacobian().
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_c;
};

// The candidates found by ContactQuery::Compute, plus the scratch memory Compute needs (one
// ContactSet per thread). Storage is kept across calls: once a set has held N contacts, computing
// up to N contacts again allocates nothing.
class ContactSet {
 public:
  int size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const Contact& operator[](int i) const { return contacts_[static_cast<size_t>(i)]; }
  const Contact* begin() const { return contacts_.data(); }
  const Contact* end() const { return contacts_.data() + size_; }
  // Whether the last Compute filled J_c.
  bool has_jacobian() const { return has_jacobian_; }

 private:
  friend class ContactQuery;

  // Returns the next entry, reusing a pooled one (and its J_c storage) when available.
  Contact& Append();

  std::vector<Contact> contacts_;  // Pool; entries [size_, contacts_.size()) are stale.
  int size_ = 0;
  bool has_jacobian_ = false;
  std::vector<mjContact> narrow_phase_;  // mjMAXCONPAIR entries for one collision-function call.
  std::vector<mjtNum> jacp_a_, jacp_b_;  // 3 × nv (MuJoCo dof order) point Jacobians.
};

}  // namespace contactplan::contact
