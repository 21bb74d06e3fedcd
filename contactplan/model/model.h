// contactplan/model/model.h
//
// The immutable Model of a task: the MuJoCo model (geometry, kinematics, inertia) plus the split of
// the generalized coordinates into objects and robot,
//
//   q = (q_o, q_r),   v = (v_o, v_r),
//
// objects first in the order the task lists them, then robot joints in task order. A free object
// contributes q = (p_WB, quat_WB) ∈ R³ × S³ (7 coordinates, w first) and v = (v_WB, ω_B) (6: linear
// velocity in the world frame, angular velocity in the body frame, MuJoCo's convention); a planar
// object contributes q = v-coordinates (x, y, θ) from a slide-x, slide-y, hinge-z joint triple;
// each robot joint (hinge or slide) one coordinate. Integration q ⊕ v dt moves positions linearly
// and quaternions by quat ⊗ exp(ω dt / 2), renormalized.
//
// A Model is shared read-only across threads; mutable state lives in a Data (one per thread).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "contactplan/model/task.h"

namespace contactplan::model {

enum class ObjectKind { kFree, kPlanar };

struct ObjectInfo {
  std::string body;
  int body_id = -1;
  ObjectKind kind = ObjectKind::kFree;
  int q_index = 0;    // First coordinate in q.
  int v_index = 0;    // First coordinate in v.
  int nq = 0;         // 7 (free) or 3 (planar).
  int nv = 0;         // 6 (free) or 3 (planar).
  double mass = 0.0;  // Mass of the body subtree moved by the object's joints [kg].
};

// One object's blocks of the integration Jacobians (Model::ObjectJacobians): rows q_index … and
// columns q_index … (D_q), v_index … (D_v, E); rows v_index …, columns q_index … (E⁺). A free
// object fills them whole (7 × 7, 7 × 6, 7 × 6, 6 × 7), a planar one their leading 3 × 3.
struct ObjectJacobianBlocks {
  Eigen::Matrix<double, 7, 7> D_q;    // ∂(q ⊕ v dt)/∂q.
  Eigen::Matrix<double, 7, 6> D_v;    // ∂(q ⊕ v dt)/∂v.
  Eigen::Matrix<double, 7, 6> E;      // ∂(q ⊕ v dt)/∂(v dt) at v = 0.
  Eigen::Matrix<double, 6, 7> E_inv;  // E⁺, the left inverse of E on unit quaternions.
};

struct RobotJointInfo {
  std::string name;
  int joint_id = -1;
  int q_index = 0;         // Coordinate in q: nq_o + k for robot joint k (its v is nv_o + k).
  double stiffness = 0.0;  // K_r entry.
  bool limited = false;
  double lower = 0.0, upper = 0.0;
};

class Model {
 public:
  // Loads the task's MJCF/URDF through MuJoCo (model/mjcf_compat.h maps what MuJoCo 2.2.2 rejects)
  // and resolves every name; throws io::InputError naming the task file and field on any mismatch.
  static std::shared_ptr<const Model> Load(const TaskSpec& task);

  ~Model();
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  const mjModel* mj() const { return mj_; }
  const TaskSpec& task() const { return task_; }

  int nq() const { return nq_o_ + nq_r(); }
  int nv() const { return nv_o_ + nq_r(); }
  int nq_o() const { return nq_o_; }
  int nv_o() const { return nv_o_; }
  int nq_r() const { return static_cast<int>(robot_.size()); }
  const std::vector<ObjectInfo>& objects() const { return objects_; }
  const std::vector<RobotJointInfo>& robot_joints() const { return robot_; }
  const ObjectInfo* FindObject(const std::string& body) const;

  // Diagonal of K_r (n_r).
  const Eigen::VectorXd& K_r() const { return K_r_; }
  // Gravity in the world frame [m/s²] (the task's sim.gravity, else the model's).
  const Eigen::Vector3d& gravity() const { return gravity_; }
  // The task's start configuration (the model's qpos0 where the task is silent).
  const Eigen::VectorXd& q_start() const { return q_start_; }
  // Hold-still command for q_start: u = q_r.
  Eigen::VectorXd u_start() const { return q_start_.tail(nq_r()); }

  // MuJoCo index maps: qpos address of q[i], dof address of v[j].
  const std::vector<int>& q_to_qpos() const { return q_to_qpos_; }
  const std::vector<int>& v_to_dof() const { return v_to_dof_; }

  // Writes q into a full MuJoCo qpos (joints outside the task keep qpos0; there are none after
  // Load).
  void ToQpos(const Eigen::Ref<const Eigen::VectorXd>& q, double* qpos) const;
  void FromQpos(const double* qpos, Eigen::Ref<Eigen::VectorXd> q) const;

  // q_next = q ⊕ v dt (see header comment). q_next may alias q.
  void Integrate(const Eigen::Ref<const Eigen::VectorXd>& q,
                 const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                 Eigen::Ref<Eigen::VectorXd> q_next) const;
  // Jacobians of q_next = q ⊕ v dt: D_q = ∂q_next/∂q (nq×nq, quaternion blocks for unit
  // quaternions: right multiplication by exp(ω dt/2)) and D_v = ∂q_next/∂v (nq×nv, through the
  // exponential map).
  void IntegrateJacobians(const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                          Eigen::Ref<Eigen::MatrixXd> D_q, Eigen::Ref<Eigen::MatrixXd> D_v) const;
  // E⁺(q) (nv×nq): the left inverse of E(q) on unit quaternions (2 Gᵀ per quaternion block), so
  // that E⁺ dq is the velocity-space tangent of a configuration change dq.
  void ConfigurationJacobianInverse(const Eigen::Ref<const Eigen::VectorXd>& q,
                                    Eigen::Ref<Eigen::MatrixXd> E_inv) const;
  // The blocks of D_q, D_v (IntegrateJacobians), E (ConfigurationJacobian) and E⁺
  // (ConfigurationJacobianInverse) that belong to `object`, the only ones that differ from the
  // robot's D_q = E = E⁺ = I, D_v = dt I (all four are block diagonal, one block per object).
  void ObjectJacobians(const ObjectInfo& object, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& v, double dt,
                       ObjectJacobianBlocks* blocks) const;
  // Normalizes the quaternion of every free object in q.
  void NormalizeQuaternions(Eigen::Ref<Eigen::VectorXd> q) const;
  // E(q) = ∂(q ⊕ v dt)/∂(v dt) at v = 0 (nq×nv): identity except ½ quat ⊗ [0; I] per free object.
  void ConfigurationJacobian(const Eigen::Ref<const Eigen::VectorXd>& q,
                             Eigen::Ref<Eigen::MatrixXd> E) const;
  // Throws io::InputError(field) unless q has nq finite entries (and unit-norm-able quaternions).
  void CheckConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q,
                          const std::string& field) const;
  // Throws io::InputError(field) unless u has nq_r finite entries.
  void CheckCommand(const Eigen::Ref<const Eigen::VectorXd>& u, const std::string& field) const;
  // u clamped to the robot joint limits.
  void ClampCommand(Eigen::Ref<Eigen::VectorXd> u) const;

  // Name of the object or robot coordinate q[i] ("ball.x", "ball.qw", "finger_1_joint").
  std::string CoordinateName(int i) const;

 private:
  Model() = default;

  mjModel* mj_ = nullptr;
  TaskSpec task_;
  std::vector<ObjectInfo> objects_;
  std::vector<RobotJointInfo> robot_;
  int nq_o_ = 0, nv_o_ = 0;
  Eigen::VectorXd K_r_;
  Eigen::Vector3d gravity_;
  Eigen::VectorXd q_start_;
  std::vector<int> q_to_qpos_, v_to_dof_;
};

// Per-thread mutable state: MuJoCo's mjData evaluated at a configuration q.
class Data {
 public:
  explicit Data(std::shared_ptr<const Model> model);
  ~Data();
  Data(const Data&) = delete;
  Data& operator=(const Data&) = delete;

  // Runs MuJoCo's position stage at q: mj_kinematics, mj_comPos, mj_crb (composite inertia for M).
  void SetConfiguration(const Eigen::Ref<const Eigen::VectorXd>& q);
  // Leading n × n block of the mass matrix at the last configuration, in contactplan's v ordering
  // (n = M.rows() = M.cols() ≤ nv; nv for the whole matrix).
  void MassMatrix(Eigen::Ref<Eigen::MatrixXd> M) const;

  const Model& model() const { return *model_; }
  const std::shared_ptr<const Model>& model_ptr() const { return model_; }
  mjData* mj() { return d_; }
  const mjData* mj() const { return d_; }

 private:
  std::shared_ptr<const Model> model_;
  mjData* d_ = nullptr;
  std::vector<int> dof_to_v_;  // MuJoCo dof → contactplan v index (nv when it has none).
};

}  // namespace contactplan::model
