// contactplan/plan/local/validation.h
//
// The honest check of a plan: its inputs u_0 … u_{K−1} executed from q_0 in MuJoCo's second-order
// dynamics (sim/mujoco_plant.h), then held for a settle time, and the final object pose compared
// with the goal's tolerances.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "contactplan/model/model.h"
#include "contactplan/plan/local/goal.h"
#include "contactplan/sim/mujoco_plant.h"

namespace contactplan::plan {

struct Validation {
  bool success = false;  // Plant ok and the settled object within both tolerances.
  sim::PlantStatus plant_status = sim::PlantStatus::kOk;
  PoseError error;                 // Of the settled final state.
  std::vector<Eigen::VectorXd> q;  // MuJoCo q at t = k h, k = 0 … K, then the settled state.
  double settle_time_s = 0.0;
  double wall_time_s = 0.0;
};

Validation ValidateInMujoco(std::shared_ptr<const model::Model> model, const ObjectGoal& goal,
                            const Eigen::VectorXd& q0, const std::vector<Eigen::VectorXd>& inputs,
                            double settle_time_s);

}  // namespace contactplan::plan
