// apps/bench_mpc.h — `contactplan bench mpc`: MPC on a goal set, executed in MuJoCo, for each local
// model (the motion set and its ablations), same goals.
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
  bool json = false;
};

int RunMpcBench(const MpcBenchOptions& options);

}  // namespace contactplan::cli
