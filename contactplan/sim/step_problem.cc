#include "contactplan/sim/step_problem.h"

#include <cmath>
#include <string>

#include "contactplan/io/error.h"

namespace contactplan::sim {
namespace {

// Throws io::InputError for `field` unless `condition`. `expected` is a message, or a callable that
// builds one (only on failure, so that validation does not allocate).
void Require(bool condition, const char* field, const char* expected) {
  if (!condition) throw io::InputError("", field, expected);
}
template <typename Message>
void Require(bool condition, const char* field, const Message& expected) {
  if (!condition) throw io::InputError("", field, expected());
}

// Whether every entry is finite: x · 0 is 0 for finite x and NaN otherwise (a vectorized sum,
// unlike Eigen's allFinite).
template <typename Derived>
bool AllFinite(const Eigen::MatrixBase<Derived>& m) {
  return (m.array() * 0.0).sum() == 0.0;
}

}  // namespace

void ValidateStepProblem(const StepProblem& problem, bool check_entries) {
  const int n_v = problem.num_velocities();
  const int n_c = problem.num_contacts();
  Require(problem.tangent_dim == 1 || problem.tangent_dim == 2, "tangent_dim",
          [&] { return "1 (planar) or 2 (3D), got " + std::to_string(problem.tangent_dim); });
  Require(problem.Q.rows() == n_v && problem.Q.cols() == n_v, "Q",
          [&] { return "a " + std::to_string(n_v) + "x" + std::to_string(n_v) + " matrix"; });
  Require(
      problem.Jc.rows() == n_c * problem.rows_per_contact() && problem.Jc.cols() == n_v, "Jc", [&] {
        return "a " + std::to_string(n_c * problem.rows_per_contact()) + "x" + std::to_string(n_v) +
               " matrix (" + std::to_string(problem.rows_per_contact()) + " rows per contact)";
      });
  Require(problem.mu.size() == n_c, "mu",
          [&] { return std::to_string(n_c) + " entries (one per contact)"; });
  Require(AllFinite(problem.mu) && (n_c == 0 || problem.mu.minCoeff() > 0.0), "mu",
          "finite positive friction coefficients");
  Require(std::isfinite(problem.h) && problem.h > 0.0, "h", "a finite positive time step");
  if (!check_entries) return;
  Require(AllFinite(problem.tau), "tau", "finite entries");
  Require(AllFinite(problem.Q), "Q", "finite entries");
  // ‖Q − Qᵀ‖_F ≤ ε ‖Q‖_F, with ‖Q − Qᵀ‖²_F = 2 Σ_{i>j} (Q_ij − Q_ji)² (no temporary).
  double asymmetry = 0.0;
  for (int j = 0; j < n_v; ++j) {
    for (int i = j + 1; i < n_v; ++i) {
      const double difference = problem.Q(i, j) - problem.Q(j, i);
      asymmetry += difference * difference;
    }
  }
  Require(
      std::sqrt(2.0 * asymmetry) <= Eigen::NumTraits<double>::dummy_precision() * problem.Q.norm(),
      "Q", "a symmetric matrix");
  Require(AllFinite(problem.Jc), "Jc", "finite entries");
  Require(AllFinite(problem.phi), "phi", "finite entries");
}

void BuildIcecreamCones(const StepProblem& problem, Eigen::MatrixXd* J, Eigen::VectorXd* e) {
  const int r = problem.rows_per_contact();
  *J = problem.Jc;
  e->setZero(problem.Jc.rows());
  for (int i = 0; i < problem.num_contacts(); ++i) {
    J->row(r * i) /= problem.mu(i);
    (*e)(r * i) = problem.phi(i) / (problem.mu(i) * problem.h);
  }
}

void BuildPyramidRows(const StepProblem& problem, Eigen::MatrixXd* G, Eigen::VectorXd* e) {
  const int r = problem.rows_per_contact();
  const int n_d = problem.num_pyramid_edges();
  G->resize(problem.num_contacts() * n_d, problem.num_velocities());
  e->resize(problem.num_contacts() * n_d);
  for (int i = 0; i < problem.num_contacts(); ++i) {
    for (int j = 0; j < n_d; ++j) {
      const double sign = j % 2 == 0 ? 1.0 : -1.0;
      G->row(n_d * i + j) =
          -(problem.Jc.row(r * i) + sign * problem.mu(i) * problem.Jc.row(r * i + 1 + j / 2));
      (*e)(n_d * i + j) = problem.phi(i) / problem.h;
    }
  }
}

}  // namespace contactplan::sim
