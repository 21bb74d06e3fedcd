#include "contactplan/sim/randomized.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/QR>
#include <random>
#include <vector>

#include "contactplan/io/error.h"

namespace contactplan::sim {
namespace {

// SplitMix64: decorrelates the per-sample seeds (seed, k).
uint64_t MixSeed(uint64_t seed, uint64_t k) {
  uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (k + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

struct Sample {
  bool ok = false;
  Eigen::VectorXd w, q_next, lambda;
  Eigen::MatrixXd B, dlambda_du;
};

}  // namespace

RandomizedSmoother::RandomizedSmoother(std::shared_ptr<const model::Model> model,
                                       const CqdcOptions& options)
    : model_(std::move(model)),
      query_(std::make_shared<const contact::ContactQuery>(model_)),
      options_(options) {
  // A sample's step must not depend on which samples its thread ran before.
  options_.warm_start = false;
}

RandomizedResult RandomizedSmoother::Smooth(const Eigen::VectorXd& q, const Eigen::VectorXd& u,
                                            const RandomizedOptions& options) {
  model_->CheckConfiguration(q, "q");
  model_->CheckCommand(u, "u");
  const int nr = model_->nq_r(), nq = model_->nq();
  if (options.samples < 1) throw io::InputError("", "samples", "expected an integer >= 1");
  if (!(options.sigma > 0.0) || !std::isfinite(options.sigma)) {
    throw io::InputError("", "sigma", "expected a finite number > 0");
  }
  const bool first_order = options.estimator == GradientEstimator::kFirstOrder;
  if (!first_order && options.samples <= nr + 1) {
    throw io::InputError(
        "", "samples",
        "the zeroth-order fit needs more than n_r + 1 = " + std::to_string(nr + 1) + " samples");
  }
  std::vector<Sample> samples(static_cast<size_t>(options.samples));
  if (!arena_ || arena_threads_ != options.threads) {
    const int concurrency = options.threads > 0 ? options.threads : tbb::task_arena::automatic;
    arena_ = std::make_unique<tbb::task_arena>(concurrency);
    arena_threads_ = options.threads;
  }
  arena_->execute([&]() {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, samples.size()),
                      [&](const tbb::blocked_range<size_t>& range) {
                        std::unique_ptr<CqdcSimulator>& simulator = simulators_.local();
                        if (!simulator) {
                          simulator = std::make_unique<CqdcSimulator>(model_, query_, options_);
                        }
                        for (size_t k = range.begin(); k != range.end(); ++k) {
                          Sample& sample = samples[k];
                          std::mt19937_64 generator(MixSeed(options.seed, k));
                          std::normal_distribution<double> normal(0.0, options.sigma);
                          sample.w.resize(nr);
                          for (int i = 0; i < nr; ++i) sample.w[i] = normal(generator);
                          const StepResult& step = simulator->Step(q, u + sample.w, first_order);
                          sample.ok =
                              step.status == StepStatus::kSolved &&
                              (!first_order || step.has_derivatives) && step.q_next.allFinite() &&
                              step.lambda.allFinite() &&
                              (!first_order || (step.B.allFinite() && step.dlambda_du.allFinite()));
                          if (!sample.ok) continue;
                          sample.q_next = step.q_next;
                          sample.lambda = step.lambda;
                          if (first_order) {
                            sample.B = step.B;
                            sample.dlambda_du = step.dlambda_du;
                          }
                        }
                      });
  });

  RandomizedResult result;
  int nl = -1;
  for (const Sample& sample : samples) {
    if (!sample.ok) {
      ++result.failed_samples;
      continue;
    }
    nl = static_cast<int>(sample.lambda.size());
    ++result.used_samples;
  }
  // The zeroth-order fit has 1 + n_r unknowns per output: with fewer samples it is underdetermined
  // and none is used.
  if (!first_order && result.used_samples < nr + 1) result.used_samples = 0;
  if (result.used_samples == 0) return result;
  result.q_next.setZero(nq);
  result.lambda.setZero(nl);
  if (first_order) {
    result.B.setZero(nq, nr);
    result.dlambda_du.setZero(nl, nr);
    for (const Sample& sample : samples) {
      if (!sample.ok) continue;
      result.q_next += sample.q_next;
      result.lambda += sample.lambda;
      result.B += sample.B;
      result.dlambda_du += sample.dlambda_du;
    }
    const double inv = 1.0 / result.used_samples;
    result.q_next *= inv;
    result.lambda *= inv;
    result.B *= inv;
    result.dlambda_du *= inv;
    return result;
  }
  // Zeroth order: rows [1, w_kᵀ] against [f_kᵀ, λ_kᵀ], solved by Householder QR.
  Eigen::MatrixXd W(result.used_samples, 1 + nr), Y(result.used_samples, nq + nl);
  int row = 0;
  for (const Sample& sample : samples) {
    if (!sample.ok) continue;
    W(row, 0) = 1.0;
    W.row(row).tail(nr) = sample.w.transpose();
    Y.row(row).head(nq) = sample.q_next.transpose();
    Y.row(row).tail(nl) = sample.lambda.transpose();
    ++row;
  }
  const Eigen::MatrixXd fit = W.colPivHouseholderQr().solve(Y);  // (1 + n_r) × (n_q + n_λ).
  result.q_next = fit.row(0).head(nq).transpose();
  result.lambda = fit.row(0).tail(nl).transpose();
  result.B = fit.bottomRows(nr).leftCols(nq).transpose();
  result.dlambda_du = fit.bottomRows(nr).rightCols(nl).transpose();
  return result;
}

}  // namespace contactplan::sim
