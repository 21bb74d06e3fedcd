// contactplan/plan/local/local_plan.h
//
// One local planning job, as `contactplan plan` and Python's `contactplan.plan` run it: the task's
// planner options (planner_options.h), trajectory optimization from the task's start (trajopt.h)
// or MPC on the chosen plant (mpc.h), then the honest check: the plan's inputs executed from the
// start in MuJoCo and settled (validation.h). The job's success is the MuJoCo verdict, not the
// planner's own status.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "contactplan/model/model.h"
#include "contactplan/plan/local/goal.h"
#include "contactplan/plan/local/mpc.h"
#include "contactplan/plan/local/planner_options.h"
#include "contactplan/plan/local/trajopt.h"
#include "contactplan/plan/local/validation.h"

namespace contactplan::plan {

enum class PlannerKind { kMpc, kTrajopt };
// "mpc", "trajopt".
const char* ToString(PlannerKind kind);
// Inverse of ToString; throws io::InputError(field) for any other name.
PlannerKind ParsePlannerKind(const std::string& name, const std::string& field);

struct LocalPlanOptions {
  PlannerKind planner = PlannerKind::kMpc;
  PlannerOptions planner_options;  // Usually ParsePlannerOptions(task).
  double settle_time_s = 0.5;      // MuJoCo validation: hold the last command this long.
};

struct LocalPlan {
  explicit LocalPlan(ObjectGoal object_goal) : goal(std::move(object_goal)) {}

  PlannerKind planner = PlannerKind::kMpc;
  std::string status;  // The planner's status (ToString of TrajoptStatus or MpcStatus).
  ObjectGoal goal;
  std::vector<Eigen::VectorXd> u;  // The plan's inputs u_0 … u_{K−1}.
  // trajopt: its CQDC rollout q_0 … q_K; MPC: the plant's observations q_0 … q_K.
  std::vector<Eigen::VectorXd> q;
  // trajopt: the rollout again; MPC: q_0, then each step's one-step prediction.
  std::vector<Eigen::VectorXd> q_predicted;
  std::optional<TrajoptResult> trajopt;  // Set for the trajopt planner.
  std::optional<MpcResult> mpc;          // Set for MPC.
  Validation validation;
  double planning_time_s = 0.0;

  // Every trust-region iteration with the MPC step it belongs to (0 for trajopt).
  std::vector<std::pair<int, const TrajoptIteration*>> Iterations() const;
};

// Progress of long runs: called after every trajopt iteration (index = iteration, error = null)
// or every MPC step (index = step, error = the observed error).
using LocalPlanProgress = std::function<void(int index, double cost, const PoseError* error)>;

// Plans from the task's start and validates in MuJoCo. Throws io::InputError for a task without a
// usable goal or options out of range (settle_time_s as sim::CheckSettleTime, field
// "settle_time"); a planner that fails returns its status (validation then runs on whatever inputs
// it produced).
LocalPlan PlanLocally(std::shared_ptr<const model::Model> model, const LocalPlanOptions& options,
                      const LocalPlanProgress& progress = {});

}  // namespace contactplan::plan
