#include "contactplan/sim/barrier_step.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "contactplan/io/error.h"

namespace contactplan::sim {

// Buffers of one damped Newton minimization over x ∈ Rⁿ with m barrier rows, r per contact.
struct NewtonBuffers {
  Eigen::VectorXd x, g, dx, Qx, Qdx;
  Eigen::VectorXd u, u_trial, Adx, grad_u;  // u = A x + e and ∇_u Σ ψ_i (m).
  // ∇²F, lower triangle (n × n); after a factorization, its factor M (∇²F = Mᵀ M, FactorCholesky)
  // with the envelope `last` (n).
  Eigen::MatrixXd H;
  std::vector<int> last;
  Eigen::MatrixXd hess_u;  // ∇²ψ_i side by side (r × m).
  // Per contact i, the columns where its rows of A are nonzero, support[offset[i] … offset[i + 1]),
  // and those columns of its rows side by side in A_support (r × offset[n_c]); HA_support holds
  // ∇²ψ_i times them, from the last Evaluate.
  Eigen::MatrixXd A_support, HA_support;
  std::vector<int> support, offset;

  void Resize(int n, int m, int r) {
    x.resize(n);
    g.resize(n);
    dx.resize(n);
    Qx.resize(n);
    Qdx.resize(n);
    u.resize(m);
    u_trial.resize(m);
    Adx.resize(m);
    grad_u.resize(m);
    H.resize(n, n);
    last.resize(static_cast<size_t>(n));
    hess_u.resize(r, m);
    const int n_c = m / r;
    A_support.resize(r, static_cast<Eigen::Index>(n) * n_c);
    HA_support.resize(r, static_cast<Eigen::Index>(n) * n_c);
    support.resize(static_cast<size_t>(n) * n_c);
    offset.resize(static_cast<size_t>(n_c) + 1);
  }
};

struct BarrierWorkspace::Buffers {
  int num_velocities = -1;
  int num_contacts = -1;
  int tangent_dim = -1;
  NewtonBuffers main;       // Over v (n_v).
  NewtonBuffers phase1;     // Over (v, s) (n_v + 1).
  Eigen::MatrixXd Q1, A1;   // Phase-1 data: blkdiag(Q, 0) and [Jc | b], b = 1 on normal rows.
  Eigen::VectorXd tau1;     // Phase-1 linear term [0; −t].
  Eigen::VectorXd e;        // [φ_i / h; 0] stacked (m).
  Eigen::VectorXd v_start;  // The strictly feasible start, where κ continuation restarts.
  Eigen::MatrixXd Z, Y;     // Derivative buffers (m × k).
  Eigen::MatrixXd WJc;      // W Jc with W = blockdiag(∇²ψ_i) at v* (m × n).
  // Transposed derivative buffers: ∂v/∂p and ∂φ/∂p (k rows each).
  Eigen::MatrixXd dv_t, dphi_t;
  // The rows of main's Cholesky factor M on its envelope: row a is nonzero in the columns
  // row_columns[row_start[a] … row_start[a + 1]) (increasing, all < a) and on the diagonal.
  std::vector<int> row_start, row_columns;
  // The last solve: whether it converged (so that `main` holds v*, ∇ψ, ∇²ψ and the factor of H),
  // and its BarrierOptions::check_entries (which the derivatives' tangent checks follow).
  bool converged = false;
  bool check_entries = true;
  double kappa = 0.0;

  void Resize(const StepProblem& problem) {
    const int n = problem.num_velocities();
    const int n_c = problem.num_contacts();
    if (n == num_velocities && n_c == num_contacts && problem.tangent_dim == tangent_dim) return;
    num_velocities = n;
    num_contacts = n_c;
    tangent_dim = problem.tangent_dim;
    converged = false;
    const int r = problem.rows_per_contact();
    const int m = r * n_c;
    main.Resize(n, m, r);
    phase1.Resize(n + 1, m, r);
    Q1.setZero(n + 1, n + 1);
    A1.setZero(m, n + 1);
    for (int i = 0; i < n_c; ++i) A1(r * i, n) = 1.0;
    tau1.setZero(n + 1);
    e.setZero(m);
    v_start.resize(n);
    WJc.resize(m, n);
    row_start.resize(static_cast<size_t>(n) + 1);
    row_columns.resize(static_cast<size_t>(n) * (n - 1) / 2);
  }
};

BarrierWorkspace::BarrierWorkspace() : buffers_(std::make_unique<Buffers>()) {}
BarrierWorkspace::~BarrierWorkspace() = default;
BarrierWorkspace::BarrierWorkspace(BarrierWorkspace&&) noexcept = default;
BarrierWorkspace& BarrierWorkspace::operator=(BarrierWorkspace&&) noexcept = default;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kContinuationKappaStart = 1.0;  // κ_0 of the continuation.
constexpr double kContinuationFactor = 2.0;      // κ_{k+1} = 2 κ_k.
constexpr double kPhase1Factor = 10.0;           // t_{k+1} = 10 t_k.
// A start must be this far inside every cone (u_n − μ‖u_t‖ in m/s): a point on the boundary up to
// rounding (a resting contact with φ ≈ 1e-17) gives a Hessian no Cholesky factor can resolve.
constexpr double kMinStartMargin = 1e-6;
// Phase 1 starts with every margin shifted to at least this (m/s): close to the cone boundary, so
// that the resting contacts which send a step to phase 1 need few iterations to cross s < 0.
constexpr double kPhase1StartGap = 1e-3;

// Cholesky factorization in reversed variable order, H = Mᵀ M with M lower triangular (that is,
// P H P = (P Mᵀ P)(P M P) with P the reversal), in place on the lower triangle of H. Eliminating
// the last variable first keeps M within H's envelope: with last[j] the largest i ≥ j where H(i, j)
// ≠ 0, column j of M is zero below row last[j]. contactplan orders the object velocities, which
// every contact couples, first, so that their rows are eliminated last and the robot's chains fill
// in nothing. By rows b = n − 1, …, 0, with the columns of M below b already final:
//   M(b, b) = sqrt(H(b, b) − Σ_{p>b} M(p, b)²),
//   M(b, a) = (H(b, a) − Σ_{p>b} M(p, a) M(p, b)) / M(b, b)  for a < b with last[a] ≥ b.
// Fills `last` and returns false unless H is numerically positive definite.
bool FactorCholesky(Eigen::MatrixXd* H, std::vector<int>* last) {
  const int n = static_cast<int>(H->rows());
  for (int j = 0; j < n; ++j) {
    int i = n - 1;
    while (i > j && (*H)(i, j) == 0.0) --i;
    (*last)[static_cast<size_t>(j)] = i;
  }
  for (int b = n - 1; b >= 0; --b) {
    const int end_b = (*last)[static_cast<size_t>(b)] + 1;
    const auto column_b = H->col(b);
    const double pivot = (*H)(b, b) - column_b.segment(b + 1, end_b - b - 1).squaredNorm();
    if (!(pivot > 0.0)) return false;
    const double diagonal = std::sqrt(pivot);
    (*H)(b, b) = diagonal;
    const double inverse = 1.0 / diagonal;
    for (int a = 0; a < b; ++a) {
      const int end_a = (*last)[static_cast<size_t>(a)] + 1;
      if (end_a <= b) continue;
      // The products are short (a few robot joints) or few (the object rows): a plain loop.
      const double* column_a = H->col(a).data();
      double sum = column_a[b];
      for (int p = b + 1; p < std::min(end_a, end_b); ++p) sum -= column_a[p] * column_b(p);
      (*H)(b, a) = sum * inverse;
    }
  }
  return true;
}

// x ← (Mᵀ M)⁻¹ x for the factor M of FactorCholesky: Mᵀ y = x by rows n − 1, …, 0, then M x = y
// by columns 0, …, n − 1, both on the envelope.
void SolveCholesky(const Eigen::MatrixXd& M, const std::vector<int>& last, Eigen::VectorXd* x) {
  const int n = static_cast<int>(M.rows());
  double* y = x->data();
  for (int a = n - 1; a >= 0; --a) {
    const double* column = M.col(a).data();
    double sum = y[a];
    for (int p = a + 1; p <= last[static_cast<size_t>(a)]; ++p) sum -= column[p] * y[p];
    y[a] = sum / column[a];
  }
  for (int a = 0; a < n; ++a) {
    const double* column = M.col(a).data();
    const double y_a = y[a] / column[a];
    y[a] = y_a;
    for (int p = a + 1; p <= last[static_cast<size_t>(a)]; ++p) y[p] -= y_a * column[p];
  }
}

// The rows of the factor M of FactorCholesky on its envelope: row a holds M(a, p) ≠ 0 for the
// columns p < a with last[p] ≥ a, listed in row_columns[row_start[a] … row_start[a + 1]).
void FindFactorRows(const std::vector<int>& last, std::vector<int>* row_start,
                    std::vector<int>* row_columns) {
  const int n = static_cast<int>(last.size());
  int k = 0;
  for (int a = 0; a < n; ++a) {
    (*row_start)[static_cast<size_t>(a)] = k;
    for (int p = 0; p < a; ++p) {
      if (last[static_cast<size_t>(p)] >= a) (*row_columns)[static_cast<size_t>(k++)] = p;
    }
  }
  (*row_start)[static_cast<size_t>(n)] = k;
}

// Rows [row, row + P) of Xᵀ ← Xᵀ (Mᵀ M)⁻¹ (Xᵀ is k × n, one column per variable): the two
// triangular solves of SolveCholesky with a P-vector in place of each scalar, accumulated in
// registers; the second by rows of M (FindFactorRows).
template <int P>
void SolveCholeskyRows(const Eigen::MatrixXd& M, const std::vector<int>& last,
                       const std::vector<int>& row_start, const std::vector<int>& row_columns,
                       int row, Eigen::MatrixXd* Xt) {
  using Block = Eigen::Matrix<double, P, 1>;
  const int n = static_cast<int>(M.rows());
  for (int a = n - 1; a >= 0; --a) {
    Block sum = Xt->template block<P, 1>(row, a);
    for (int p = a + 1; p <= last[static_cast<size_t>(a)]; ++p) {
      sum -= M(p, a) * Xt->template block<P, 1>(row, p);
    }
    Xt->template block<P, 1>(row, a) = sum / M(a, a);
  }
  for (int a = 0; a < n; ++a) {
    Block sum = Xt->template block<P, 1>(row, a);
    for (int k = row_start[static_cast<size_t>(a)]; k < row_start[static_cast<size_t>(a) + 1];
         ++k) {
      const int p = row_columns[static_cast<size_t>(k)];
      sum -= M(a, p) * Xt->template block<P, 1>(row, p);
    }
    Xt->template block<P, 1>(row, a) = sum / M(a, a);
  }
}

// Xᵀ ← Xᵀ (Mᵀ M)⁻¹, i.e. X ← (Mᵀ M)⁻¹ X column by column, for the factor M of FactorCholesky
// (row_start and row_columns: scratch for FindFactorRows).
void SolveCholeskyTransposed(const Eigen::MatrixXd& M, const std::vector<int>& last,
                             std::vector<int>* row_start, std::vector<int>* row_columns,
                             Eigen::MatrixXd* Xt) {
  FindFactorRows(last, row_start, row_columns);
  const int k = static_cast<int>(Xt->rows());
  int row = 0;
  for (; row + 12 <= k; row += 12) {
    SolveCholeskyRows<12>(M, last, *row_start, *row_columns, row, Xt);
  }
  for (; row + 4 <= k; row += 4) {
    SolveCholeskyRows<4>(M, last, *row_start, *row_columns, row, Xt);
  }
  for (; row + 2 <= k; row += 2) {
    SolveCholeskyRows<2>(M, last, *row_start, *row_columns, row, Xt);
  }
  if (row < k) SolveCholeskyRows<1>(M, last, *row_start, *row_columns, row, Xt);
}

// F(x) = κ (½ xᵀ Q x − τᵀ x) + Σ_i ψ_i(u_i),  u = A x + e,  u_i = rows r i … r i + r − 1.
struct BarrierTerms {
  const Eigen::MatrixXd& Q;
  const Eigen::VectorXd& tau;
  const Eigen::MatrixXd& A;
  const Eigen::VectorXd& e;
  const Eigen::VectorXd& mu;
  ConeModel cone;
  double kappa;
};

// Σ_i log x_i for x_i > 0, with one log per run of factors whose product stays in [10⁻¹⁵⁰,
// 10¹⁵⁰] instead of one per factor (a factor outside that range is logged on its own).
class LogSum {
 public:
  void Add(double x) {
    if (x < kSmall || x > kLarge) {
      sum_ += std::log(x);
      return;
    }
    product_ *= x;
    if (product_ < kSmall || product_ > kLarge) {
      sum_ += std::log(product_);
      product_ = 1.0;
    }
  }
  double Value() const { return sum_ + std::log(product_); }

 private:
  static constexpr double kSmall = 1e-150;
  static constexpr double kLarge = 1e150;
  double product_ = 1.0;
  double sum_ = 0.0;
};

// The barrier of one contact on u = [u_n; u_t] ∈ R^{1+D}, ψ = −log x with
//   icecream x = u_n² − μ² ‖u_t‖²,  pyramid x = Π_{k, ±} (u_n ± μ u_tk).
template <int D>
struct ContactBarrier {
  static constexpr int kRows = 1 + D;
  using Vec = Eigen::Matrix<double, kRows, 1>;
  using Mat = Eigen::Matrix<double, kRows, kRows>;

  // u_n − μ ‖u_t‖ (icecream) or u_n − μ ‖u_t‖_∞ (pyramid): u is strictly inside iff this is > 0.
  static double Margin(ConeModel cone, double mu, const Vec& u) {
    const auto u_t = u.template tail<D>();
    return u(0) - mu * (cone == ConeModel::kIcecream ? u_t.norm()
                                                     : u_t.template lpNorm<Eigen::Infinity>());
  }

  // x(u) > 0 (ψ = −log x), or 0 unless u is strictly inside.
  static double Argument(ConeModel cone, double mu, const Vec& u) {
    if (cone == ConeModel::kIcecream) {
      const double mu_t = mu * u.template tail<D>().norm();
      const double margin = u(0) - mu_t;
      return margin > 0.0 ? margin * (u(0) + mu_t) : 0.0;
    }
    double x = 1.0;
    for (int k = 1; k <= D; ++k) {
      const double plus = u(0) + mu * u(k);
      const double minus = u(0) - mu * u(k);
      if (!(plus > 0.0 && minus > 0.0)) return 0.0;
      x *= plus * minus;
    }
    return x;
  }

  // x(u) (ψ = −log x) with ψ's gradient and Hessian; u must be strictly inside.
  static double Derivatives(ConeModel cone, double mu, const Vec& u, Vec* grad, Mat* hess) {
    if (cone == ConeModel::kIcecream) {
      // c = uᵀ D_μ u, D_μ = diag(1, −μ², …), a = D_μ u:
      // ∇ψ = −2 a / c,  ∇²ψ = −2 D_μ / c + 4 a aᵀ / c².
      const double mu_t = mu * u.template tail<D>().norm();
      const double c = (u(0) - mu_t) * (u(0) + mu_t);
      Vec a;
      a(0) = u(0);
      a.template tail<D>() = -mu * mu * u.template tail<D>();
      *grad = (-2.0 / c) * a;
      hess->noalias() = (4.0 / (c * c)) * a * a.transpose();
      (*hess)(0, 0) -= 2.0 / c;
      hess->diagonal().template tail<D>().array() += 2.0 * mu * mu / c;
      return c;
    }
    // Rows r± = u_n ± μ u_tk with coefficients b± = [1; ±μ e_k]:
    // ∇ψ = −Σ b / r,  ∇²ψ = Σ b bᵀ / r².
    grad->setZero();
    hess->setZero();
    double x = 1.0;
    for (int k = 1; k <= D; ++k) {
      const double plus = u(0) + mu * u(k);
      const double minus = u(0) - mu * u(k);
      x *= plus * minus;
      const double p2 = 1.0 / (plus * plus);
      const double m2 = 1.0 / (minus * minus);
      (*grad)(0) -= 1.0 / plus + 1.0 / minus;
      (*grad)(k) -= mu * (1.0 / plus - 1.0 / minus);
      (*hess)(0, 0) += p2 + m2;
      (*hess)(0, k) += mu * (p2 - m2);
      (*hess)(k, 0) += mu * (p2 - m2);
      (*hess)(k, k) += mu * mu * (p2 + m2);
    }
    return x;
  }
};

// Σ_i ψ_i(u_i), +∞ unless every u_i is strictly inside.
template <int D>
double BarrierSum(const BarrierTerms& terms, const Eigen::VectorXd& u) {
  constexpr int R = 1 + D;
  LogSum log_sum;
  for (int i = 0; i < terms.mu.size(); ++i) {
    const double x =
        ContactBarrier<D>::Argument(terms.cone, terms.mu(i), u.template segment<R>(R * i));
    if (!(x > 0.0)) return kInf;
    log_sum.Add(x);
  }
  return -log_sum.Value();
}

// Σ_i ψ_i(u_i) when every margin is at least kMinStartMargin, else +∞ (a start needs room).
template <int D>
double StartBarrierSum(const BarrierTerms& terms, const Eigen::VectorXd& u) {
  constexpr int R = 1 + D;
  LogSum log_sum;
  for (int i = 0; i < terms.mu.size(); ++i) {
    const auto u_i = u.template segment<R>(R * i);
    if (ContactBarrier<D>::Margin(terms.cone, terms.mu(i), u_i) < kMinStartMargin) return kInf;
    // A margin of kMinStartMargin > 0 makes the argument positive.
    log_sum.Add(ContactBarrier<D>::Argument(terms.cone, terms.mu(i), u_i));
  }
  return -log_sum.Value();
}

// Fills b->support, b->offset and b->A_support from terms.A: a contact Jacobian touches only the
// degrees of freedom of the two bodies' kinematic chains.
template <int D>
void FindSupports(const BarrierTerms& terms, NewtonBuffers* b) {
  constexpr int R = 1 + D;
  const int n = static_cast<int>(terms.A.cols());
  int k = 0;
  for (int i = 0; i < terms.mu.size(); ++i) {
    b->offset[static_cast<size_t>(i)] = k;
    for (int j = 0; j < n; ++j) {
      const auto column = terms.A.template block<R, 1>(R * i, j);
      if ((column.array() == 0.0).all()) continue;
      b->A_support.template block<R, 1>(0, k) = column;
      b->support[static_cast<size_t>(k++)] = j;
    }
  }
  b->offset[static_cast<size_t>(terms.mu.size())] = k;
}

// y = A x from the supports of FindSupports (y has the m rows of A).
template <int D>
void MultiplySupported(const NewtonBuffers& b, const Eigen::VectorXd& x, Eigen::VectorXd* y) {
  constexpr int R = 1 + D;
  for (size_t i = 0; i + 1 < b.offset.size(); ++i) {
    Eigen::Matrix<double, R, 1> sum = Eigen::Matrix<double, R, 1>::Zero();
    for (int a = b.offset[i]; a < b.offset[i + 1]; ++a) {
      sum += b.A_support.template block<R, 1>(0, a) * x(b.support[static_cast<size_t>(a)]);
    }
    y->template segment<R>(R * static_cast<Eigen::Index>(i)) = sum;
  }
}

// Evaluates F(b->x), ∇F into b->g and the lower triangle of ∇²F into b->H, with ∇ψ_i and ∇²ψ_i,
// from the current b->u = A x + e and b->Qx = Q x (and the supports of FindSupports). b->x must be
// strictly feasible. The Hessian κQ + Σ_i A_iᵀ ∇²ψ_i A_i is accumulated contact by contact on the
// support of A_i (contact i's rows of A).
template <int D>
double Evaluate(const BarrierTerms& terms, NewtonBuffers* b) {
  using Barrier = ContactBarrier<D>;
  constexpr int R = Barrier::kRows;
  b->H.template triangularView<Eigen::Lower>() = terms.kappa * terms.Q;
  b->g = terms.kappa * (b->Qx - terms.tau);
  LogSum log_sum;
  for (int i = 0; i < terms.mu.size(); ++i) {
    typename Barrier::Vec grad;
    typename Barrier::Mat hess;
    log_sum.Add(Barrier::Derivatives(terms.cone, terms.mu(i), b->u.template segment<R>(R * i),
                                     &grad, &hess));
    b->grad_u.template segment<R>(R * i) = grad;
    b->hess_u.template middleCols<R>(R * i) = hess;
    // ∇F += A_iᵀ ∇ψ_i and the lower triangle of ∇²F += A_iᵀ ∇²ψ_i A_i on the support: it is
    // increasing, so row support[c] ≥ column support[a] for c ≥ a.
    const int end = b->offset[static_cast<size_t>(i) + 1];
    for (int a = b->offset[static_cast<size_t>(i)]; a < end; ++a) {
      const auto A_a = b->A_support.template block<R, 1>(0, a);
      const typename Barrier::Vec hess_a = hess * A_a;
      b->HA_support.template block<R, 1>(0, a) = hess_a;
      const int column = b->support[static_cast<size_t>(a)];
      b->g(column) += A_a.dot(grad);
      for (int c = a; c < end; ++c) {
        b->H(b->support[static_cast<size_t>(c)], column) +=
            b->A_support.template block<R, 1>(0, c).dot(hess_a);
      }
    }
  }
  return terms.kappa * (0.5 * b->x.dot(b->Qx) - terms.tau.dot(b->x)) - log_sum.Value();
}

// Y = blockdiag(B_0, B_1, …) X, B_i = columns r i … r i + r − 1 of `blocks` (r × r each).
template <int D, typename Derived>
void MultiplyBlockDiagonal(const Eigen::MatrixXd& blocks, const Eigen::MatrixBase<Derived>& X,
                           Eigen::MatrixXd* Y) {
  constexpr int R = 1 + D;
  for (int i = 0; i < blocks.cols() / R; ++i) {
    const typename ContactBarrier<D>::Mat block = blocks.template middleCols<R>(R * i);
    Y->template middleRows<R>(R * i).noalias() = block * X.template middleRows<R>(R * i);
  }
}

enum class NewtonExit {
  kConverged,
  kNegativeLastCoordinate,
  kMaxIterations,
  kLineSearchFailed,
  kNumericalFailure,
};

struct NewtonReport {
  NewtonExit exit = NewtonExit::kNumericalFailure;
  double value = kInf;      // F at the returned x.
  double decrement = kInf;  // λ²/2 at the returned x.
};

// Damped Newton on F from the strictly feasible b->x, with b's supports (FindSupports) those of
// terms.A; adds the steps taken to *steps. On return b holds F's derivatives at b->x and, when
// converged, the Cholesky factor of ∇²F(b->x). With `stop_at_negative_last` it also stops at the
// first iterate whose last coordinate is negative. With `has_products`, b->u = A x + e and
// b->Qx = Q x already hold at b->x; else they are formed first.
template <int D>
NewtonReport MinimizeBarrier(const BarrierTerms& terms, const BarrierOptions& options,
                             bool stop_at_negative_last, bool has_products, NewtonBuffers* b,
                             int* steps) {
  const double alpha = options.armijo_fraction;
  const double full_step_decrement = (1.0 - 2.0 * alpha) / 4.0;
  NewtonReport report;
  if (!has_products) {
    MultiplySupported<D>(*b, b->x, &b->u);
    b->u += terms.e;
    b->Qx.noalias() = terms.Q * b->x;
  }
  for (int iteration = 0;; ++iteration) {
    // Checked before evaluating: the caller uses only x of such an iterate.
    if (stop_at_negative_last && b->x(b->x.size() - 1) < 0.0) {
      report.exit = NewtonExit::kNegativeLastCoordinate;
      return report;
    }
    report.value = Evaluate<D>(terms, b);
    if (!std::isfinite(report.value) || !b->g.allFinite()) {
      report.exit = NewtonExit::kNumericalFailure;
      return report;
    }
    if (!FactorCholesky(&b->H, &b->last)) {
      report.exit = NewtonExit::kNumericalFailure;
      return report;
    }
    b->dx = -b->g;
    SolveCholesky(b->H, b->last, &b->dx);
    const double decrement_sq = -b->g.dot(b->dx);
    report.decrement = 0.5 * decrement_sq;
    if (!std::isfinite(decrement_sq)) {
      report.exit = NewtonExit::kNumericalFailure;
      return report;
    }
    if (report.decrement < options.newton_decrement_tol) {
      report.exit = NewtonExit::kConverged;
      return report;
    }
    if (iteration == options.max_newton_iterations) {
      report.exit = NewtonExit::kMaxIterations;
      return report;
    }
    // Backtracking on t ↦ F(x + t Δx); the quadratic part is expanded in t.
    MultiplySupported<D>(*b, b->dx, &b->Adx);
    b->Qdx.noalias() = terms.Q * b->dx;
    const double quadratic = 0.5 * b->x.dot(b->Qx) - terms.tau.dot(b->x);
    const double slope = b->dx.dot(b->Qx) - terms.tau.dot(b->dx);
    const double curvature = b->dx.dot(b->Qdx);
    const bool take_full_step = std::sqrt(decrement_sq) <= full_step_decrement;
    double t = 1.0;
    bool accepted = false;
    for (int k = 0; k < options.max_line_search_steps; ++k, t *= options.backtracking_factor) {
      b->u_trial = b->u + t * b->Adx;
      const double barrier = BarrierSum<D>(terms, b->u_trial);
      if (barrier == kInf) continue;
      const double trial = terms.kappa * (quadratic + t * (slope + 0.5 * t * curvature)) + barrier;
      if ((take_full_step && k == 0) || trial <= report.value - alpha * t * decrement_sq) {
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      report.exit = NewtonExit::kLineSearchFailed;
      return report;
    }
    // The accepted trial point: u = A x + e and Q x follow x along the step.
    b->x += t * b->dx;
    b->u = b->u_trial;
    b->Qx += t * b->Qdx;
    ++*steps;
  }
}

// Phase 1 (header): on success leaves a strictly feasible v in w->main.x.
template <int D>
bool FindStrictlyFeasibleStart(const StepProblem& problem, const BarrierOptions& options,
                               BarrierWorkspace::Buffers* w, int* steps) {
  constexpr int R = 1 + D;
  const int n = problem.num_velocities();
  const int n_c = problem.num_contacts();
  w->Q1.topLeftCorner(n, n) = problem.Q;
  w->A1.leftCols(n) = problem.Jc;
  double min_margin = kInf;
  for (int i = 0; i < n_c; ++i) {
    min_margin = std::min(min_margin, ContactBarrier<D>::Margin(options.cone, problem.mu(i),
                                                                w->e.template segment<R>(R * i)));
  }
  const double s0 = kPhase1StartGap - min_margin;
  NewtonBuffers& b = w->phase1;
  b.x.setZero();
  b.x(n) = s0;
  const double nu = (options.cone == ConeModel::kIcecream ? 2.0 : 2.0 * D) * n_c;
  const BarrierTerms terms{w->Q1, w->tau1, w->A1, w->e, problem.mu, options.cone, 1.0};
  FindSupports<D>(terms, &b);
  for (double t = nu / s0;; t *= kPhase1Factor) {
    w->tau1(n) = -t;
    const NewtonReport report = MinimizeBarrier<D>(terms, options, true, false, &b, steps);
    if (report.exit == NewtonExit::kNegativeLastCoordinate) {
      w->main.x = b.x.head(n);
      return true;
    }
    if (report.exit != NewtonExit::kConverged || nu / t < options.phase1_tol) return false;
  }
}

// 2 Σ log μ_i for the icecream form (its ψ on u omits it), 0 for the pyramid.
double ObjectiveOffset(const StepProblem& problem, ConeModel cone) {
  return cone == ConeModel::kIcecream ? 2.0 * problem.mu.array().log().sum() : 0.0;
}

BarrierStatus ToStatus(NewtonExit exit) {
  switch (exit) {
    case NewtonExit::kConverged:
      return BarrierStatus::kConverged;
    case NewtonExit::kMaxIterations:
      return BarrierStatus::kMaxIterations;
    case NewtonExit::kLineSearchFailed:
      return BarrierStatus::kLineSearchFailed;
    case NewtonExit::kNegativeLastCoordinate:
    case NewtonExit::kNumericalFailure:
      break;
  }
  return BarrierStatus::kNumericalFailure;
}

template <int D>
void Solve(const StepProblem& problem, const BarrierOptions& options,
           const Eigen::VectorXd* v_guess, BarrierWorkspace::Buffers* w, BarrierResult* result) {
  constexpr int R = 1 + D;
  const int n = problem.num_velocities();
  const int n_c = problem.num_contacts();
  for (int i = 0; i < n_c; ++i) {
    w->e(R * i) = problem.phi(i) / problem.h;
    w->e.template segment<D>(R * i + 1).setZero();
  }
  BarrierTerms terms{problem.Q,  problem.tau,  problem.Jc,   w->e,
                     problem.mu, options.cone, options.kappa};
  NewtonBuffers& b = w->main;
  w->converged = false;
  result->newton_iterations = 0;
  result->phase1_iterations = 0;
  result->continuation_stages = 0;
  result->v.resize(n);
  result->lambda.resize(R * n_c);
  result->beta.resize(options.cone == ConeModel::kPyramid ? 2 * D * n_c : 0);

  // Start: the best strictly feasible one of v = Q⁻¹τ (where ½ vᵀQv − τᵀv = −½ τᵀv), v = 0 and
  // the caller's guess.
  FindSupports<D>(terms, &b);
  b.H.triangularView<Eigen::Lower>() = problem.Q;
  if (!FactorCholesky(&b.H, &b.last)) {
    throw io::InputError("", "Q", "a symmetric positive definite matrix");
  }
  b.x = problem.tau;
  SolveCholesky(b.H, b.last, &b.x);
  MultiplySupported<D>(b, b.x, &b.u_trial);
  b.u_trial += w->e;
  const double free_value =
      -0.5 * options.kappa * problem.tau.dot(b.x) + StartBarrierSum<D>(terms, b.u_trial);
  const double zero_value = StartBarrierSum<D>(terms, w->e);
  if (zero_value < free_value) b.x.setZero();
  double start_value = std::min(zero_value, free_value);
  // Whether the start is the guess, with its u = Jc v + e in b.u and Q v in b.Qx.
  bool start_has_products = false;
  if (v_guess != nullptr) {
    MultiplySupported<D>(b, *v_guess, &b.u_trial);
    b.u_trial += w->e;
    b.Qx.noalias() = problem.Q * *v_guess;
    const double guess_value =
        options.kappa * (0.5 * v_guess->dot(b.Qx) - problem.tau.dot(*v_guess)) +
        StartBarrierSum<D>(terms, b.u_trial);
    if (guess_value < start_value) {
      b.x = *v_guess;
      b.u = b.u_trial;
      start_value = guess_value;
      start_has_products = true;
    }
  }
  if (start_value == kInf &&
      !FindStrictlyFeasibleStart<D>(problem, options, w, &result->phase1_iterations)) {
    result->status = BarrierStatus::kInfeasibleStart;
    result->v.setConstant(std::numeric_limits<double>::quiet_NaN());
    result->lambda.setConstant(std::numeric_limits<double>::quiet_NaN());
    result->beta.setConstant(std::numeric_limits<double>::quiet_NaN());
    result->kappa = options.kappa;
    result->objective = kInf;
    result->newton_decrement = kInf;
    result->stationarity_residual = kInf;
    return;
  }

  // At κ directly unless continuation is requested up front; on a stall it restarts from the start.
  const bool can_continue =
      options.continuation != ContinuationMode::kNever && options.kappa > kContinuationKappaStart;
  bool continuation = can_continue && options.continuation == ContinuationMode::kAlways;
  NewtonReport report;
  if (!continuation) {
    w->v_start = b.x;
    report = MinimizeBarrier<D>(terms, options, false, start_has_products, &b,
                                &result->newton_iterations);
    continuation = can_continue && (report.exit == NewtonExit::kMaxIterations ||
                                    report.exit == NewtonExit::kLineSearchFailed);
    if (continuation) b.x = w->v_start;
  }
  if (continuation) {
    for (double kappa = kContinuationKappaStart;;
         kappa = std::min(kContinuationFactor * kappa, options.kappa)) {
      terms.kappa = kappa;
      ++result->continuation_stages;
      report = MinimizeBarrier<D>(terms, options, false, false, &b, &result->newton_iterations);
      if (report.exit != NewtonExit::kConverged || kappa == options.kappa) break;
    }
  }

  result->status = ToStatus(report.exit);
  result->kappa = terms.kappa;
  result->v = b.x;
  result->lambda = (-1.0 / terms.kappa) * b.grad_u;
  for (int i = 0; i < n_c; ++i) {
    result->lambda(R * i) *= problem.mu(i);
    if (options.cone == ConeModel::kPyramid) {
      for (int j = 0; j < 2 * D; ++j) {
        const double sign = j % 2 == 0 ? 1.0 : -1.0;
        const double row = b.u(R * i) + sign * problem.mu(i) * b.u(R * i + 1 + j / 2);
        result->beta(2 * D * i + j) = 1.0 / (terms.kappa * row);
      }
    }
  }
  result->objective = report.value + ObjectiveOffset(problem, options.cone);
  result->newton_decrement = report.decrement;
  result->stationarity_residual = b.g.template lpNorm<Eigen::Infinity>() / terms.kappa;
  w->converged = result->status == BarrierStatus::kConverged;
  w->kappa = terms.kappa;
}

// The columns [*first, *last) of X outside of which X is zero (an empty range if X is zero).
void NonzeroColumnRange(const Eigen::MatrixXd& X, int* first, int* last) {
  const int k = static_cast<int>(X.cols());
  *first = 0;
  while (*first < k && (X.col(*first).array() == 0.0).all()) ++*first;
  *last = k;
  while (*last > *first && (X.col(*last - 1).array() == 0.0).all()) --*last;
}

// The rows [*first, *last) of X outside of which X is zero (an empty range if X is zero).
void NonzeroRowRange(const Eigen::MatrixXd& X, int* first, int* last) {
  const int k = static_cast<int>(X.rows());
  *first = 0;
  while (*first < k && (X.row(*first).array() == 0.0).all()) ++*first;
  *last = k;
  while (*last > *first && (X.row(*last - 1).array() == 0.0).all()) --*last;
}

// Rows [row, row + P) of the transposed right-hand sides w->dv_t −= Σ_i ∂φ_iᵀ (W_i Jc_i)_n / h,
// on the supports (main.HA_support) and from the transposed ∂φ/∂p, dphi_t.
template <int P>
void SubtractNormalRows(double h, int row, const Eigen::MatrixXd& dphi_t,
                        BarrierWorkspace::Buffers* w) {
  const NewtonBuffers& b = w->main;
  for (size_t i = 0; i + 1 < b.offset.size(); ++i) {
    const Eigen::Matrix<double, P, 1> dphi_i =
        dphi_t.template block<P, 1>(row, static_cast<Eigen::Index>(i)) / h;
    for (int a = b.offset[i]; a < b.offset[i + 1]; ++a) {
      w->dv_t.template block<P, 1>(row, b.support[static_cast<size_t>(a)]) -=
          b.HA_support(0, a) * dphi_i;
    }
  }
}

// Columns [row, row + P) of ∂λ/∂p, from the transposed ∂v/∂p in w->dv_t and ∂φ/∂p in dphi_t
// (zero outside the parameters [first, last)), per contact i in P × (1 + D) registers:
//   ∂f_iᵀ = −(1/κ) (Σ_a ∂v_{support a}ᵀ (W_i Jc_i)_aᵀ + ∂φ_iᵀ (column 0 of W_i)ᵀ / h),
// and ∂λ_i = diag(μ_i, 1, …) ∂f_i.
template <int D, int P>
void DualRows(const StepProblem& problem, const Eigen::MatrixXd& dphi_t, int first, int last,
              int row, const BarrierWorkspace::Buffers* w, StepDerivatives* out) {
  constexpr int R = 1 + D;
  const NewtonBuffers& b = w->main;
  const bool has_dphi = row < last && row + P > first;
  for (int i = 0; i < problem.num_contacts(); ++i) {
    Eigen::Matrix<double, P, R> df_t;
    if (has_dphi) {
      df_t.noalias() = dphi_t.template block<P, 1>(row, i) *
                       (b.hess_u.template block<R, 1>(0, R * i).transpose() / problem.h);
    } else {
      df_t.setZero();
    }
    const int end = b.offset[static_cast<size_t>(i) + 1];
    for (int a = b.offset[static_cast<size_t>(i)]; a < end; ++a) {
      df_t.noalias() += w->dv_t.template block<P, 1>(row, b.support[static_cast<size_t>(a)]) *
                        b.HA_support.template block<R, 1>(0, a).transpose();
    }
    Eigen::Matrix<double, R, 1> scale = Eigen::Matrix<double, R, 1>::Constant(-1.0 / w->kappa);
    scale(0) *= problem.mu(i);
    out->dlambda.template block<R, P>(R * i, row).noalias() = scale.asDiagonal() * df_t.transpose();
  }
}

// ∂v/∂p and the first k_dual columns of ∂λ/∂p without ∂Jc/∂p, from w->dv_t = κ (∂τ/∂p)ᵀ and the
// transposed ∂φ/∂p (zero outside the rows [first, last)). Z = [∂φ/∂p / h; 0] has only normal rows:
// Jcᵀ W Z = (W Jc)_nᵀ ∂φ/∂p / h, and W_i Z_i = (column 0 of W_i) ∂φ_i/∂p / h. W_i Jc_i on Jc_i's
// support is main.HA_support (from the last Evaluate, at v*), and everything is transposed (one
// column per velocity or contact row, one row per parameter), so that the supports select columns.
template <int D>
void DifferentiateTransposed(const StepProblem& problem, const Eigen::MatrixXd& dphi_t, int first,
                             int last, int k_dual, BarrierWorkspace::Buffers* w,
                             StepDerivatives* out) {
  const NewtonBuffers& b = w->main;
  // ∂vᵀ: H⁻¹ applied to the rows of κ ∂τᵀ − Σ_i ∂φ_iᵀ (W_i Jc_i)_n / h. Blocks of 12 rows ending
  // at `last`; rows below `first` that they take in are zero in ∂φ/∂p.
  const int blocks = (last - first + 11) / 12;
  int row = last - 12 * blocks >= 0 ? last - 12 * blocks : first;
  for (; row + 12 <= last; row += 12) SubtractNormalRows<12>(problem.h, row, dphi_t, w);
  for (; row + 4 <= last; row += 4) SubtractNormalRows<4>(problem.h, row, dphi_t, w);
  for (; row < last; ++row) SubtractNormalRows<1>(problem.h, row, dphi_t, w);
  SolveCholeskyTransposed(b.H, b.last, &w->row_start, &w->row_columns, &w->dv_t);
  out->dv = w->dv_t.transpose();
  // ∂λ/∂p for the first k_dual parameters, P of them at a time (DualRows).
  for (row = 0; row + 4 <= k_dual; row += 4) {
    DualRows<D, 4>(problem, dphi_t, first, last, row, w, out);
  }
  for (; row < k_dual; ++row) DualRows<D, 1>(problem, dphi_t, first, last, row, w, out);
}

// The first k_dual columns of ∂λ/∂p (k_dual ≤ k).
template <int D>
void Differentiate(const StepProblem& problem, const StepProblemTangent& tangent, int k_dual,
                   BarrierWorkspace::Buffers* w, StepDerivatives* out) {
  constexpr int R = 1 + D;
  const int n = problem.num_velocities();
  const int n_c = problem.num_contacts();
  const int k = static_cast<int>(tangent.dtau.cols());
  const NewtonBuffers& b = w->main;
  out->dv.resize(n, k);
  out->dlambda.resize(R * n_c, k_dual);
  // H ∂v/∂p = κ ∂τ/∂p − Jcᵀ W Z − (∂Jc/∂p)ᵀ ∇ψ, Z = ∂Jc/∂p v* + [∂φ/∂p / h; 0] the explicit
  // part of ∂u/∂p, W = blockdiag(W_i) symmetric. Then ∂f/∂p = −(1/κ) W ∂u/∂p
  // = −(1/κ) (W Jc ∂v/∂p + W Z), and ∂λ/∂p scales the normal rows by μ.
  if (tangent.dJc.empty()) {
    int first = 0, last = 0;
    NonzeroColumnRange(tangent.dphi, &first, &last);
    w->dphi_t = tangent.dphi.transpose();
    w->dv_t = w->kappa * tangent.dtau.transpose();
    DifferentiateTransposed<D>(problem, w->dphi_t, first, last, k_dual, w, out);
  } else {
    out->dv = w->kappa * tangent.dtau;
    MultiplyBlockDiagonal<D>(b.hess_u, problem.Jc, &w->WJc);
    w->Z.resize(R * n_c, k);
    w->Y.resize(R * n_c, k_dual);
    w->Z.setZero();
    for (int i = 0; i < n_c; ++i) w->Z.row(R * i) = tangent.dphi.row(i) / problem.h;
    for (int c = 0; c < k; ++c) {
      w->Z.col(c).noalias() += tangent.dJc[c] * b.x;
      out->dv.col(c).noalias() -= tangent.dJc[c].transpose() * b.grad_u;
    }
    out->dv.noalias() -= w->WJc.transpose() * w->Z;
    w->dv_t = out->dv.transpose();
    SolveCholeskyTransposed(b.H, b.last, &w->row_start, &w->row_columns, &w->dv_t);
    out->dv = w->dv_t.transpose();
    out->dlambda.noalias() = w->WJc * out->dv.leftCols(k_dual);
    MultiplyBlockDiagonal<D>(b.hess_u, w->Z.leftCols(k_dual), &w->Y);
    out->dlambda += w->Y;
    out->dlambda *= -1.0 / w->kappa;
    for (int i = 0; i < n_c; ++i) out->dlambda.row(R * i) *= problem.mu(i);
  }
}

template <int D>
double EvaluateObjective(const StepProblem& problem, ConeModel cone, double kappa,
                         const Eigen::VectorXd& v, Eigen::VectorXd* gradient,
                         Eigen::MatrixXd* hessian) {
  constexpr int R = 1 + D;
  const int n_c = problem.num_contacts();
  Eigen::VectorXd e = Eigen::VectorXd::Zero(R * n_c);
  for (int i = 0; i < n_c; ++i) e(R * i) = problem.phi(i) / problem.h;
  NewtonBuffers b;
  b.Resize(problem.num_velocities(), R * n_c, R);
  const BarrierTerms terms{problem.Q, problem.tau, problem.Jc, e, problem.mu, cone, kappa};
  b.u_trial = problem.Jc * v + e;
  if (BarrierSum<D>(terms, b.u_trial) == kInf) return kInf;
  b.x = v;
  b.u = b.u_trial;
  b.Qx.noalias() = problem.Q * v;
  FindSupports<D>(terms, &b);
  const double value = Evaluate<D>(terms, &b) + ObjectiveOffset(problem, cone);
  if (gradient != nullptr) *gradient = b.g;
  if (hessian != nullptr) *hessian = b.H.selfadjointView<Eigen::Lower>();
  return value;
}

// Throws io::InputError for `field` unless `condition`. `expected` is a message, or a callable that
// builds one (only on failure, so that validation does not allocate).
void Require(bool condition, const char* field, const char* expected) {
  if (!condition) throw io::InputError("", field, expected);
}
template <typename Message>
void Require(bool condition, const char* field, const Message& expected) {
  if (!condition) throw io::InputError("", field, expected());
}

void ValidateKappa(double kappa) {
  Require(std::isfinite(kappa) && kappa > 0.0, "kappa", "a finite positive barrier weight");
}

void ValidateOptions(const BarrierOptions& options) {
  ValidateKappa(options.kappa);
  Require(options.max_newton_iterations >= 1, "max_newton_iterations", "at least 1");
  Require(options.newton_decrement_tol > 0.0, "newton_decrement_tol", "a positive tolerance");
  Require(options.armijo_fraction > 0.0 && options.armijo_fraction < 0.5, "armijo_fraction",
          "a value in (0, 0.5)");
  Require(options.backtracking_factor > 0.0 && options.backtracking_factor < 1.0,
          "backtracking_factor", "a value in (0, 1)");
  Require(options.max_line_search_steps >= 1, "max_line_search_steps", "at least 1");
  Require(options.phase1_tol > 0.0, "phase1_tol", "a positive tolerance");
}

// Whether every entry is finite: x · 0 is 0 for finite x and NaN otherwise (a vectorized sum,
// unlike Eigen's allFinite).
bool AllFinite(const Eigen::MatrixXd& m) { return (m.array() * 0.0).sum() == 0.0; }

// The number of dual parameters k_dual for `num_dual_parameters` of k (throws unless ≤ k), and
// whether the workspace holds a converged solve of a problem shaped like `problem`.
int DualParameters(int num_dual_parameters, int k) {
  Require(num_dual_parameters <= k, "num_dual_parameters", [&] {
    return "at most the tangent's " + std::to_string(k) + " parameters (negative: all)";
  });
  return num_dual_parameters < 0 ? k : num_dual_parameters;
}
bool HoldsSolution(const StepProblem& problem, const BarrierWorkspace::Buffers& w) {
  return w.converged && w.num_velocities == problem.num_velocities() &&
         w.num_contacts == problem.num_contacts() && w.tangent_dim == problem.tangent_dim;
}

}  // namespace

void ValidateTangent(const StepProblem& problem, const StepProblemTangent& tangent,
                     bool check_entries) {
  const auto k = tangent.dtau.cols();
  Require(tangent.dtau.rows() == problem.num_velocities() &&
              (!check_entries || AllFinite(tangent.dtau)),
          "dtau", [&] {
            return "a finite matrix with " + std::to_string(problem.num_velocities()) + " rows";
          });
  Require(tangent.dphi.rows() == problem.num_contacts() && tangent.dphi.cols() == k &&
              (!check_entries || AllFinite(tangent.dphi)),
          "dphi", [&] {
            return "a finite " + std::to_string(problem.num_contacts()) + "x" + std::to_string(k) +
                   " matrix (one column per parameter, as dtau)";
          });
  Require(tangent.dJc.empty() || static_cast<Eigen::Index>(tangent.dJc.size()) == k, "dJc",
          [&] { return "empty or " + std::to_string(k) + " matrices (one per parameter)"; });
  for (const Eigen::MatrixXd& dJ : tangent.dJc) {
    Require(dJ.rows() == problem.Jc.rows() && dJ.cols() == problem.Jc.cols() &&
                (!check_entries || AllFinite(dJ)),
            "dJc", "finite matrices shaped like Jc");
  }
}

void ValidateTangent(const StepProblem& problem, const StepProblemTangentTransposed& tangent,
                     bool check_entries) {
  const auto k = tangent.dtau_t.rows();
  Require(tangent.dtau_t.cols() == problem.num_velocities() &&
              (!check_entries || AllFinite(tangent.dtau_t)),
          "dtau_t", [&] {
            return "a finite matrix with " + std::to_string(problem.num_velocities()) + " columns";
          });
  Require(tangent.dphi_t.cols() == problem.num_contacts() && tangent.dphi_t.rows() == k &&
              (!check_entries || AllFinite(tangent.dphi_t)),
          "dphi_t", [&] {
            return "a finite " + std::to_string(k) + "x" + std::to_string(problem.num_contacts()) +
                   " matrix (one row per parameter, as dtau_t)";
          });
}

const char* ToString(BarrierStatus status) {
  switch (status) {
    case BarrierStatus::kConverged:
      return "converged";
    case BarrierStatus::kMaxIterations:
      return "max_iterations";
    case BarrierStatus::kLineSearchFailed:
      return "line_search_failed";
    case BarrierStatus::kInfeasibleStart:
      return "infeasible_start";
    case BarrierStatus::kNumericalFailure:
      break;
  }
  return "numerical_failure";
}

std::string BarrierResult::Summary() const {
  std::ostringstream out;
  out << ToString(status) << ": " << newton_iterations << " Newton steps (" << phase1_iterations
      << " phase 1, " << continuation_stages << " continuation stages), kappa " << kappa
      << ", decrement " << newton_decrement << ", stationarity residual " << stationarity_residual;
  return out.str();
}

void SolveBarrierStep(const StepProblem& problem, const BarrierOptions& options,
                      BarrierWorkspace* workspace, BarrierResult* result,
                      const Eigen::VectorXd* v_guess) {
  // A call that throws leaves no converged solve behind for the derivatives.
  workspace->buffers().converged = false;
  ValidateStepProblem(problem, options.check_entries);
  ValidateOptions(options);
  if (v_guess != nullptr) {
    Require(v_guess->size() == problem.num_velocities() && v_guess->allFinite(), "v_guess", [&] {
      return "a finite vector of " + std::to_string(problem.num_velocities()) + " velocities";
    });
  }
  BarrierWorkspace::Buffers& w = workspace->buffers();
  w.Resize(problem);
  w.check_entries = options.check_entries;
  if (problem.tangent_dim == 1) {
    Solve<1>(problem, options, v_guess, &w, result);
  } else {
    Solve<2>(problem, options, v_guess, &w, result);
  }
}

bool ComputeBarrierStepDerivatives(const StepProblem& problem, const StepProblemTangent& tangent,
                                   BarrierWorkspace* workspace, StepDerivatives* derivatives,
                                   int num_dual_parameters) {
  BarrierWorkspace::Buffers& w = workspace->buffers();
  ValidateTangent(problem, tangent, w.check_entries);
  const int k = static_cast<int>(tangent.dtau.cols());
  const int k_dual = DualParameters(num_dual_parameters, k);
  if (!HoldsSolution(problem, w)) return false;
  if (problem.tangent_dim == 1) {
    Differentiate<1>(problem, tangent, k_dual, &w, derivatives);
  } else {
    Differentiate<2>(problem, tangent, k_dual, &w, derivatives);
  }
  return true;
}

bool ComputeBarrierStepDerivatives(const StepProblem& problem,
                                   const StepProblemTangentTransposed& tangent,
                                   BarrierWorkspace* workspace, StepDerivatives* derivatives,
                                   int num_dual_parameters) {
  BarrierWorkspace::Buffers& w = workspace->buffers();
  ValidateTangent(problem, tangent, w.check_entries);
  const int k = static_cast<int>(tangent.dtau_t.rows());
  const int k_dual = DualParameters(num_dual_parameters, k);
  if (!HoldsSolution(problem, w)) return false;
  const int r = problem.rows_per_contact();
  derivatives->dv.resize(problem.num_velocities(), k);
  derivatives->dlambda.resize(r * problem.num_contacts(), k_dual);
  int first = 0, last = 0;
  NonzeroRowRange(tangent.dphi_t, &first, &last);
  w.dv_t = w.kappa * tangent.dtau_t;
  if (problem.tangent_dim == 1) {
    DifferentiateTransposed<1>(problem, tangent.dphi_t, first, last, k_dual, &w, derivatives);
  } else {
    DifferentiateTransposed<2>(problem, tangent.dphi_t, first, last, k_dual, &w, derivatives);
  }
  return true;
}

double EvaluateBarrierObjective(const StepProblem& problem, ConeModel cone, double kappa,
                                const Eigen::VectorXd& v, Eigen::VectorXd* gradient,
                                Eigen::MatrixXd* hessian) {
  ValidateStepProblem(problem);
  ValidateKappa(kappa);
  Require(v.size() == problem.num_velocities() && v.allFinite(), "v", [&] {
    return "a finite vector of " + std::to_string(problem.num_velocities()) + " velocities";
  });
  return problem.tangent_dim == 1
             ? EvaluateObjective<1>(problem, cone, kappa, v, gradient, hessian)
             : EvaluateObjective<2>(problem, cone, kappa, v, gradient, hessian);
}

}  // namespace contactplan::sim
