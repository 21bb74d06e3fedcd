// apps/bench_mpc.h — `contactplan bench mpc`: MPC on a goal set, executed in MuJoCo, for each local
// model (the motion set and its ablations), same goals.
//
// Row per model (`task`: the task's name, `goal_set`: the goal-set file's): `success_rate` is the
// MuJoCo validation's (the executed inputs from the start, then the settle time; validation.h),
// `plant_success_rate` the share of runs whose MPC held the goal on its own plant
// (MpcStatus::kGoalReached). With `--plant mujoco` (the default, the plant the benchmark reports
// on) both judge the same MuJoCo execution; with `--plant cqdc` the second tells whether the
// planner reaches the goal in its own model, the first whether those inputs also work in MuJoCo.
// Per goal, stderr gets the outcome and a `contactplan plan` command that repeats that run.
// `--runs-out FILE` also writes every run (goal and model) to FILE (atomically, once all models
// have run; docs/result-format.md, "Benchmark runs"), with the goal's distance from the start, so
// that success can be read against how far each goal lies.
#pragma once

#include <string>
#include <vector>

namespace contactplan::cli {

struct MpcBenchOptions {
  std::string task;       // Task name (tasks/goals/<task>.yaml) or a goal-set file.
  std::string goals_dir;  // Directory of goal-set files.
  int goals = 100;
  int seed = 0;
  std::vector<std::string> models;     // Empty: all four.
  std::vector<std::string> overrides;  // --set on the task.
  std::string plant = "mujoco";        // MPC plant: mujoco or cqdc.
  std::string runs_out;                // Empty: no per-run file.
  bool json = false;
};

int RunMpcBench(const MpcBenchOptions& options);

}  // namespace contactplan::cli
