#include "contactplan/plan/local/mpc.h"

#include <cmath>
#include <sstream>
#include <utility>

#include "contactplan/io/clock.h"
#include "contactplan/io/error.h"

namespace contactplan::plan {
namespace {

using io::Clock;
using io::SecondsSince;

}  // namespace

const char* ToString(PlantKind kind) { return kind == PlantKind::kCqdc ? "cqdc" : "mujoco"; }

PlantKind ParsePlantKind(const std::string& name, const std::string& field) {
  if (name == "cqdc") return PlantKind::kCqdc;
  if (name == "mujoco") return PlantKind::kMujoco;
  throw io::InputError("", field, "cqdc or mujoco (got '" + name + "')");
}

const char* ToString(MpcStatus status) {
  switch (status) {
    case MpcStatus::kGoalReached:
      return "goal_reached";
    case MpcStatus::kMaxSteps:
      return "max_steps";
    case MpcStatus::kTimeLimit:
      return "time_limit";
    case MpcStatus::kPlantFailed:
      return "plant_failed";
    case MpcStatus::kPlannerFailed:
      return "planner_failed";
  }
  return "unknown";
}

std::string MpcResult::summary() const {
  std::ostringstream out;
  out << "mpc " << ToString(status) << " after " << u.size() << " steps: position error "
      << final_error.position_m << " m, orientation error " << final_error.orientation_deg
      << " deg, " << time_s << " s";
  return out.str();
}

void CheckMpcOptions(const MpcOptions& options) {
  CheckTrajoptOptions(options.trajopt);
  if (options.max_steps < 1) throw io::InputError("", "planner.steps", "an integer >= 1");
  if (options.goal_hold_steps < 1) {
    throw io::InputError("", "planner.goal_hold_steps", "an integer >= 1");
  }
  if (!(options.stop_tolerance_scale > 0 && options.stop_tolerance_scale <= 1)) {
    throw io::InputError("", "planner.stop_tolerance_scale", "a number in (0, 1]");
  }
  if (!(std::isfinite(options.time_limit_s) && options.time_limit_s > 0)) {
    throw io::InputError("", "planner.mpc_time_limit_s", "a finite time > 0");
  }
}

MpcController::MpcController(std::shared_ptr<const model::Model> model, const MpcOptions& options)
    : model_(std::move(model)),
      options_(options),
      optimizer_(model_, options.trajopt),
      plant_simulator_(model_, sim::CqdcOptions::FromTask(model_->task())) {
  CheckMpcOptions(options_);
  if (options_.plant == PlantKind::kMujoco) {
    mujoco_ = std::make_unique<sim::MujocoPlant>(model_, options_.plant_options);
  }
}

MpcResult MpcController::Run(const Eigen::VectorXd& q0_in, const MpcProgress& progress) {
  const Clock::time_point start = Clock::now();
  Eigen::VectorXd q = q0_in.size() == 0 ? model_->q_start() : q0_in;
  model_->CheckConfiguration(q, "q0");
  model_->NormalizeQuaternions(q);
  const Eigen::VectorXd q0 = q;
  MpcResult result;
  result.q.push_back(q);
  Eigen::VectorXd u_prev = q.tail(model_->nq_r());
  std::vector<Eigen::VectorXd> guess;
  result.status = MpcStatus::kMaxSteps;
  if (mujoco_) mujoco_->Reset(q0);
  int held = 0;  // Consecutive observations within tolerance.
  for (int k = 0; k < options_.max_steps; ++k) {
    held = optimizer_.goal().Reached(q, options_.stop_tolerance_scale) ? held + 1 : 0;
    if (options_.stop_at_goal && held >= options_.goal_hold_steps) {
      result.status = MpcStatus::kGoalReached;
      break;
    }
    if (SecondsSince(start) >= options_.time_limit_s) {
      result.status = MpcStatus::kTimeLimit;
      break;
    }
    const TrajoptResult plan = optimizer_.Solve(q, u_prev, guess);
    MpcStep step;
    step.q = q;
    step.error = optimizer_.goal().Error(q);
    step.trajopt_status = plan.status;
    step.trajopt_iterations = static_cast<int>(plan.iterations.size());
    step.cost = plan.cost;
    step.planning_time_s = plan.time_s;
    step.iterations = plan.iterations;
    if (plan.status == TrajoptStatus::kRolloutFailed || plan.u.empty()) {
      result.steps.push_back(std::move(step));
      result.status = MpcStatus::kPlannerFailed;
      break;
    }
    step.u = plan.u.front();
    step.q_predicted = plan.q[1];

    // Execute u_k on the plant and observe q_{k+1}.
    result.u.push_back(step.u);
    if (options_.plant == PlantKind::kCqdc) {
      const sim::StepResult& executed = plant_simulator_.Step(q, step.u);
      if (executed.status != sim::StepStatus::kSolved) {
        result.steps.push_back(std::move(step));
        result.status = MpcStatus::kPlantFailed;
        break;
      }
      q = executed.q_next;
    } else {
      if (mujoco_->Advance(step.u, &q) != sim::PlantStatus::kOk) {
        result.steps.push_back(std::move(step));
        result.status = MpcStatus::kPlantFailed;
        break;
      }
    }
    result.q.push_back(q);
    u_prev = step.u;
    guess.assign(plan.u.begin() + 1, plan.u.end());
    result.steps.push_back(std::move(step));
    if (progress) progress(k, result.steps.back(), SecondsSince(start));
  }
  held = optimizer_.goal().Reached(q, options_.stop_tolerance_scale) ? held + 1 : 0;
  if (result.status == MpcStatus::kMaxSteps && options_.stop_at_goal &&
      held >= options_.goal_hold_steps) {
    result.status = MpcStatus::kGoalReached;
  }
  result.final_error = optimizer_.goal().Error(q);
  result.time_s = SecondsSince(start);
  return result;
}

}  // namespace contactplan::plan
