#include "contactplan/plan/local/validation.h"

#include <utility>

namespace contactplan::plan {

Validation ValidateInMujoco(std::shared_ptr<const model::Model> model, const ObjectGoal& goal,
                            const Eigen::VectorXd& q0, const std::vector<Eigen::VectorXd>& inputs,
                            double settle_time_s) {
  sim::PlantOptions options;
  options.settle_time = settle_time_s;
  sim::MujocoPlant plant(std::move(model), options);
  sim::PlantResult executed = plant.Execute(q0, inputs);
  Validation validation;
  validation.plant_status = executed.status;
  validation.settle_time_s = settle_time_s;
  validation.wall_time_s = executed.wall_time_s;
  validation.q = std::move(executed.q);
  if (!validation.q.empty()) validation.error = goal.Error(validation.q.back());
  validation.success = executed.status == sim::PlantStatus::kOk && !validation.q.empty() &&
                       goal.Reached(validation.q.back());
  return validation;
}

}  // namespace contactplan::plan
