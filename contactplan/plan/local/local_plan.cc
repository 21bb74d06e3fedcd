#include "contactplan/plan/local/local_plan.h"

#include <utility>

#include "contactplan/io/error.h"
#include "contactplan/sim/mujoco_plant.h"

namespace contactplan::plan {

const char* ToString(PlannerKind kind) { return kind == PlannerKind::kMpc ? "mpc" : "trajopt"; }

PlannerKind ParsePlannerKind(const std::string& name, const std::string& field) {
  if (name == "mpc") return PlannerKind::kMpc;
  if (name == "trajopt") return PlannerKind::kTrajopt;
  throw io::InputError("", field, "mpc or trajopt (got '" + name + "')");
}

std::vector<std::pair<int, const TrajoptIteration*>> LocalPlan::Iterations() const {
  std::vector<std::pair<int, const TrajoptIteration*>> all;
  if (trajopt) {
    for (const TrajoptIteration& it : trajopt->iterations) all.emplace_back(0, &it);
  }
  if (mpc) {
    for (size_t k = 0; k < mpc->steps.size(); ++k) {
      for (const TrajoptIteration& it : mpc->steps[k].iterations) {
        all.emplace_back(static_cast<int>(k), &it);
      }
    }
  }
  return all;
}

LocalPlan PlanLocally(std::shared_ptr<const model::Model> model, const LocalPlanOptions& options,
                      const LocalPlanProgress& progress) {
  sim::CheckSettleTime(options.settle_time_s, "settle_time");
  const Eigen::VectorXd q0 = model->q_start();
  if (options.planner == PlannerKind::kTrajopt) {
    TrajectoryOptimizer optimizer(model, options.planner_options.trajopt);
    LocalPlan plan(optimizer.goal());
    plan.planner = PlannerKind::kTrajopt;
    if (progress) {
      optimizer.SetProgress([&](int i, const TrajoptIteration& it, double) {
        progress(i, it.accepted ? it.candidate_cost : it.cost, nullptr);
      });
    }
    plan.trajopt = optimizer.Solve(q0, model->u_start(), {});
    plan.status = ToString(plan.trajopt->status);
    plan.u = plan.trajopt->u;
    plan.q = plan.trajopt->q;
    plan.q_predicted = plan.trajopt->q;
    plan.planning_time_s = plan.trajopt->time_s;
    plan.validation = ValidateInMujoco(model, plan.goal, q0, plan.u, options.settle_time_s);
    return plan;
  }
  MpcController controller(model, options.planner_options.mpc);
  LocalPlan plan(controller.goal());
  plan.planner = PlannerKind::kMpc;
  MpcProgress step_progress;
  if (progress) {
    step_progress = [&](int k, const MpcStep& step, double) {
      progress(k, step.cost, &step.error);
    };
  }
  plan.mpc = controller.Run(q0, step_progress);
  plan.status = ToString(plan.mpc->status);
  plan.u = plan.mpc->u;
  plan.q = plan.mpc->q;
  plan.q_predicted.push_back(q0);
  for (const MpcStep& step : plan.mpc->steps) {
    if (step.q_predicted.size() > 0) plan.q_predicted.push_back(step.q_predicted);
  }
  plan.planning_time_s = plan.mpc->time_s;
  plan.validation = ValidateInMujoco(model, plan.goal, q0, plan.u, options.settle_time_s);
  return plan;
}

}  // namespace contactplan::plan
