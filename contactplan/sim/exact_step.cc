#include "contactplan/sim/exact_step.h"

#include <limits>
#include <stdexcept>
#include <vector>

#include "contactplan/io/error.h"

namespace contactplan::sim {
namespace {

// sign · dense (its upper triangle when `upper`) → sparse with every entry stored: a fixed pattern,
// so perturbations keep it, and a matrix already holding that pattern only gets new values.
void DenseToSparse(const Eigen::MatrixXd& dense, double sign, bool upper,
                   Eigen::SparseMatrix<double>* sparse) {
  const Eigen::Index rows = dense.rows(), cols = dense.cols();
  const Eigen::Index stored = upper ? cols * (cols + 1) / 2 : rows * cols;
  if (!(sparse->rows() == rows && sparse->cols() == cols && sparse->isCompressed() &&
        sparse->nonZeros() == stored)) {
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(static_cast<size_t>(stored));
    for (Eigen::Index j = 0; j < cols; ++j) {
      for (Eigen::Index i = 0; i < (upper ? j + 1 : rows); ++i) {
        triplets.emplace_back(static_cast<int>(i), static_cast<int>(j), 0.0);
      }
    }
    sparse->resize(rows, cols);
    sparse->setFromTriplets(triplets.begin(), triplets.end());
  }
  double* value = sparse->valuePtr();
  for (Eigen::Index j = 0; j < cols; ++j) {
    const Eigen::Index end = upper ? j + 1 : rows;
    for (Eigen::Index i = 0; i < end; ++i) *value++ = sign * dense(i, j);
  }
}

// λ from the conic dual y (see header).
void DualToLambda(const StepProblem& problem, ConeModel cone,
                  const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> lambda) {
  if (cone == ConeModel::kIcecream) {
    lambda = y;
    return;
  }
  const int nd = problem.num_pyramid_edges(), rows = problem.rows_per_contact();
  for (int i = 0; i < problem.num_contacts(); ++i) {
    auto lambda_i = lambda.segment(rows * i, rows);
    lambda_i.setZero();
    for (int j = 0; j < nd; ++j) {
      const double beta = y[nd * i + j];
      const double sign = (j % 2 == 0) ? 1.0 : -1.0;
      lambda_i[0] += problem.mu[i] * beta;
      lambda_i[1 + j / 2] += problem.mu[i] * beta * sign;
    }
  }
}

}  // namespace

void ExactStepSolver::Assemble(const StepProblem& problem, ConeModel cone) {
  if (cone == ConeModel::kIcecream) {
    BuildIcecreamCones(problem, &constraint_, &rhs_);
  } else {
    BuildPyramidRows(problem, &constraint_, &rhs_);
  }
  const int rows = static_cast<int>(constraint_.rows());
  const int n = problem.num_velocities();
  DenseToSparse(problem.Q, 1.0, true, &conic_.P);
  conic_.c = -problem.tau;
  DenseToSparse(constraint_, cone == ConeModel::kIcecream ? -1.0 : 1.0, false, &conic_.A);
  conic_.b = rhs_;
  // Field by field, so that the cone vectors keep their storage from step to step.
  opt::ConeSpec& cones = conic_.cones;
  cones.zero = 0;
  cones.nonnegative = cone == ConeModel::kIcecream ? 0 : rows;
  cones.second_order.assign(cone == ConeModel::kIcecream ? problem.num_contacts() : 0,
                            problem.rows_per_contact());
  cones.rotated.clear();
  cones.psd.clear();
  cone_ = cone;
  setup_rows_ = rows;
  setup_cols_ = n;
}

const ExactStepResult& ExactStepSolver::Solve(const StepProblem& problem,
                                              const ExactStepOptions& options) {
  ValidateStepProblem(problem);
  const bool same_structure = setup_ && options.cone == cone_ &&
                              problem.num_velocities() == setup_cols_ &&
                              problem.num_contacts() * (options.cone == ConeModel::kIcecream
                                                            ? problem.rows_per_contact()
                                                            : problem.num_pyramid_edges()) ==
                                  setup_rows_;
  Assemble(problem, options.cone);
  if (same_structure && options.conic == setup_options_) {
    solver_.UpdateData(conic_);
  } else {
    // The conic solver takes its options at Setup: new options need a new Setup too.
    solver_.Setup(conic_, options.conic);
    setup_options_ = options.conic;
    setup_ = true;
    if (!same_structure) has_warm_start_ = false;
  }
  const opt::SolveResult& solved =
      options.warm_start && has_warm_start_ ? solver_.Solve(x0_, s0_, y0_) : solver_.Solve();
  has_warm_start_ = options.warm_start && solved.status == opt::SolveStatus::kSolved;
  if (has_warm_start_) {
    x0_ = solved.x;
    s0_ = solved.s;
    y0_ = solved.y;
  }
  result_.status = solved.status;
  result_.iterations = solved.iterations;
  result_.v = solved.x;
  result_.lambda.resize(problem.num_contacts() * problem.rows_per_contact());
  if (solved.status == opt::SolveStatus::kPrimalInfeasible) {
    result_.lambda.setConstant(std::numeric_limits<double>::quiet_NaN());
  } else {
    DualToLambda(problem, options.cone, solved.y, result_.lambda);
  }
  return result_;
}

bool ExactStepSolver::Differentiate(const StepProblem& problem, const StepProblemTangent& tangent,
                                    StepDerivatives* derivatives) {
  ValidateTangent(problem, tangent);
  if (!setup_ || result_.status != opt::SolveStatus::kSolved) return false;
  const int k = static_cast<int>(tangent.dtau.cols());
  const int rows = problem.rows_per_contact();
  const int nd = problem.num_pyramid_edges();
  // dc = −∂τ, db = ∂e, and dA = −∂J (icecream) or ∂G (pyramid) folded in as dc += dAᵀy,
  // db −= dA x (ConicSolver::Derivatives).
  dc_ = -tangent.dtau;
  db_.setZero(conic_.b.size(), k);
  for (int c = 0; c < k; ++c) {
    for (int i = 0; i < problem.num_contacts(); ++i) {
      const double dphi = tangent.dphi(i, c);
      if (cone_ == ConeModel::kIcecream) {
        db_(rows * i, c) = dphi / (problem.mu[i] * problem.h);
      } else {
        db_.block(nd * i, c, nd, 1).setConstant(dphi / problem.h);
      }
    }
  }
  if (!tangent.dJc.empty()) {
    const opt::SolveResult& solved = solver_.result();
    StepProblem moved = problem;
    moved.phi.setZero();
    Eigen::VectorXd unused;
    for (int c = 0; c < k; ++c) {
      moved.Jc = tangent.dJc[static_cast<size_t>(c)];
      if (cone_ == ConeModel::kIcecream) {
        BuildIcecreamCones(moved, &dconstraint_, &unused);
        dconstraint_ = -dconstraint_;
      } else {
        BuildPyramidRows(moved, &dconstraint_, &unused);
      }
      dc_.col(c).noalias() += dconstraint_.transpose() * solved.y;
      db_.col(c).noalias() -= dconstraint_ * solved.x;
    }
  }
  try {
    solver_.Derivatives(dc_, db_, &solution_);
  } catch (const io::InputError&) {
    throw;
  } catch (const std::runtime_error&) {
    return false;  // The solution map is not differentiable here (ConicSolver::Derivative).
  }
  derivatives->dv = solution_.dx;
  derivatives->dlambda.resize(problem.num_contacts() * rows, k);
  for (int c = 0; c < k; ++c) {
    DualToLambda(problem, cone_, solution_.dy.col(c), derivatives->dlambda.col(c));
  }
  return true;
}

}  // namespace contactplan::sim
