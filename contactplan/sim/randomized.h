// contactplan/sim/randomized.h
//
// Randomized smoothing of the CQDC step (DESIGN.md; REFERENCES.md §1):
//
//   f_ρ(q, u) = E_w[ f(q, u + w) ],   λ_ρ(q, u) = E_w[ λ(q, u + w) ],   w ~ N(0, σ² I),
//
// estimated from N samples w_1 … w_N of the sampled simulator (by default the exact step):
//
//   f_ρ ≈ (1/N) Σ_k f(q, u + w_k),
//   first order:  B_ρ ≈ (1/N) Σ_k ∂f/∂u (q, u + w_k)       (mean of the samples' exact gradients),
//   zeroth order: [f̂ B̂] = argmin Σ_k ‖f(q, u + w_k) − f̂ − B̂ w_k‖²   (least squares on samples),
//
// and the same for λ. Samples run in parallel (TBB), one simulator per worker thread. Sample k
// draws w_k from its own generator seeded by (seed, k), and the sums are taken in sample order, so
// the estimates are bit-identical for a given seed and any thread count. Samples whose step does
// not solve are left out and counted.
#pragma once

#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_arena.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>

#include "contactplan/sim/cqdc.h"

namespace contactplan::sim {

enum class GradientEstimator { kFirstOrder, kZerothOrder };

struct RandomizedOptions {
  int samples = 100;   // N ≥ 1 (zeroth order needs N > n_r + 1).
  double sigma = 0.1;  // σ > 0 of the command perturbation.
  uint64_t seed = 0;
  int threads = 0;  // Worker threads; 0: all cores.
  GradientEstimator estimator = GradientEstimator::kFirstOrder;
};

struct RandomizedResult {
  Eigen::VectorXd q_next;      // f_ρ.
  Eigen::MatrixXd B;           // B_ρ (n_q × n_r).
  Eigen::VectorXd lambda;      // λ_ρ.
  Eigen::MatrixXd dlambda_du;  // ∂λ_ρ/∂u.
  // Samples in the estimates: those whose step solved with finite outputs (and derivatives, for
  // first order). 0, with the estimates empty, when none did or, zeroth order, fewer than the
  // n_r + 1 that the fit needs.
  int used_samples = 0;
  int failed_samples = 0;  // Samples whose step did not solve or had non-finite outputs.
};

class RandomizedSmoother {
 public:
  // `options` configures the sampled simulator (usually mode = kExact); warm_start is ignored.
  RandomizedSmoother(std::shared_ptr<const model::Model> model, const CqdcOptions& options);

  // Throws io::InputError for invalid q, u or options (samples < 1, σ ≤ 0, too few samples for the
  // zeroth-order fit); the result has used_samples = 0 and empty estimates when no sample solved,
  // or (zeroth order) fewer than n_r + 1 did.
  RandomizedResult Smooth(const Eigen::VectorXd& q, const Eigen::VectorXd& u,
                          const RandomizedOptions& options);

 private:
  std::shared_ptr<const model::Model> model_;
  std::shared_ptr<const contact::ContactQuery> query_;
  CqdcOptions options_;
  tbb::enumerable_thread_specific<std::unique_ptr<CqdcSimulator>> simulators_;
  // The arena of the last thread count asked for, kept across calls (starting one per call costs
  // as much as tens of samples on the small scenes).
  std::unique_ptr<tbb::task_arena> arena_;
  int arena_threads_ = -1;
};

}  // namespace contactplan::sim
