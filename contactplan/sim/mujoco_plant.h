// contactplan/sim/mujoco_plant.h
//
// The "truth" plant: executes a sequence of robot joint commands u_0 … u_{T−1} (one per CQDC step
// h) in MuJoCo's second-order dynamics. Robot joints are driven by their MJCF <position> actuators
// with the gain set to the task's stiffness, kp = K_r (bias −K_r q, the MJCF's kv kept), so that
// the plant and the CQDC model share the controller. Within step k the actuator reference moves
// linearly from u_{k−1} to u_k over the MuJoCo substeps (u_{−1} = q_r(0)), then holds; the state
// starts at rest at q_0. The robot joints are gravity-compensated (qfrc_applied = qfrc_bias on
// their dofs), as the CQDC model assumes. The result samples q at every step boundary t = k h.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "contactplan/io/clock.h"
#include "contactplan/model/model.h"

namespace contactplan::sim {

// The longest settle time [s] the CLI (`plan --settle`) and the Python bindings accept.
inline constexpr int kMaxSettleTimeS = 60;

// Throws io::InputError(field, …) unless 0 <= seconds <= kMaxSettleTimeS (so NaN and infinity
// too): the front ends' check of a settle time before they plan or execute.
void CheckSettleTime(double seconds, const std::string& field);

struct PlantOptions {
  double timestep = 0.0;     // MuJoCo step [s]; 0 keeps the MJCF's <option timestep>.
  double settle_time = 0.0;  // Extra time holding the last command before the final sample [s].
  // Time limit for one execution, the settle included, and for one Hold.
  double max_wall_time_s = 60.0;
};

enum class PlantStatus { kOk, kDiverged, kTimeLimit };
const char* ToString(PlantStatus status);

struct PlantResult {
  PlantStatus status = PlantStatus::kOk;
  std::vector<Eigen::VectorXd> q;  // q at t = k h, k = 0 … T (plus the settled state when asked).
  int mujoco_steps = 0;
  double wall_time_s = 0.0;
};

class MujocoPlant {
 public:
  // Copies the model's mjModel and sets kp = K_r on each robot joint's position actuator; throws
  // io::InputError(task file, "robot.joints[i]") when a robot joint has no position actuator.
  MujocoPlant(std::shared_ptr<const model::Model> model, const PlantOptions& options = {});
  ~MujocoPlant();
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  // Executes `u` (each of length nq_r) from q0 at rest; inputs, settle_time included (as for
  // Hold), are checked before any step (exit-2 errors). Equivalent to Reset(q0), Advance(u_k) for
  // every k, then Hold(settle_time), with one max_wall_time_s for all of it: the status is
  // kTimeLimit, and q ends at the last sample taken, once it is spent.
  PlantResult Execute(const Eigen::VectorXd& q0, const std::vector<Eigen::VectorXd>& u);

  // Step-by-step execution (closed loop): Reset puts the plant at rest at q0 with the command
  // q_r(0); Advance ramps the command from the previous one to u over one step h and writes the
  // configuration at the step's end to q; Hold keeps the last command for `seconds` and writes the
  // configuration at its end to q. Both return kDiverged on a non-finite state (the plant then
  // needs a Reset). Hold throws io::InputError naming "settle_time" unless `seconds` is finite,
  // >= 0 and at most INT_MAX MuJoCo steps, and returns kTimeLimit, q not written, when it has run
  // max_wall_time_s of wall time.
  void Reset(const Eigen::VectorXd& q0);
  PlantStatus Advance(const Eigen::VectorXd& u, Eigen::VectorXd* q);
  PlantStatus Hold(double seconds, Eigen::VectorXd* q);

  const mjModel* mj() const { return m_; }
  int substeps() const { return substeps_; }

 private:
  std::shared_ptr<const model::Model> model_;
  PlantOptions options_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  // Runs `substeps` MuJoCo steps with the command moving linearly from u_prev_ to u_next (ramp) or
  // held at u_next; false on a non-finite state.
  bool StepTo(const Eigen::VectorXd& u_next, int substeps, bool ramp);
  // The MuJoCo step count of a hold of `seconds`; throws io::InputError("settle_time") as Hold.
  int HoldSteps(double seconds) const;
  // Hold's stepping: `steps` MuJoCo steps at the last command, in chunks of one step h, stopping
  // with kTimeLimit once more than max_wall_time_s has passed since `start`.
  PlantStatus HoldFor(int steps, io::Clock::time_point start, Eigen::VectorXd* q);

  std::vector<int> actuator_;  // Actuator of each robot joint.
  int substeps_ = 1;
  Eigen::VectorXd u_prev_;  // The command at the end of the last step.
  int mujoco_steps_ = 0;    // Since the last Reset.
};

}  // namespace contactplan::sim
