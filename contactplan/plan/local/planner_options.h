// contactplan/plan/local/planner_options.h
//
// The local planners' options from a task file's `planner` section (docs/task-format.md keeps the
// section as written; this is where it is validated). Every key is optional:
//
//   planner:
//     model: motion_set          # motion_set | exact_taylor | smoothed_taylor | randomized
//     horizon: 10                # T
//     iterations: 20             # trajopt iterations (the `trajopt` planner)
//     iterations_per_step: 3     # trajopt iterations per MPC step
//     accepted_per_step: 0       # ...ending after this many accepted steps (0: no limit)
//     time_limit_s: 30           # one trajopt solve
//     trust_radius: 0.05         # initial ε; also min_trust_radius, max_trust_radius
//     accept_ratio: 0.1          # ρ = actual / predicted decrease needed to accept a step
//     cost_tolerance: 1e-3
//     running_weight: 0.1
//     input_weight: 1.0
//     proximal_weight: 0
//     max_command_offset: 0.03   # |u − q_r| per joint [rad or m]; 0: no limit
//     kappa_start: 0             # 0: the task's sim.kappa
//     kappa_end: 0               # 0: kappa_start (no annealing)
//     kappa_iterations: 0        # 0: iterations
//     solver_tolerance: 1e-8     # conic subproblem: gap and feasibility tolerances; its KKT
//                                #   solves are refined to 1e-3 of this (relative residual)
//     warm_start: true           # subproblem solves start from the previous solution
//     steps: 40                  # MPC steps
//     mpc_time_limit_s: 120
//     goal_hold_steps: 3         # MPC stops once the goal is held this many observations
//     stop_tolerance_scale: 1    # ...within this fraction of its tolerances, (0, 1]
//     plant: mujoco              # mujoco | cqdc
//
// Randomized smoothing takes σ and the sample count from the task's sim section and its seed from
// the task's seed.
#pragma once

#include "contactplan/model/task.h"
#include "contactplan/plan/local/mpc.h"
#include "contactplan/plan/local/trajopt.h"

namespace contactplan::plan {

struct PlannerOptions {
  TrajoptOptions trajopt;  // For the trajopt planner (iterations).
  MpcOptions mpc;          // For MPC (its trajopt uses iterations_per_step).
};

// Throws io::InputError(task file, "planner.<key>", expected, line) for an unknown key or a value
// of the wrong type or range.
PlannerOptions ParsePlannerOptions(const model::TaskSpec& task);

}  // namespace contactplan::plan
