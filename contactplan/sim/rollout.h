// contactplan/sim/rollout.h
//
// Rollouts of the CQDC step: q_{k+1} = f(q_k, u_k), k = 0 … T−1, and batches of independent
// rollouts in parallel (TBB), one simulator per worker thread. A rollout stops at the first step
// that does not solve and reports it; batch results are identical for any thread count.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "contactplan/sim/cqdc.h"

namespace contactplan::sim {

struct RolloutResult {
  std::vector<Eigen::VectorXd> q;           // q_0 … q_K (K ≤ T: steps taken).
  std::vector<Eigen::VectorXd> u;           // Commands after clamping, u_0 … u_{K−1}.
  std::vector<Eigen::VectorXd> lambda;      // Impulses of each step taken.
  StepStatus status = StepStatus::kSolved;  // kSolved when all T steps solved.
  int failed_step = -1;                     // First step that did not solve, −1 if none.
};

// Rolls out `inputs` from q0 (inputs are validated as in CqdcSimulator::Step).
RolloutResult Rollout(CqdcSimulator* simulator, const Eigen::VectorXd& q0,
                      const std::vector<Eigen::VectorXd>& inputs);

// Independent rollouts (q0[i], inputs[i]) in parallel on up to `threads` threads (0: all cores),
// each thread with its own simulator built from (model, query, options). Each rollout starts cold
// (CqdcSimulator::ClearWarmStart; with options.warm_start its steps warm-start from one another):
// rollout i equals Rollout on a new simulator, bit for bit.
std::vector<RolloutResult> BatchRollout(std::shared_ptr<const model::Model> model,
                                        const CqdcOptions& options,
                                        const std::vector<Eigen::VectorXd>& q0,
                                        const std::vector<std::vector<Eigen::VectorXd>>& inputs,
                                        int threads = 0);

}  // namespace contactplan::sim
