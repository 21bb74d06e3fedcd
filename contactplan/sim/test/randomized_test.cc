// Randomized smoothing and rollouts: estimates converge to the Gaussian expectation computed by
// quadrature, and results are bit-identical across thread counts.
#include "contactplan/sim/randomized.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <vector>

#include "contactplan/io/error.h"
#include "contactplan/sim/rollout.h"
#include "contactplan/testing/source_dir.h"

namespace contactplan::sim {
namespace {

std::shared_ptr<const model::Model> LoadPusher() {
  const std::string path = contactplan::testing::SourceDir() + "/tasks/planar_pusher_box.yaml";
  return model::Model::Load(model::ParseTaskFile(
      path, {"sim.mode=exact", "sim.cone=pyramid", "contact.detection_distance=0.1"}));
}

// Gauss–Hermite nodes x and weights a for ∫ e^{−x²} g(x) dx (Golub–Welsch).
void GaussHermite(int n, Eigen::VectorXd* x, Eigen::VectorXd* a) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) J(i, i - 1) = J(i - 1, i) = std::sqrt(i / 2.0);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(J);
  *x = eig.eigenvalues();
  *a = std::sqrt(M_PI) * eig.eigenvectors().row(0).transpose().array().square();
}

// E[f(q, u + w)], w ~ N(0, σ² I₂), by a tensor Gauss–Hermite rule on the exact step.
Eigen::VectorXd Expectation(CqdcSimulator* simulator, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& u, double sigma, int nodes) {
  Eigen::VectorXd x, a;
  GaussHermite(nodes, &x, &a);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(q.size());
  for (int i = 0; i < nodes; ++i) {
    for (int j = 0; j < nodes; ++j) {
      const Eigen::Vector2d w(std::sqrt(2.0) * sigma * x[i], std::sqrt(2.0) * sigma * x[j]);
      const StepResult& step = simulator->Step(q, u + w);
      EXPECT_EQ(step.status, StepStatus::kSolved);
      sum += a[i] * a[j] / M_PI * step.q_next;
    }
  }
  return sum;
}

class RandomizedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = LoadPusher();
    options_ = CqdcOptions::FromTask(model_->task());
    q_ = model_->q_start();
    u_ = model_->u_start();
    u_[0] += 0.005;  // Near the contact kink: the pusher just reaches the box.
  }
  std::shared_ptr<const model::Model> model_;
  CqdcOptions options_;
  Eigen::VectorXd q_, u_;
};

TEST_F(RandomizedTest, EstimatesConvergeToTheGaussianExpectation) {
  const double sigma = 0.01;
  CqdcSimulator simulator(model_, options_);
  const Eigen::VectorXd expected = Expectation(&simulator, q_, u_, sigma, 60);
  // ∂f_ρ/∂u by central differences of the quadrature.
  Eigen::MatrixXd B_expected(model_->nq(), 2);
  for (int j = 0; j < 2; ++j) {
    Eigen::VectorXd du = Eigen::VectorXd::Zero(2);
    du[j] = 1e-4;
    B_expected.col(j) = (Expectation(&simulator, q_, u_ + du, sigma, 60) -
                         Expectation(&simulator, q_, u_ - du, sigma, 60)) /
                        2e-4;
  }
  RandomizedSmoother smoother(model_, options_);
  for (int n : {100, 400, 1600}) {
    RandomizedOptions options;
    options.samples = n;
    options.sigma = sigma;
    options.seed = 11;
    const RandomizedResult first = smoother.Smooth(q_, u_, options);
    ASSERT_EQ(first.used_samples, n);
    // Per-coordinate bound: the box moves at most |u_x| + 4σ in one step, so the sample standard
    // deviation is below that; 5 standard errors.
    const double bound = 5.0 * (std::abs(u_[0] - q_[model_->nq_o()]) + 4 * sigma) / std::sqrt(n);
    EXPECT_LT((first.q_next - expected).cwiseAbs().maxCoeff(), bound) << "N = " << n;
    // The box's x moves with the pusher's x command only while in contact: B(0, 0) ∈ (0, 1).
    EXPECT_NEAR(first.B(0, 0), B_expected(0, 0), 5.0 / std::sqrt(n)) << "N = " << n;
    options.estimator = GradientEstimator::kZerothOrder;
    const RandomizedResult zeroth = smoother.Smooth(q_, u_, options);
    EXPECT_LT((zeroth.q_next - expected).cwiseAbs().maxCoeff(), bound) << "N = " << n;
    EXPECT_NEAR(zeroth.B(0, 0), B_expected(0, 0), 10.0 / std::sqrt(n)) << "N = " << n;
  }
  EXPECT_GT(B_expected(0, 0), 0.05);
  EXPECT_LT(B_expected(0, 0), 0.95);
}

// 64 samples at σ = 0.02 on one thread with `seed`.
RandomizedOptions SixtyFourSamples(uint64_t seed) {
  RandomizedOptions options;
  options.samples = 64;
  options.sigma = 0.02;
  options.seed = seed;
  options.threads = 1;
  return options;
}

TEST_F(RandomizedTest, BitIdenticalAcrossThreadCountsAndSeeded) {
  RandomizedSmoother smoother(model_, options_);
  RandomizedOptions options = SixtyFourSamples(5);
  const RandomizedResult one = smoother.Smooth(q_, u_, options);
  for (int threads : {2, 4}) {
    options.threads = threads;
    const RandomizedResult many = smoother.Smooth(q_, u_, options);
    EXPECT_EQ(one.q_next, many.q_next) << threads;
    EXPECT_EQ(one.B, many.B) << threads;
    EXPECT_EQ(one.lambda, many.lambda) << threads;
  }
  options.seed = 6;
  EXPECT_NE(smoother.Smooth(q_, u_, options).q_next, one.q_next);
}

// CqdcOptions::warm_start would make a sample depend on the samples its thread ran before: the
// smoother ignores it, so smoothed-mode estimates stay bit-identical across thread counts.
TEST_F(RandomizedTest, WarmStartOptionIsIgnoredSoSmoothedSamplesStayBitIdentical) {
  CqdcOptions cold_options = options_;
  cold_options.mode = model::StepMode::kSmoothed;
  CqdcOptions warm_options = cold_options;
  warm_options.warm_start = true;
  RandomizedSmoother cold(model_, cold_options);
  RandomizedSmoother warm(model_, warm_options);
  RandomizedOptions options = SixtyFourSamples(3);
  const RandomizedResult reference = cold.Smooth(q_, u_, options);
  ASSERT_EQ(reference.used_samples, options.samples);
  for (int threads : {1, 2, 4}) {
    options.threads = threads;
    const RandomizedResult result = warm.Smooth(q_, u_, options);
    EXPECT_EQ(result.q_next, reference.q_next) << threads;
    EXPECT_EQ(result.B, reference.B) << threads;
    EXPECT_EQ(result.lambda, reference.lambda) << threads;
    EXPECT_EQ(result.dlambda_du, reference.dlambda_du) << threads;
  }
}

TEST_F(RandomizedTest, BadOptionsAreInputErrors) {
  RandomizedSmoother smoother(model_, options_);
  RandomizedOptions options;
  options.samples = 0;
  EXPECT_THROW(smoother.Smooth(q_, u_, options), io::InputError);
  options.samples = 10;
  options.sigma = -1.0;
  EXPECT_THROW(smoother.Smooth(q_, u_, options), io::InputError);
  options.sigma = 0.1;
  options.samples = 3;
  options.estimator = GradientEstimator::kZerothOrder;
  EXPECT_THROW(smoother.Smooth(q_, u_, options), io::InputError);
}

// Samples that fail leave too few for the zeroth-order fit (n_r + 1 unknowns per output): the
// result reports no used samples and empty estimates instead of an underdetermined fit. A Newton
// cap of 3 leaves 2 of these 8 samples solved, as the first-order estimate (no minimum) counts.
TEST_F(RandomizedTest, ZerothOrderFitWithTooFewSolvedSamplesReportsNoUsedSamples) {
  CqdcOptions capped = options_;
  capped.mode = model::StepMode::kSmoothed;
  capped.barrier.max_newton_iterations = 3;
  capped.barrier.continuation = ContinuationMode::kNever;
  RandomizedSmoother smoother(model_, capped);
  RandomizedOptions options;
  options.samples = 8;
  options.sigma = 0.05;
  options.seed = 1;
  options.threads = 1;
  const RandomizedResult first = smoother.Smooth(q_, u_, options);
  ASSERT_GT(first.used_samples, 0);
  ASSERT_LT(first.used_samples, model_->nq_r() + 1);
  ASSERT_EQ(first.q_next.size(), model_->nq());
  options.estimator = GradientEstimator::kZerothOrder;
  const RandomizedResult zeroth = smoother.Smooth(q_, u_, options);
  EXPECT_EQ(zeroth.used_samples, 0);
  EXPECT_EQ(zeroth.failed_samples, options.samples - first.used_samples);
  EXPECT_EQ(zeroth.q_next.size(), 0);
  EXPECT_EQ(zeroth.B.size(), 0);
  EXPECT_EQ(zeroth.lambda.size(), 0);
  EXPECT_EQ(zeroth.dlambda_du.size(), 0);
}

// With warm-started steps, each rollout of a batch still starts cold: for 1 and 2 threads every
// rollout equals, bit for bit, the rollout on a new simulator.
TEST_F(RandomizedTest, WarmStartedBatchRolloutsEqualRolloutsOnNewSimulators) {
  CqdcOptions warm = options_;
  warm.mode = model::StepMode::kSmoothed;
  warm.warm_start = true;
  std::vector<Eigen::VectorXd> q0;
  std::vector<std::vector<Eigen::VectorXd>> inputs;
  for (int i = 0; i < 6; ++i) {
    q0.push_back(q_);
    Eigen::VectorXd u = model_->u_start();
    std::vector<Eigen::VectorXd> sequence;
    for (int k = 0; k < 3; ++k) {
      u[0] += 0.01 * (i + 1);
      u[1] += 0.003 * (i - 3);
      sequence.push_back(u);
    }
    inputs.push_back(sequence);
  }
  std::vector<RolloutResult> fresh;
  for (size_t i = 0; i < q0.size(); ++i) {
    CqdcSimulator simulator(model_, warm);
    fresh.push_back(Rollout(&simulator, q0[i], inputs[i]));
    ASSERT_EQ(fresh.back().status, StepStatus::kSolved) << i;
  }
  for (int threads : {1, 2}) {
    const std::vector<RolloutResult> batch = BatchRollout(model_, warm, q0, inputs, threads);
    ASSERT_EQ(batch.size(), q0.size());
    for (size_t i = 0; i < q0.size(); ++i) {
      ASSERT_EQ(batch[i].q.size(), fresh[i].q.size()) << threads << " threads, rollout " << i;
      for (size_t k = 0; k < batch[i].q.size(); ++k) {
        EXPECT_EQ(batch[i].q[k], fresh[i].q[k]) << threads << " threads, rollout " << i;
      }
      EXPECT_EQ(batch[i].lambda, fresh[i].lambda) << threads << " threads, rollout " << i;
    }
  }
}

TEST_F(RandomizedTest, BatchRolloutEqualsSequentialRollouts) {
  std::vector<Eigen::VectorXd> q0;
  std::vector<std::vector<Eigen::VectorXd>> inputs;
  for (int i = 0; i < 6; ++i) {
    q0.push_back(q_);
    std::vector<Eigen::VectorXd> sequence;
    Eigen::VectorXd u = model_->u_start();
    for (int k = 0; k < 5; ++k) {
      u[0] += 0.01;
      u[1] += 0.002 * (i - 3);
      sequence.push_back(u);
    }
    inputs.push_back(sequence);
  }
  CqdcSimulator simulator(model_, options_);
  for (int threads : {1, 2}) {
    const std::vector<RolloutResult> batch = BatchRollout(model_, options_, q0, inputs, threads);
    ASSERT_EQ(batch.size(), q0.size());
    for (size_t i = 0; i < q0.size(); ++i) {
      const RolloutResult sequential = Rollout(&simulator, q0[i], inputs[i]);
      ASSERT_EQ(batch[i].status, StepStatus::kSolved);
      ASSERT_EQ(batch[i].q.size(), 6u);
      for (size_t k = 0; k < batch[i].q.size(); ++k) EXPECT_EQ(batch[i].q[k], sequential.q[k]);
    }
  }
  // The box ends up pushed along +x.
  EXPECT_GT(Rollout(&simulator, q0[3], inputs[3]).q.back()[0], q_[0] + 0.01);
}

}  // namespace
}  // namespace contactplan::sim
