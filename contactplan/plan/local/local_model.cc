#include "contactplan/plan/local/local_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "contactplan/io/error.h"

namespace contactplan::plan {

const char* ToString(LocalModelKind kind) {
  switch (kind) {
    case LocalModelKind::kMotionSet:
      return "motion_set";
    case LocalModelKind::kExactTaylor:
      return "exact_taylor";
    case LocalModelKind::kSmoothedTaylor:
      return "smoothed_taylor";
    case LocalModelKind::kRandomized:
      return "randomized";
  }
  return "unknown";
}

LocalModelKind ParseLocalModelKind(const std::string& name, const std::string& field) {
  for (LocalModelKind kind : {LocalModelKind::kMotionSet, LocalModelKind::kExactTaylor,
                              LocalModelKind::kSmoothedTaylor, LocalModelKind::kRandomized}) {
    if (name == ToString(kind)) return kind;
  }
  throw io::InputError(
      "", field,
      "one of motion_set, exact_taylor, smoothed_taylor, randomized (got '" + name + "')");
}

Eigen::VectorXd LocalModel::PredictNext(const Eigen::VectorXd& dq,
                                        const Eigen::VectorXd& du) const {
  return f_bar + A * dq + B * du;
}

Eigen::VectorXd LocalModel::PredictLambda(const Eigen::VectorXd& du) const {
  return lambda_bar + B_lambda * du;
}

double LocalModel::ConeMargin(const Eigen::VectorXd& du) const {
  const Eigen::VectorXd lambda = PredictLambda(du);
  const int rows = 1 + tangent_dim;
  double margin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_contacts(); ++i) {
    margin = std::min(margin, lambda[rows * i] - lambda.segment(rows * i + 1, tangent_dim).norm());
  }
  return margin;
}

bool LocalModel::ConeImpliedByTrustRegion(int i, double epsilon) const {
  const int rows = 1 + tangent_dim;
  const auto lambda = lambda_bar.segment(rows * i, rows);
  const auto B = B_lambda.middleRows(rows * i, rows);
  return lambda(0) - B.row(0).norm() * epsilon >=
         lambda.tail(tangent_dim).norm() + B.bottomRows(tangent_dim).norm() * epsilon;
}

bool LocalModel::InMotionSet(const Eigen::VectorXd& du, double epsilon, double tolerance) const {
  if (du.norm() > epsilon * (1.0 + tolerance)) return false;
  return !cone_constraints || ConeMargin(du) >= -tolerance;
}

namespace {

// Every number the subproblem reads from the model is finite (a degenerate derivative solve can
// return NaN; the model is then invalid, not a subproblem full of NaN).
bool Finite(const LocalModel& local) {
  return local.A.allFinite() && local.B.allFinite() && local.B_lambda.allFinite() &&
         local.f_bar.allFinite() && local.lambda_bar.allFinite();
}

}  // namespace

LocalModelBuilder::LocalModelBuilder(std::shared_ptr<const model::Model> model,
                                     const LocalModelOptions& options)
    : model_(std::move(model)),
      query_(std::make_shared<const contact::ContactQuery>(model_)),
      options_(options) {
  sim::CqdcOptions exact = sim::CqdcOptions::FromTask(model_->task());
  exact.mode = model::StepMode::kExact;
  if (options_.kind == LocalModelKind::kExactTaylor) {
    exact_ = std::make_unique<sim::CqdcSimulator>(model_, query_, exact);
  }
  if (options_.kind == LocalModelKind::kRandomized) {
    randomized_ = std::make_unique<sim::RandomizedSmoother>(model_, exact);
  }
}

sim::CqdcSimulator* LocalModelBuilder::SmoothedSimulator(double kappa) {
  if (!smoothed_) {
    sim::CqdcOptions options = sim::CqdcOptions::FromTask(model_->task());
    options.mode = model::StepMode::kSmoothed;
    options.barrier.kappa = kappa;
    smoothed_ = std::make_unique<sim::CqdcSimulator>(model_, query_, options);
  }
  smoothed_->set_kappa(kappa);
  return smoothed_.get();
}

LocalModel LocalModelBuilder::Build(const Eigen::VectorXd& q_bar, const Eigen::VectorXd& u_bar,
                                    double kappa) {
  if (!(kappa > 0.0) || !std::isfinite(kappa)) {
    throw io::InputError("", "kappa", "a finite barrier weight > 0");
  }
  LocalModel local;
  local.kind = options_.kind;
  local.cone_constraints = options_.kind == LocalModelKind::kMotionSet;
  local.q_bar = q_bar;
  sim::CqdcSimulator* simulator =
      options_.kind == LocalModelKind::kExactTaylor ? exact_.get() : SmoothedSimulator(kappa);
  const sim::StepResult& step = simulator->Step(q_bar, u_bar, true);
  local.status = sim::ToString(step.status);
  local.valid = step.status == sim::StepStatus::kSolved && step.has_derivatives;
  local.u_bar = step.u;
  local.f_bar = step.q_next;
  local.tangent_dim = step.tangent_dim;
  local.lambda_bar = step.lambda;
  if (local.valid) {
    local.A = step.A;
    local.B = step.B;
    local.B_lambda = step.dlambda_du;
  }
  if (local.valid && !Finite(local)) {
    local.valid = false;
    local.status = "non_finite_derivatives";
  }
  if (!local.valid || options_.kind != LocalModelKind::kRandomized) return local;

  const sim::RandomizedResult smoothed = randomized_->Smooth(q_bar, u_bar, options_.randomized);
  if (smoothed.used_samples == 0) {
    local.valid = false;
    local.status = "no_samples_solved";
    return local;
  }
  local.f_bar = smoothed.q_next;
  local.B = smoothed.B;
  local.lambda_bar = smoothed.lambda;
  local.B_lambda = smoothed.dlambda_du;
  if (!Finite(local)) {
    local.valid = false;
    local.status = "non_finite_derivatives";
  }
  return local;
}

}  // namespace contactplan::plan
