// contactplan/plan/local/mpc.h
//
// Receding-horizon control on trajopt.h (DESIGN.md, "Local model and planning"): at step k, from
// the observed configuration q_k and the last applied command u_{k−1} (u_{−1} = q_r(0)),
//
//   u*_{k:k+T−1} = TrajectoryOptimizer::Solve(q_k, u_{k−1}, guess),
//   guess = (u*_{k} … u*_{k+T−1} of step k − 1 shifted by one, last entry repeated),
//
// the plant executes u*_k and the next step replans from what it observes. Plants: the task's CQDC
// step (the planner's own model, no model mismatch) or MuJoCo's second-order dynamics
// (sim/mujoco_plant.h), the honest check: MuJoCo runs on, step by step, and is observed at the step
// boundaries t = k h (the observation keeps configurations, as the quasi-dynamic model does, not
// velocities). Stops when the observed object has been within stop_tolerance_scale times the
// goal's tolerances at goal_hold_steps consecutive observations (so that it stays there once the
// last command is held), after max_steps, or at the time limit. A scale below 1 keeps regulating
// inside the task's tolerances: stopped at their edge, the final errors pile up just below them.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "contactplan/model/model.h"
#include "contactplan/plan/local/trajopt.h"
#include "contactplan/sim/mujoco_plant.h"

namespace contactplan::plan {

enum class PlantKind { kCqdc, kMujoco };
// "cqdc", "mujoco".
const char* ToString(PlantKind kind);
// Inverse of ToString; throws io::InputError(field) for any other name.
PlantKind ParsePlantKind(const std::string& name, const std::string& field);

struct MpcOptions {
  TrajoptOptions trajopt;             // Horizon, local model, trust region; iterations per step.
  int max_steps = 40;                 // Executed steps before kMaxSteps.
  double time_limit_s = 120.0;        // Wall time of one Run before kTimeLimit.
  bool stop_at_goal = true;           // Stop once the observed object is held within...
  double stop_tolerance_scale = 1.0;  // ...this fraction of the goal's tolerances (0, 1]...
  int goal_hold_steps = 3;            // ...at this many consecutive observations.
  PlantKind plant = PlantKind::kMujoco;
  sim::PlantOptions plant_options;  // MuJoCo plant (timestep, its own wall-time cap).
};

// CheckTrajoptOptions(options.trajopt), then the MPC's own options (same errors).
void CheckMpcOptions(const MpcOptions& options);

enum class MpcStatus {
  kGoalReached,    // The observed object was held within the stop tolerances.
  kMaxSteps,       // max_steps executed without reaching the goal.
  kTimeLimit,      // time_limit_s reached.
  kPlantFailed,    // The plant's step did not solve or MuJoCo diverged.
  kPlannerFailed,  // The optimizer's first rollout failed from the observed state.
};
// "goal_reached", "max_steps", "time_limit", "plant_failed", "planner_failed".
const char* ToString(MpcStatus status);

struct MpcStep {
  Eigen::VectorXd q;            // Observed q_k.
  Eigen::VectorXd u;            // Applied u_k.
  Eigen::VectorXd q_predicted;  // The plan's q_{k+1} (its first rollout step).
  TrajoptStatus trajopt_status = TrajoptStatus::kMaxIterations;
  int trajopt_iterations = 0;
  double cost = 0.0;  // The plan's J after optimization.
  double planning_time_s = 0.0;
  PoseError error;                           // Of q_k.
  std::vector<TrajoptIteration> iterations;  // The plan's trajopt iterations.
};

struct MpcResult {
  MpcStatus status = MpcStatus::kMaxSteps;
  std::vector<MpcStep> steps;
  std::vector<Eigen::VectorXd> q;  // Observed q_0 … q_K.
  std::vector<Eigen::VectorXd> u;  // Applied u_0 … u_{K−1}.
  PoseError final_error;           // Of q_K.
  double time_s = 0.0;

  std::string summary() const;
};

// Called after every executed step (for progress lines); may be empty.
using MpcProgress = std::function<void(int step, const MpcStep& info, double elapsed_s)>;

class MpcController {
 public:
  MpcController(std::shared_ptr<const model::Model> model, const MpcOptions& options);

  // Runs from q0 (the task's start when empty).
  MpcResult Run(const Eigen::VectorXd& q0, const MpcProgress& progress = {});

  const ObjectGoal& goal() const { return optimizer_.goal(); }

 private:
  std::shared_ptr<const model::Model> model_;
  MpcOptions options_;
  TrajectoryOptimizer optimizer_;
  sim::CqdcSimulator plant_simulator_;
  std::unique_ptr<sim::MujocoPlant> mujoco_;
};

}  // namespace contactplan::plan
