// apps/bench_sim.h — `contactplan bench sim`: the CQDC step beside MuJoCo on every benchmark scene,
// in one run on one machine.
//
// Per scene, at the task's start configuration with a command that presses the robot into its
// contacts (u = q_r ± 0.02 per joint, clamped), the time of one call of:
//   smoothed_step               the barrier-smoothed step (task κ), no derivatives;
//   smoothed_step_derivatives   the same plus A = ∂q+/∂q, B = ∂q+/∂u and ∂λ/∂u;
//   exact_step                  the exact SOCP step through the conic solver;
//   mujoco_step                 mj_step on the same model and state (position actuators at u);
//   mujoco_transition_fd        mjd_transitionFD (forward differences, ε = 1e-6) at that state;
// and for randomized smoothing with 100 samples, the time on 1 and 2 threads. Each row: the median
// and 90th percentile over repeated calls; the summary gives the ratios the targets are set on.
#pragma once

#include <string>
#include <vector>

namespace contactplan::cli {

struct SimBenchOptions {
  bool json = false;
  std::string tasks_dir;            // Directory of the task files (default: the repository's).
  std::vector<std::string> scenes;  // Task names; empty: every task in tasks_dir.
  double seconds_per_case = 0.3;    // Timing budget per case (at least min_runs calls).
  int min_runs = 20;
};

// Prints the rows; returns 0 when every step solved, 1 otherwise.
int RunSimBench(const SimBenchOptions& options);

}  // namespace contactplan::cli
