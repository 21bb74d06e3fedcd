// apps/bench_sim.h — `contactplan bench sim`: the CQDC step beside MuJoCo on every benchmark scene,
// in one run on one machine.
//
// Per scene, at the task's start configuration with a command that presses the robot into its
// contacts (u = q_r ± 0.02 per joint, clamped), the time of one call of:
//   smoothed_step                   the barrier-smoothed step (task κ), no derivatives, cold: the
//                                   Newton solve starts from v = 0 or Q⁻¹τ (phase 1 if neither is
//                                   strictly feasible);
//   smoothed_step_derivatives       the same plus A = ∂q+/∂q, B = ∂q+/∂u and ∂λ/∂u, cold;
//   smoothed_step_warm              smoothed_step warm-started from the previous call's v*
//                                   (CqdcOptions::warm_start; the same state, so v* itself);
//   smoothed_step_derivatives_warm  smoothed_step_derivatives, warm;
//   exact_step                      the exact SOCP step through the conic solver;
//   mujoco_step                     mj_step on the same model and state (position actuators at
//                                   u), warm: qacc_warmstart is the previous identical call's;
//   mujoco_step_cold                the same with qacc_warmstart zeroed before every call;
//   mujoco_transition_fd            mjd_transitionFD (forward differences, ε = 1e-6) there;
// and for randomized smoothing with 100 samples, the time on 1 and 2 threads. Then the same
// smoothed_step_derivatives(_warm), mujoco_step and mujoco_transition_fd in the pressed state:
// MuJoCo run for kPressSeconds from the start under a squeezing command (every robot joint that
// moves a robot-object contact turned by kSqueeze to close it), so that MuJoCo has contacts to
// resolve (at the start the robot's are gaps within the detection distance); those rows say
// "state": "pressed" (the others "start") and mujoco_step's gives MuJoCo's contact count. Each
// row: the median and 90th percentile over repeated calls; step rows say `warm_start`,
// smoothed_step rows the Newton steps (`newton_iterations`, phase 1 included). The summary gives
// the ratios the targets are set on: smoothed_step_derivatives_over_mujoco_step (cold over warm,
// as reported before the cold and warm rows), the like-for-like
// smoothed_step_derivatives_over_mujoco_step_cold and
// smoothed_step_derivatives_warm_over_mujoco_step, and transition_fd_over_smoothed_step_derivatives
// (cold; _warm: over the warm step), and under "pressed" the warm and FD ratios of the pressed
// state. MuJoCo runs with the task's gravity (sim.gravity, as the MuJoCo plant does).
#pragma once

#include <string>
#include <vector>

namespace contactplan::cli {

struct SimBenchOptions {
  bool json = false;
  std::string tasks_dir;               // Directory of the task files (default: the repository's).
  std::vector<std::string> scenes;     // Task names; empty: every task in tasks_dir.
  std::vector<std::string> overrides;  // --set on every task (the cases keep their own mode).
  double seconds_per_case = 0.3;       // Timing budget per case (at least min_runs calls).
  int min_runs = 20;
};

// Prints the rows; returns 0 when every step solved, 1 otherwise.
int RunSimBench(const SimBenchOptions& options);

}  // namespace contactplan::cli
