#include "contactplan/sim/rollout.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "contactplan/io/error.h"

namespace contactplan::sim {

RolloutResult Rollout(CqdcSimulator* simulator, const Eigen::VectorXd& q0,
                      const std::vector<Eigen::VectorXd>& inputs) {
  RolloutResult result;
  result.q.push_back(q0);
  for (size_t k = 0; k < inputs.size(); ++k) {
    const StepResult& step = simulator->Step(result.q.back(), inputs[k]);
    if (step.status != StepStatus::kSolved) {
      result.status = step.status;
      result.failed_step = static_cast<int>(k);
      break;
    }
    result.u.push_back(step.u);
    result.lambda.push_back(step.lambda);
    result.q.push_back(step.q_next);
  }
  return result;
}

std::vector<RolloutResult> BatchRollout(std::shared_ptr<const model::Model> model,
                                        const CqdcOptions& options,
                                        const std::vector<Eigen::VectorXd>& q0,
                                        const std::vector<std::vector<Eigen::VectorXd>>& inputs,
                                        int threads) {
  if (q0.size() != inputs.size()) {
    throw io::InputError("", "inputs", "expected one input sequence per start configuration");
  }
  const auto query = std::make_shared<const contact::ContactQuery>(model);
  tbb::enumerable_thread_specific<std::unique_ptr<CqdcSimulator>> simulators;
  std::vector<RolloutResult> results(q0.size());
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&]() {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, q0.size()),
                      [&](const tbb::blocked_range<size_t>& r) {
                        std::unique_ptr<CqdcSimulator>& simulator = simulators.local();
                        if (!simulator)
                          simulator = std::make_unique<CqdcSimulator>(model, query, options);
                        for (size_t i = r.begin(); i != r.end(); ++i) {
                          // Cold, so that rollout i does not depend on the rollouts that this
                          // thread ran before it (CqdcOptions::warm_start).
                          simulator->ClearWarmStart();
                          results[i] = Rollout(simulator.get(), q0[i], inputs[i]);
                        }
                      });
  });
  return results;
}

}  // namespace contactplan::sim
