#include "contactplan/opt/conic_solver.h"

#include <Eigen/LU>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "contactplan/io/clock.h"
#include "contactplan/io/error.h"
#include "contactplan/opt/cones.h"
#include "contactplan/opt/kkt.h"

namespace contactplan::opt {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kSqrtEps = 1.4901161193847656e-08;
// The infeasible method gives up (for the embedding) when its iterate has grown by this factor.
constexpr double kDivergence = 1e12;
// Each correction of the infeasible method's direction: conjugate-gradient iterations and the
// residual reduction that ends them early.
constexpr int kPcgIterations = 40;
constexpr double kPcgReduction = 1e-6;
// DualCleanUp runs while ‖Aᵀz + c‖∞ exceeds this fraction of the feasibility tolerance; the
// direction's dual row is refined to this fraction of the level that could matter (refine_target).
constexpr double kCleanUpThreshold = 1e-2;
constexpr double kRefineThreshold = 1e-2;
// The infeasible method gives up when its merit has not halved in this many iterations.
constexpr int kStallIterations = 10;

using SpMat = Eigen::SparseMatrix<double>;

void Require(bool ok, const char* field, const char* expected) {
  if (!ok) throw io::InputError("", field, expected);
}

void Require(bool ok, const char* field, const std::string& expected) {
  if (!ok) throw io::InputError("", field, expected);
}

bool AllFinite(const double* v, Eigen::Index size) {
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// True when every stored value of `a` (compressed or not) is finite.
bool AllFinite(const Eigen::SparseMatrix<double>& a) {
  for (Eigen::Index j = 0; j < a.outerSize(); ++j) {
    const Eigen::Index begin = a.outerIndexPtr()[j];
    const Eigen::Index count =
        a.isCompressed() ? a.outerIndexPtr()[j + 1] - begin : a.innerNonZeroPtr()[j];
    if (!AllFinite(a.valuePtr() + begin, count)) return false;
  }
  return true;
}

double InfNorm(const Eigen::VectorXd& v) { return v.size() ? v.lpNorm<Eigen::Infinity>() : 0.0; }

bool SamePattern(const SpMat& a, const SpMat& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
  return std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1, b.outerIndexPtr()) &&
         std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), b.innerIndexPtr());
}

// Validates the options (field names as in SolverOptions): tolerances, limits and factors in their
// meaningful ranges (NaN fails every comparison).
void Validate(const SolverOptions& o) {
  Require(o.tol_gap_abs > 0.0 && o.tol_gap_rel > 0.0 && o.tol_feas > 0.0 && o.tol_infeas > 0.0,
          "tolerances", "positive tol_gap_abs, tol_gap_rel, tol_feas and tol_infeas");
  Require(o.max_iterations >= 1, "max_iterations", "at least 1");
  Require(o.time_limit_s >= 0.0, "time_limit_s", "a wall time ≥ 0 (0: stop at the first check)");
  Require(o.equilibrate_iterations >= 0, "equilibrate_iterations", "at least 0");
  Require(o.equilibrate_min_scaling > 0.0 && o.equilibrate_min_scaling <= 1.0 &&
              o.equilibrate_max_scaling >= 1.0 && std::isfinite(o.equilibrate_max_scaling),
          "equilibrate_min_scaling", "0 < equilibrate_min_scaling ≤ 1 ≤ equilibrate_max_scaling");
  Require(o.static_regularization >= 0.0 && std::isfinite(o.static_regularization),
          "static_regularization", "a finite value ≥ 0");
  Require(o.dynamic_regularization_eps >= 0.0 && o.dynamic_regularization_delta > 0.0 &&
              std::isfinite(o.dynamic_regularization_delta),
          "dynamic_regularization_delta", "eps ≥ 0 and a finite delta > 0");
  Require(o.refinement_max_iterations >= 0, "refinement_max_iterations", "at least 0");
  Require(o.refinement_reltol >= 0.0 && o.refinement_abstol >= 0.0, "refinement_reltol",
          "refinement tolerances ≥ 0");
  Require(o.refinement_stop_ratio >= 1.0, "refinement_stop_ratio", "a factor ≥ 1");
  Require(o.step_fraction > 0.0 && o.step_fraction < 1.0, "step_fraction", "a value in (0, 1)");
  Require(o.min_step > 0.0 && o.min_step < 1.0, "min_step", "a value in (0, 1)");
  Require(o.dense_max_dimension >= 0, "dense_max_dimension", "at least 0");
  Require(o.warm_start_margin > 0.0 && std::isfinite(o.warm_start_margin), "warm_start_margin",
          "a finite positive margin");
}

// Validates dimensions, finiteness and cones (field names as in ConicProblem). Messages are built
// only on failure, so a valid problem is checked without heap allocation.
void Validate(const ConicProblem& pr) {
  const ConeSpec& k = pr.cones;
  Require(k.zero >= 0 && k.nonnegative >= 0, "cones", "nonnegative zero and nonnegative counts");
  for (int d : k.second_order) Require(d >= 1, "cones", "second-order cone dimensions ≥ 1");
  for (int d : k.rotated) Require(d >= 2, "cones", "rotated second-order cone dimensions ≥ 2");
  for (int p : k.psd) Require(p >= 1, "cones", "PSD cone sides ≥ 1");
  const Eigen::Index n = pr.c.size(), m = pr.b.size();
  if (k.rows() != m) {
    Require(false, "b",
            "length equal to the number of cone rows (" + std::to_string(k.rows()) + "), got " +
                std::to_string(m));
  }
  if (pr.A.rows() != m || pr.A.cols() != n) {
    Require(
        false, "A",
        "a " + std::to_string(m) + "×" + std::to_string(n) + " matrix (rows of b × length of c)");
  }
  const bool p_empty = pr.P.rows() == 0 && pr.P.cols() == 0;
  if (!p_empty && (pr.P.rows() != n || pr.P.cols() != n)) {
    Require(false, "P", "an empty or " + std::to_string(n) + "×" + std::to_string(n) + " matrix");
  }
  Require(AllFinite(pr.c.data(), n), "c", "finite values");
  Require(AllFinite(pr.b.data(), m), "b", "finite values");
  Require(AllFinite(pr.A), "A", "finite values");
  for (int j = 0; j < pr.P.outerSize(); ++j) {
    for (SpMat::InnerIterator it(pr.P, j); it; ++it) {
      Require(std::isfinite(it.value()), "P", "finite values");
      if (it.row() > j) {
        Require(false, "P",
                "the upper triangle only (entry below the diagonal at (" +
                    std::to_string(it.row()) + ", " + std::to_string(j) + "))");
      }
    }
  }
}

}  // namespace

bool operator==(const SolverOptions& a, const SolverOptions& b) {
  // A field added to SolverOptions changes its size (on LP64 platforms): compare it here too.
  static_assert(sizeof(SolverOptions) == 168, "compare every SolverOptions field");
  const auto fields = [](const SolverOptions& o) {
    return std::tie(o.tol_gap_abs, o.tol_gap_rel, o.tol_feas, o.tol_infeas, o.max_iterations,
                    o.time_limit_s, o.verbosity, o.equilibrate, o.equilibrate_iterations,
                    o.equilibrate_min_scaling, o.equilibrate_max_scaling, o.static_regularization,
                    o.dynamic_regularization_eps, o.dynamic_regularization_delta,
                    o.refinement_max_iterations, o.refinement_reltol, o.refinement_abstol,
                    o.refinement_stop_ratio, o.step_fraction, o.min_step, o.kkt_method,
                    o.dense_max_dimension, o.warm_start_margin);
  };
  return fields(a) == fields(b);
}

const char* ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kSolved:
      return "solved";
    case SolveStatus::kPrimalInfeasible:
      return "primal_infeasible";
    case SolveStatus::kDualInfeasible:
      return "dual_infeasible";
    case SolveStatus::kMaxIterations:
      return "max_iterations";
    case SolveStatus::kTimeLimit:
      return "time_limit";
    case SolveStatus::kNumericalError:
      return "numerical_error";
  }
  return "numerical_error";
}

std::string SolveResult::summary() const {
  char buf[400];
  std::snprintf(buf, sizeof(buf),
                "status %s after %d iterations (%.3g s): primal %.10g, dual %.10g, gap %.3e, "
                "primal residual %.3e, dual residual %.3e",
                ToString(status), iterations, solve_time_s, primal_objective, dual_objective, gap,
                primal_residual, dual_residual);
  return buf;
}

struct ConicSolver::Impl {
  // Problem in the user's coordinates (P normalized to n×n upper, compressed).
  ConicProblem orig;
  SolverOptions opt;
  int n = 0, m = 0;
  bool setup_done = false;

  // Rotated cones: first row of each; the internal rows (r, r+1) are ((t₁+t₂)/√2, (t₁−t₂)/√2).
  std::vector<int> rotated_rows;
  struct MapEntry {
    int dst, src;
    double coef;
  };
  // Internal A values = Σ coef · A values (empty without rotated cones: the internal A is A).
  std::vector<MapEntry> a_map;

  // Equilibrated internal data: x = D x̂, s = E⁻¹ ŝ, y = E ŷ / cs. The dense path equilibrates
  // (and solves with) the dense copies Pd (both triangles) and Ad; its Phat, Ahat keep the
  // internal, unequilibrated values.
  SpMat Phat, Ahat;
  Eigen::VectorXd chat, bhat, b_int, D, E;
  double cs = 1.0;
  double norm_b = 0.0, norm_c = 0.0;
  Eigen::MatrixXd Pd, Ad;  // Dense copies (dense path).
  KktMethod method = KktMethod::kDense;
  bool dense = false;
  // Infeasible primal-dual method with separate step lengths (τ = 1, no κ) before the embedding:
  // the normal-equations path with P = 0. `embedding` tells which method the iterate belongs to.
  bool infeasible_ipm = false;
  bool embedding = true;
  double alpha_d_last = 0.0;  // Infeasible method: the last dual step (verbosity output).
  // TerminationTest: max of the relative primal and dual residuals and gap (its tolerances' units).
  double merit = kInf;
  double refine_target = 0.0;  // TerminationTest: user units of ‖Aᵀz + c‖∞ (infeasible method).
  io::Clock::time_point start_time;

  ConeSet cones;
  // Kept across Setup calls of the same method, so that a new Analyze reuses its workspaces.
  std::unique_ptr<KktSolver> kkt;
  KktMethod kkt_method = KktMethod::kAuto;            // The method kkt was made for.
  NormalKkt* normal_kkt = nullptr;                    // kkt on the infeasible method's path.
  Eigen::VectorXd pcg_r, pcg_p, pcg_q, pcg_w, pcg_m;  // SchurPcg work.
  KktRegularization reg;

  // Iterate of the homogeneous embedding (scaled space).
  Eigen::VectorXd x, z, s;
  double tau = 1.0, kappa = 1.0;

  // Work vectors (allocated in Setup).
  Eigen::VectorXd Px, Ax, Atz, rx, rz, x1, z1, x2, z2, dx, dz, ds, ds_s, dz_s, ds_aff_s, dz_aff_s,
      d_s, e_m, t_m, u_m, v_tau, t_n, u_n, rhs_x, rhs_z, ref_ex, ref_ez, ref_cx, ref_cz, ref_tn,
      ref_tm, ref_sz, col_scale, row_scale, orig_n, orig_m;
  double r_tau = 0.0, xPx = 0.0, tau_denominator = -1.0;
  double dtau = 0.0, dkappa = 0.0;

  SolveResult result;
  bool solved = false;
  bool derivative_factored = false;
  // Derivative system M = [P, AᵀDΠ; A, DΠ − I] at the solution (equilibrated), factored by LU.
  SpMat Dpi, deriv_M;
  Eigen::MatrixXd deriv_Md;  // M itself on the dense path.
  Eigen::MatrixXd deriv_rhs, deriv_sol;
  Eigen::PartialPivLU<Eigen::MatrixXd> deriv_dense;
  Eigen::SparseLU<SpMat> deriv_sparse;

  void BuildStructure(const ConicProblem& problem);
  void LoadValues();
  void Equilibrate();
  // col_scale[j] = ‖column j of P‖∞ (P symmetric), then with `with_a` the maximum with
  // ‖column j of A‖∞ and row_scale[i] = ‖row i of A‖∞, on the equilibrated data.
  void DataInfNorms(bool with_a);
  // P ← diag(col_scale) P diag(col_scale), A ← diag(row_scale) A diag(col_scale), each entry
  // multiplied by the product of its two factors.
  void ScaleData();
  // (a, b) ↦ ((a + b)/√2, (a − b)/√2) on the first two rows of every rotated cone, in each column
  // (its own inverse).
  void ApplyRotation(Eigen::Ref<Eigen::MatrixXd> v) const;
  void MulP(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;
  void MulA(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;
  void MulAt(const Eigen::VectorXd& v, Eigen::VectorXd* out) const;
  bool FactorKkt();
  // NT scaling at (s, z) and the KKT factorization, then the time limit: false with *status set
  // (numerical error, time limit) when the iteration has to stop.
  bool ScaleAndFactor(SolveStatus* status);
  void SolveKkt(const Eigen::VectorXd& bx, const Eigen::VectorXd& bz, Eigen::VectorXd* ox,
                Eigen::VectorXd* oz);
  void InfeasibleDirection();
  void DualCleanUp(double alpha_d);
  void SchurPcg(const Eigen::VectorXd& r, Eigen::VectorXd* out);
  void ColdStart();
  void WarmStart(const Eigen::VectorXd& x0, const Eigen::VectorXd& s0, const Eigen::VectorXd& y0);
  void ComputeResiduals();
  void NewtonStep(double f, double d_kappa);
  double MaxStep(double alpha_max) const;
  double Elapsed() const;
  // Computes the residuals and applies the stopping rules (SolverOptions); true with *status set
  // when the solve ends at iteration `iter`.
  bool TerminationTest(int iter, double alpha, SolveStatus* status);
  // The stopping rule's residual tests on the solution as Finalize reports it.
  bool UserResidualsWithin(double pres_scale, double dres_scale);
  // r.x, r.s, r.y = the iterate x/τ, s/τ, z/τ in the problem's coordinates (equilibration undone,
  // rotated cones mapped back).
  void UnscaleIterate(SolveResult* r) const;
  SolveStatus IterateEmbedding(int* iter);
  void InfeasibleStart();
  void InfeasibleNewtonStep();
  SolveStatus IterateInfeasible(int* iter);
  const SolveResult& Run(bool warm, const Eigen::VectorXd* x0, const Eigen::VectorXd* s0,
                         const Eigen::VectorXd* y0);
  void Finalize(SolveStatus status, int iterations, double seconds);
  void EnsureDerivativeFactor();
  Eigen::VectorXd SolveDerivative(const Eigen::VectorXd& rhs, bool transpose);
  // deriv_sol = M⁻¹ deriv_rhs.
  void SolveDerivativeColumns();
};

void ConicSolver::Impl::ApplyRotation(Eigen::Ref<Eigen::MatrixXd> v) const {
  const double h = 1.0 / std::sqrt(2.0);
  for (int r : rotated_rows) {
    for (Eigen::Index j = 0; j < v.cols(); ++j) {
      const double a = v(r, j), b = v(r + 1, j);
      v(r, j) = h * (a + b);
      v(r + 1, j) = h * (a - b);
    }
  }
}

void ConicSolver::Impl::BuildStructure(const ConicProblem& problem) {
  orig = problem;
  n = static_cast<int>(problem.c.size());
  m = static_cast<int>(problem.b.size());
  if (orig.P.rows() == 0) orig.P.resize(n, n);
  orig.P.makeCompressed();
  orig.A.makeCompressed();
  const ConeSpec& k = orig.cones;
  std::vector<int> soc = k.second_order;
  rotated_rows.clear();
  int row = k.zero + k.nonnegative;
  for (int d : k.second_order) row += d;
  for (int d : k.rotated) {
    rotated_rows.push_back(row);
    soc.push_back(d);
    row += d;
  }
  cones.Init(k.zero, k.nonnegative, soc, k.psd);

  // Internal A = T A (T mixes the first two rows of each rotated cone): pattern = row union.
  a_map.clear();
  if (rotated_rows.empty()) {
    Ahat = orig.A;
  } else {
    a_map.reserve(2 * static_cast<size_t>(orig.A.nonZeros()));
    std::vector<int> pair_of(m, -1);  // Row → first row of its rotated pair.
    for (int r : rotated_rows) pair_of[r] = pair_of[r + 1] = r;
    struct Source {
      int row, col, src;
      double coef;
    };
    std::vector<Source> sources;
    sources.reserve(a_map.capacity());
    const double h = 1.0 / std::sqrt(2.0);
    for (int j = 0; j < n; ++j) {
      for (int kk = orig.A.outerIndexPtr()[j]; kk < orig.A.outerIndexPtr()[j + 1]; ++kk) {
        const int i = orig.A.innerIndexPtr()[kk];
        if (pair_of[i] < 0) {
          sources.push_back({i, j, kk, 1.0});
        } else {
          const int r = pair_of[i];
          sources.push_back({r, j, kk, h});
          sources.push_back({r + 1, j, kk, i == r ? h : -h});
        }
      }
    }
    std::vector<Eigen::Triplet<double>> trips;
    trips.reserve(sources.size());
    for (const Source& src : sources) trips.emplace_back(src.row, src.col, 1.0);
    Ahat.resize(m, n);
    Ahat.setFromTriplets(trips.begin(), trips.end());
    Ahat.makeCompressed();
    for (const Source& src : sources) {
      const int* begin = Ahat.innerIndexPtr() + Ahat.outerIndexPtr()[src.col];
      const int* end = Ahat.innerIndexPtr() + Ahat.outerIndexPtr()[src.col + 1];
      const int dst =
          static_cast<int>(std::lower_bound(begin, end, src.row) - Ahat.innerIndexPtr());
      a_map.push_back({dst, src.src, src.coef});
    }
  }
  Phat = orig.P;

  method = opt.kkt_method;
  ReducedPattern reduced;  // Built by kAuto's choice, for SparseNormalKkt.
  if (method == KktMethod::kAuto) {
    int psd_rows = 0;
    for (const ConeSet::Block& b : cones.psd_blocks()) psd_rows += b.dim;
    if (Phat.nonZeros() == 0 && m > 0 && 2 * psd_rows >= m) {
      method = KktMethod::kNormalEquations;
    } else if (n + m <= opt.dense_max_dimension) {
      method = KktMethod::kDense;
    } else if (ReducedKktIsSmaller(Phat, Ahat, cones, &reduced)) {
      method = KktMethod::kSparseNormal;
    } else {
      method = KktMethod::kSparse;
    }
  }
  dense = method == KktMethod::kDense;
  infeasible_ipm =
      method == KktMethod::kNormalEquations && Phat.nonZeros() == 0 && cones.zero_rows() == 0;
  if (kkt == nullptr || kkt_method != method) {
    if (dense) {
      kkt = std::make_unique<DenseKkt>();
    } else if (method == KktMethod::kNormalEquations) {
      kkt = std::make_unique<NormalKkt>();
    } else if (method == KktMethod::kSparseNormal) {
      kkt = std::make_unique<SparseNormalKkt>();
    } else {
      kkt = std::make_unique<SparseKkt>();
    }
    kkt_method = method;
  }
  normal_kkt = infeasible_ipm ? static_cast<NormalKkt*>(kkt.get()) : nullptr;
  if (dense) {
    Pd.setZero(n, n);
    Ad.setZero(m, n);
  } else {
    Pd.resize(0, 0);
    Ad.resize(0, 0);
  }
  for (Eigen::VectorXd* v : {&x,    &Px,  &Atz,   &rx,     &x1,     &x2,     &dx,        &v_tau,
                             &t_n,  &u_n, &rhs_x, &ref_ex, &ref_cx, &ref_tn, &col_scale, &orig_n,
                             &chat, &D,   &pcg_r, &pcg_p,  &pcg_q,  &pcg_w}) {
    v->setZero(n);
  }
  for (Eigen::VectorXd* v :
       {&z,      &s,        &Ax,       &rz,        &z1,     &z2,   &dz,    &ds,    &ds_s,
        &dz_s,   &ds_aff_s, &dz_aff_s, &d_s,       &e_m,    &t_m,  &u_m,   &rhs_z, &ref_ez,
        &ref_cz, &ref_tm,   &ref_sz,   &row_scale, &orig_m, &bhat, &b_int, &E,     &pcg_m}) {
    v->setZero(m);
  }
  result.x.setZero(n);
  result.s.setZero(m);
  result.y.setZero(m);
  cones.Identity(&e_m);
  if (method == KktMethod::kSparseNormal && !reduced.cliques.empty()) {
    static_cast<SparseNormalKkt*>(kkt.get())->Analyze(Phat, Ahat, cones, std::move(reduced));
  } else {
    kkt->Analyze(Phat, Ahat, cones);
  }
}

void ConicSolver::Impl::DataInfNorms(bool with_a) {
  if (dense) {
    // Column by column, and the rows of A as one column-wise sweep (vectorized).
    for (int j = 0; j < n; ++j) {
      double max_j = Pd.col(j).cwiseAbs().maxCoeff();
      if (with_a && m > 0) max_j = std::max(max_j, Ad.col(j).cwiseAbs().maxCoeff());
      col_scale[j] = max_j;
    }
    if (with_a && m > 0) {
      row_scale.setZero();
      for (int j = 0; j < n; ++j) row_scale = row_scale.cwiseMax(Ad.col(j).cwiseAbs());
    }
    return;
  }
  const double* pv = Phat.valuePtr();
  const double* av = Ahat.valuePtr();
  const int* pi = Phat.innerIndexPtr();
  const int* po = Phat.outerIndexPtr();
  const int* ai = Ahat.innerIndexPtr();
  const int* ao = Ahat.outerIndexPtr();
  col_scale.setZero();
  if (with_a) row_scale.setZero();
  // Column j's maximum is accumulated locally: P is upper triangular, so earlier columns never
  // reach row j, and later ones update the value stored here.
  for (int j = 0; j < n; ++j) {
    double max_j = col_scale[j];
    for (int k = po[j]; k < po[j + 1]; ++k) {
      const double a = std::abs(pv[k]);
      max_j = std::max(max_j, a);
      if (pi[k] != j) col_scale[pi[k]] = std::max(col_scale[pi[k]], a);
    }
    if (with_a) {
      for (int k = ao[j]; k < ao[j + 1]; ++k) {
        const double a = std::abs(av[k]);
        max_j = std::max(max_j, a);
        row_scale[ai[k]] = std::max(row_scale[ai[k]], a);
      }
    }
    col_scale[j] = max_j;
  }
}

void ConicSolver::Impl::ScaleData() {
  if (dense) {
    for (int j = 0; j < n; ++j) {
      Pd.col(j).array() *= col_scale.array() * col_scale[j];
      Ad.col(j).array() *= row_scale.array() * col_scale[j];
    }
    return;
  }
  double* pv = Phat.valuePtr();
  double* av = Ahat.valuePtr();
  const int* pi = Phat.innerIndexPtr();
  const int* po = Phat.outerIndexPtr();
  const int* ai = Ahat.innerIndexPtr();
  const int* ao = Ahat.outerIndexPtr();
  for (int j = 0; j < n; ++j) {
    const double scale_j = col_scale[j];
    for (int k = po[j]; k < po[j + 1]; ++k) pv[k] *= col_scale[pi[k]] * scale_j;
    for (int k = ao[j]; k < ao[j + 1]; ++k) av[k] *= row_scale[ai[k]] * scale_j;
  }
}

void ConicSolver::Impl::Equilibrate() {
  D.setOnes();
  E.setOnes();
  cs = 1.0;
  const double lo = opt.equilibrate_min_scaling, hi = opt.equilibrate_max_scaling;
  // v ← min(max(1/√v, lo), hi) where v > 0, else 1 (vectorized).
  const auto clamp_inv_sqrt = [lo, hi](Eigen::VectorXd* v) {
    v->array() = (v->array() > 0.0).select(v->array().sqrt().inverse().max(lo).min(hi), 1.0);
  };
  for (int it = 0; opt.equilibrate && it < opt.equilibrate_iterations; ++it) {
    DataInfNorms(true);
    clamp_inv_sqrt(&col_scale);
    clamp_inv_sqrt(&row_scale);
    // One scale per second-order / PSD cone keeps the cone invariant.
    for (const auto* blocks : {&cones.second_order_blocks(), &cones.psd_blocks()}) {
      for (const ConeSet::Block& b : *blocks) {
        row_scale.segment(b.offset, b.dim).setConstant(row_scale.segment(b.offset, b.dim).mean());
      }
    }
    ScaleData();
    D.array() *= col_scale.array();
    E.array() *= row_scale.array();
  }
  chat.array() = D.array() * orig.c.array();
  bhat.array() = E.array() * b_int.array();
  if (opt.equilibrate && n > 0) {
    DataInfNorms(false);
    const double scale = std::max(col_scale.mean(), InfNorm(chat));
    cs = scale > 0.0 ? std::clamp(1.0 / scale, lo, hi) : 1.0;
    if (dense) {
      Pd *= cs;
    } else {
      double* pv = Phat.valuePtr();
      for (int k = 0; k < Phat.nonZeros(); ++k) pv[k] *= cs;
    }
    chat *= cs;
  }
}

void ConicSolver::Impl::LoadValues() {
  std::copy(orig.P.valuePtr(), orig.P.valuePtr() + orig.P.nonZeros(), Phat.valuePtr());
  double* av = Ahat.valuePtr();
  if (rotated_rows.empty()) {
    std::copy(orig.A.valuePtr(), orig.A.valuePtr() + orig.A.nonZeros(), av);
  } else {
    std::fill(av, av + Ahat.nonZeros(), 0.0);
    for (const MapEntry& e : a_map) av[e.dst] += e.coef * orig.A.valuePtr()[e.src];
  }
  b_int = orig.b;
  ApplyRotation(b_int);
  norm_b = InfNorm(b_int);
  norm_c = InfNorm(orig.c);
  if (dense) {
    Pd.setZero();
    for (int j = 0; j < n; ++j) {
      for (SpMat::InnerIterator it(Phat, j); it; ++it) {
        Pd(it.row(), j) = it.value();
        Pd(j, it.row()) = it.value();
      }
    }
    Ad.setZero();
    for (int j = 0; j < n; ++j) {
      for (SpMat::InnerIterator it(Ahat, j); it; ++it) Ad(it.row(), j) = it.value();
    }
  }
  Equilibrate();
  reg.static_delta = opt.static_regularization;
  reg.dynamic_eps = opt.dynamic_regularization_eps;
  reg.dynamic_delta = opt.dynamic_regularization_delta;
  solved = false;
  derivative_factored = false;
}

void ConicSolver::Impl::MulP(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  if (dense) {
    out->noalias() = Pd * v;
  } else {
    out->noalias() = Phat.selfadjointView<Eigen::Upper>() * v;
  }
}

void ConicSolver::Impl::MulA(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  if (dense) {
    out->noalias() = Ad * v;
  } else {
    out->noalias() = Ahat * v;
  }
}

void ConicSolver::Impl::MulAt(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  if (dense) {
    out->noalias() = Ad.transpose() * v;
  } else {
    out->noalias() = Ahat.transpose() * v;
  }
}

bool ConicSolver::Impl::ScaleAndFactor(SolveStatus* status) {
  if (!cones.UpdateScaling(s, z) || !FactorKkt()) {
    *status = SolveStatus::kNumericalError;
    return false;
  }
  if (Elapsed() > opt.time_limit_s) {
    *status = SolveStatus::kTimeLimit;
    return false;
  }
  return true;
}

bool ConicSolver::Impl::FactorKkt() {
  KktRegularization r = reg;
  for (int attempt = 0; attempt < 4; ++attempt) {
    if (kkt->Factor(Phat, Ahat, Pd, Ad, cones, r)) return true;
    r.static_delta *= 100.0;
  }
  return false;
}

void ConicSolver::Impl::SolveKkt(const Eigen::VectorXd& bx, const Eigen::VectorXd& bz,
                                 Eigen::VectorXd* ox, Eigen::VectorXd* oz) {
  kkt->Solve(cones, bx, bz, ox, oz);
  // The normal-equations path measures the z rows in the scaled frame, ê_z = W⁻ᵀ(b_z − A o_x) +
  // W o_z (= W⁻ᵀ e_z; zero-cone rows unscaled): there H = WᵀW is typically very ill-conditioned
  // and H o_z cannot be evaluated to the accuracy of o_z itself.
  const bool scaled = method == KktMethod::kNormalEquations;
  const int m0 = cones.zero_rows();
  double norm_bz = InfNorm(bz);
  if (scaled) {
    cones.ApplyWinvT(bz, &ref_tm);
    norm_bz = std::max(InfNorm(ref_tm), InfNorm(bz.head(m0)));
  }
  const double norm_rhs = std::max(InfNorm(bx), norm_bz);
  const double target = opt.refinement_abstol + opt.refinement_reltol * norm_rhs;
  double previous = kInf;
  for (int k = 0; k <= opt.refinement_max_iterations; ++k) {
    // Residual of the unregularized system [P Aᵀ; A −H].
    MulP(*ox, &ref_ex);
    MulAt(*oz, &ref_tn);
    ref_ex = bx - ref_ex - ref_tn;
    MulA(*ox, &ref_ez);
    double norm_z;
    if (scaled) {
      ref_ez = bz - ref_ez;
      cones.ApplyWinvT(ref_ez, &ref_tm);
      cones.ApplyW(*oz, &ref_sz);
      ref_sz += ref_tm;
      ref_sz.head(m0) = ref_ez.head(m0);
      norm_z = InfNorm(ref_sz);
    } else {
      cones.ApplyH(*oz, &ref_tm);
      ref_ez = bz - ref_ez + ref_tm;
      norm_z = InfNorm(ref_ez);
    }
    const double norm = std::max(InfNorm(ref_ex), norm_z);
    if (!(norm < previous)) {
      if (k > 0) {
        *ox -= ref_cx;
        *oz -= ref_cz;
      }
      return;
    }
    if (norm <= target || k == opt.refinement_max_iterations) return;
    // The dense and sparse paths stop at a pass that gained too little; on the normal-equations
    // path (ill-conditioned H) every further decrease counts.
    if (!scaled && k > 0 && norm * opt.refinement_stop_ratio > previous) return;
    previous = norm;
    if (scaled) {
      cones.ApplyWt(ref_sz, &ref_ez);
      ref_ez.head(m0) = ref_sz.head(m0);
    }
    kkt->Solve(cones, ref_ex, ref_ez, &ref_cx, &ref_cz);
    *ox += ref_cx;
    *oz += ref_cz;
  }
}

void ConicSolver::Impl::ColdStart() {
  // Clarabel's symmetric initialization: with H = I on the nonzero cones,
  //   [P Aᵀ; A −I][x; −s] = [0; b]   and   [P Aᵀ; A −I][·; z] = [−c; 0],
  // then s and z shifted into the interior; τ = κ = 1.
  cones.UpdateScaling(e_m, e_m);
  tau = kappa = 1.0;
  if (!FactorKkt()) {
    x.setZero();
    s = e_m;
    z = e_m;
    return;
  }
  rhs_x.setZero();
  SolveKkt(rhs_x, bhat, &x, &u_m);
  s = -u_m;
  s.head(cones.zero_rows()).setZero();
  cones.ShiftToInterior(&s, kSqrtEps, 1.0);
  rhs_x = -chat;
  rhs_z.setZero();
  SolveKkt(rhs_x, rhs_z, &t_n, &z);
  cones.ShiftToInterior(&z, kSqrtEps, 1.0);
}

void ConicSolver::Impl::WarmStart(const Eigen::VectorXd& x0, const Eigen::VectorXd& s0,
                                  const Eigen::VectorXd& y0) {
  x.array() = x0.array() / D.array();
  s = s0;
  ApplyRotation(s);
  s.array() *= E.array();
  s.head(cones.zero_rows()).setZero();
  z = y0;
  ApplyRotation(z);
  z.array() *= cs / E.array();
  const double margin_s = opt.warm_start_margin * std::max(1.0, InfNorm(s));
  const double margin_z = opt.warm_start_margin * std::max(1.0, InfNorm(z));
  cones.ShiftToInterior(&s, margin_s, margin_s);
  cones.ShiftToInterior(&z, margin_z, margin_z);
  tau = 1.0;
  kappa = std::max(s.dot(z) / std::max(cones.degree(), 1), kSqrtEps);
}

void ConicSolver::Impl::ComputeResiduals() {
  MulP(x, &Px);
  MulA(x, &Ax);
  MulAt(z, &Atz);
  rx = Px + Atz + tau * chat;
  rz = Ax + s - tau * bhat;
  xPx = x.dot(Px);
  r_tau = kappa + chat.dot(x) + bhat.dot(z) + xPx / tau;
}

void ConicSolver::Impl::NewtonStep(double f, double d_kappa) {
  // Δs = −Wᵀ(λ \ d_s) − HΔz; with (x1, z1) = K⁻¹[−c; b] and (x2, z2) = K⁻¹[−f r_x; −f r_z +
  // Wᵀ(λ \ d_s)]: Δx = x2 + Δτ x1, Δz = z2 + Δτ z1, and Δτ from the linearized τ-equation.
  cones.LambdaDivide(d_s, &t_m);
  cones.ApplyWt(t_m, &u_m);
  rhs_x = -f * rx;
  rhs_z = u_m - f * rz;
  SolveKkt(rhs_x, rhs_z, &x2, &z2);
  const double numerator = -f * r_tau + d_kappa / tau - v_tau.dot(x2) - bhat.dot(z2);
  dtau = numerator / tau_denominator;
  dx = x2 + dtau * x1;
  dz = z2 + dtau * z1;
  cones.ApplyW(dz, &dz_s);
  if (method == KktMethod::kNormalEquations) {
    // Δs from the primal row, Δs = −f r_z + bΔτ − AΔx, so that the error of the solve goes to the
    // (scaled) complementarity equation W⁻ᵀΔs + WΔz = −λ \ d_s rather than to primal feasibility.
    MulA(dx, &ds);
    ds = dtau * bhat - f * rz - ds;
    ds.head(cones.zero_rows()).setZero();
    cones.ApplyWinvT(ds, &ds_s);
  } else {
    ds_s = -t_m - dz_s;
    cones.ApplyWt(ds_s, &ds);
  }
  dkappa = -(d_kappa + kappa * dtau) / tau;
}

double ConicSolver::Impl::MaxStep(double alpha_max) const {
  double alpha = cones.StepLength(ds_s, alpha_max);
  alpha = cones.StepLength(dz_s, alpha);
  if (dtau < 0.0) alpha = std::min(alpha, -tau / dtau);
  if (dkappa < 0.0) alpha = std::min(alpha, -kappa / dkappa);
  return alpha;
}

double ConicSolver::Impl::Elapsed() const { return io::SecondsSince(start_time); }

bool ConicSolver::Impl::TerminationTest(int iter, double alpha, SolveStatus* status) {
  ComputeResiduals();
  // Termination tests in the user's units.
  const double pres = m ? (rz.array() / E.array()).abs().maxCoeff() / tau : 0.0;
  const double dres = n ? (rx.array() / D.array()).abs().maxCoeff() / (cs * tau) : 0.0;
  const double norm_x = n ? (x.array() * D.array()).abs().maxCoeff() / tau : 0.0;
  const double norm_s = m ? (s.array() / E.array()).abs().maxCoeff() / tau : 0.0;
  const double norm_z = m ? (z.array() * E.array()).abs().maxCoeff() / (cs * tau) : 0.0;
  const double quad = 0.5 * xPx / (cs * tau * tau);
  const double pobj = quad + chat.dot(x) / (cs * tau);
  const double dobj = -quad - bhat.dot(z) / (cs * tau);
  const double gap = std::abs(pobj - dobj);
  if (opt.verbosity > 0) {
    std::fprintf(stderr, "%4d %14.6e %14.6e %10.2e %10.2e %10.2e %10.2e %9.2e\n", iter, pobj, dobj,
                 gap, pres, dres, embedding ? tau / kappa : alpha_d_last, alpha);
  }
  // The normal-equations path (SDPs) measures feasibility against the data alone, as the DIMACS
  // errors do: its iterates may grow large without the residuals having to shrink.
  const bool data_scaled = method == KktMethod::kNormalEquations;
  const double pres_scale = data_scaled ? norm_b : norm_b + norm_x + norm_s;
  const double dres_scale = data_scaled ? norm_c : norm_c + norm_x + norm_z;
  const bool feasible = (m == 0 || pres <= opt.tol_feas * std::max(1.0, pres_scale)) &&
                        dres <= opt.tol_feas * std::max(1.0, dres_scale);
  const double gap_scale = std::max(1.0, std::min(std::abs(pobj), std::abs(dobj)));
  const bool gap_ok = gap <= opt.tol_gap_abs || gap <= opt.tol_gap_rel * gap_scale;
  merit = std::max(
      {pres / std::max(1.0, pres_scale), dres / std::max(1.0, dres_scale), gap / gap_scale});
  // A dual residual r moves the gap cᵀx + bᵀz = sᵀz + rᵀx − zᵀr_z by up to ‖r‖∞‖x‖₁: the
  // infeasible method's directions are refined to well below both tolerances.
  if (!embedding) {
    const double norm1_x = (x.array() * D.array()).abs().sum() / tau;
    refine_target =
        kRefineThreshold * std::min(opt.tol_feas * std::max(1.0, dres_scale),
                                    opt.tol_gap_rel * gap_scale / std::max(1.0, norm1_x));
  }
  // On the normal-equations path the residuals must also hold as reported (Finalize: the user's
  // x = D x̂/τ, s, y and unequilibrated data), which for a huge x can be far above the internal
  // ones (the rounding of A x); the internal residuals alone do not make a solution.
  if (feasible && gap_ok && (!data_scaled || UserResidualsWithin(pres_scale, dres_scale))) {
    *status = SolveStatus::kSolved;
    return true;
  }
  // Certificates: without the embedding (τ = 1) the tests read z and x themselves, so they fire
  // when −bᵀz (cᵀx) has outgrown the residual ‖Aᵀz + c‖ (‖Ax + s − b‖) by 1/tol_infeas.
  const double btz = bhat.dot(z);
  if (btz < 0.0 && m > 0) {
    const double norm_aty = (Atz.array() / D.array()).abs().maxCoeff();
    const double norm_y = (z.array() * E.array()).abs().maxCoeff();
    if (norm_aty <= opt.tol_infeas * std::max(-btz, norm_y)) {
      *status = SolveStatus::kPrimalInfeasible;
      return true;
    }
  }
  const double ctx = chat.dot(x);
  if (ctx < 0.0 && n > 0) {
    const double gamma = -ctx / cs;
    const double nx = (x.array() * D.array()).abs().maxCoeff();
    const double ns = m ? (s.array() / E.array()).abs().maxCoeff() : 0.0;
    const double npx = (Px.array() / D.array()).abs().maxCoeff() / cs;
    const double naxs = m ? ((Ax + s).array() / E.array()).abs().maxCoeff() : 0.0;
    if (npx <= opt.tol_infeas * std::max(gamma, nx) &&
        naxs <= opt.tol_infeas * std::max(gamma, nx + ns)) {
      *status = SolveStatus::kDualInfeasible;
      return true;
    }
  }
  if (iter >= opt.max_iterations) {
    *status = SolveStatus::kMaxIterations;
    return true;
  }
  if (Elapsed() > opt.time_limit_s) {
    *status = SolveStatus::kTimeLimit;
    return true;
  }
  return false;
}

SolveStatus ConicSolver::Impl::IterateEmbedding(int* iter) {
  const double nu = cones.degree();
  SolveStatus status = SolveStatus::kMaxIterations;
  double alpha = 0.0;
  for (int k = 0;; ++k, ++*iter) {
    if (TerminationTest(k, alpha, &status)) break;
    if (!ScaleAndFactor(&status)) break;
    // Constant system and the τ-denominator −‖x1 − x/τ‖²_P − ‖W z1‖² − κ/τ.
    rhs_x = -chat;
    SolveKkt(rhs_x, bhat, &x1, &z1);
    t_n = x1 - x / tau;
    MulP(t_n, &u_n);
    cones.ApplyW(z1, &t_m);
    tau_denominator = -t_n.dot(u_n) - t_m.squaredNorm() - kappa / tau;
    v_tau = (2.0 / tau) * Px + chat;
    const double mu = (s.dot(z) + tau * kappa) / (nu + 1.0);

    // Predictor (affine scaling).
    cones.LambdaSquared(&d_s);
    NewtonStep(1.0, tau * kappa);
    const double alpha_aff = MaxStep(1.0);
    if (Elapsed() > opt.time_limit_s) {
      status = SolveStatus::kTimeLimit;
      break;
    }
    const double sigma = std::pow(1.0 - alpha_aff, 3);
    ds_aff_s = ds_s;
    dz_aff_s = dz_s;
    const double dtau_aff = dtau, dkappa_aff = dkappa;

    // Corrector: d_s = λ∘λ + (W⁻ᵀΔs_aff)∘(WΔz_aff) − σμe.
    cones.JordanProduct(ds_aff_s, dz_aff_s, &t_m);
    cones.LambdaSquared(&d_s);
    d_s += t_m - (sigma * mu) * e_m;
    NewtonStep(1.0 - sigma, tau * kappa + dtau_aff * dkappa_aff - sigma * mu);
    alpha = std::min(1.0, opt.step_fraction * MaxStep(1.0 / opt.step_fraction));
    if (!std::isfinite(alpha) || !std::isfinite(dtau) || alpha < opt.min_step) {
      status = SolveStatus::kNumericalError;
      break;
    }
    x += alpha * dx;
    z += alpha * dz;
    s += alpha * ds;
    tau += alpha * dtau;
    kappa += alpha * dkappa;
  }
  return status;
}

void ConicSolver::Impl::InfeasibleStart() {
  // CSDP's starting point (Helmberg, Rendl, Vanderbei and Wolkowicz 1996) on the equilibrated
  // data, with a_j = column j of A (‖·‖ = ‖F_j‖_F): x = 0, s = 10β e, z = 10α e,
  //   α = ν max_j (1 + |c_j|) / (1 + ‖a_j‖),   β = (1 + max(max_j ‖a_j‖, ‖b‖)) / √ν.
  const double nu = std::max(cones.degree(), 1);
  double alpha0 = 0.0, max_col = 0.0;
  for (int j = 0; j < n; ++j) {
    double sq = 0.0;
    for (int k = Ahat.outerIndexPtr()[j]; k < Ahat.outerIndexPtr()[j + 1]; ++k) {
      sq += Ahat.valuePtr()[k] * Ahat.valuePtr()[k];
    }
    const double norm = std::sqrt(sq);
    max_col = std::max(max_col, norm);
    alpha0 = std::max(alpha0, (1.0 + std::abs(chat[j])) / (1.0 + norm));
  }
  alpha0 *= nu;
  const double beta0 = (1.0 + std::max(max_col, bhat.norm())) / std::sqrt(nu);
  x.setZero();
  s = (10.0 * beta0) * e_m;
  z = (10.0 * alpha0) * e_m;
  tau = 1.0;
  kappa = 0.0;
}

void ConicSolver::Impl::InfeasibleDirection() {
  // Δs = −r_z − AΔx, W⁻ᵀΔs, WΔz = −W⁻ᵀΔs − λ \ d_s (t_m), Δz = W⁻¹(WΔz); ref_ex = −r_x − AᵀΔz.
  MulA(dx, &ds);
  ds = -rz - ds;
  cones.ApplyWinvT(ds, &ds_s);
  dz_s = -ds_s - t_m;
  cones.ApplyWinv(dz_s, &dz);
  MulAt(dz, &ref_ex);
  ref_ex = -rx - ref_ex;
}

void ConicSolver::Impl::SchurPcg(const Eigen::VectorXd& r, Eigen::VectorXd* out) {
  // Conjugate gradients on M v = r with M v = AᵀW⁻¹(W⁻ᵀ(A v)), preconditioned by the factor of M.
  out->setZero();
  pcg_r = r;
  const double target = kPcgReduction * InfNorm(r);
  normal_kkt->SolveSchur(pcg_r, &pcg_w);
  pcg_p = pcg_w;
  double rho = pcg_r.dot(pcg_w);
  for (int k = 0; k < kPcgIterations; ++k) {
    MulA(pcg_p, &pcg_m);
    cones.ApplyWinvT(pcg_m, &ref_tm);
    cones.ApplyWinv(ref_tm, &pcg_m);
    MulAt(pcg_m, &pcg_q);
    const double pq = pcg_p.dot(pcg_q);
    if (!(pq > 0.0) || !(rho > 0.0)) break;
    const double step = rho / pq;
    *out += step * pcg_p;
    pcg_r -= step * pcg_q;
    if (InfNorm(pcg_r) <= target) break;
    normal_kkt->SolveSchur(pcg_r, &pcg_w);
    const double rho_next = pcg_r.dot(pcg_w);
    pcg_p = pcg_w + (rho_next / rho) * pcg_p;
    rho = rho_next;
  }
}

void ConicSolver::Impl::InfeasibleNewtonStep() {
  // Linearization at (x, s, z) with u = λ \ d_s:  AᵀΔz = −r_x,  AΔx + Δs = −r_z,
  // W⁻ᵀΔs + WΔz = −u. Eliminating Δs and Δz gives M Δx = −r_x + AᵀW⁻¹(u − W⁻ᵀ r_z), M =
  // AᵀW⁻¹W⁻ᵀA. The scalings are applied one factor at a time (never H⁻¹ = W⁻¹W⁻ᵀ at once, whose
  // entries grow like 1/μ near a solution), and Δx is refined against the dual row itself
  // (residual −r_x − AᵀΔz of the direction as computed), each correction by preconditioned CG,
  // so that a full dual step leaves Aᵀz + c at the level of the refined residual.
  cones.LambdaDivide(d_s, &t_m);
  dx.setZero();
  // Refined until the dual row's residual is below refine_target (TerminationTest), stops
  // decreasing, or refinement_max_iterations.
  const double target = refine_target * cs;
  double best = kInf;
  for (int k = 0;; ++k) {
    InfeasibleDirection();
    const double norm = InfNorm(ref_ex);
    if (!(norm < best)) break;
    best = norm;
    ref_cx = dx;
    if (k == opt.refinement_max_iterations ||
        (ref_ex.array() / D.array()).abs().maxCoeff() <= target) {
      break;
    }
    SchurPcg(ref_ex, &ref_tn);
    dx += ref_tn;
  }
  if (!(ref_cx == dx)) {
    dx = ref_cx;
    InfeasibleDirection();
  }
}

SolveStatus ConicSolver::Impl::IterateInfeasible(int* iter) {
  const double nu = std::max(cones.degree(), 1);
  SolveStatus status = SolveStatus::kMaxIterations;
  double alpha = 0.0;
  const double growth_limit = kDivergence * std::max({1.0, InfNorm(x), InfNorm(s), InfNorm(z)});
  double reference_merit = kInf;
  int reference_iter = 0;
  for (int k = 0;; ++k, ++*iter) {
    if (TerminationTest(k, alpha, &status)) break;
    // Stalled (no halving of the merit in kStallIterations): leave it to the embedding.
    if (merit < 0.5 * reference_merit) {
      reference_merit = merit;
      reference_iter = k;
    } else if (k - reference_iter >= kStallIterations) {
      status = SolveStatus::kNumericalError;
      break;
    }
    if (std::max({InfNorm(x), InfNorm(s), InfNorm(z)}) > growth_limit) {
      status = SolveStatus::kNumericalError;  // Diverging: (P) or (D) is likely infeasible.
      break;
    }
    if (!ScaleAndFactor(&status)) break;
    const double mu = s.dot(z) / nu;
    // Predictor (σ = 0), primal and dual step lengths to the boundary.
    cones.LambdaSquared(&d_s);
    InfeasibleNewtonStep();
    const double ap = cones.StepLength(ds_s, 1.0);
    const double ad = cones.StepLength(dz_s, 1.0);
    if (Elapsed() > opt.time_limit_s) {
      status = SolveStatus::kTimeLimit;
      break;
    }
    // σ = (μ_aff / μ)^q with μ_aff = (s + α_p Δs)ᵀ(z + α_d Δz) / ν and q = max(1, 3 min(α_p,
    // α_d)²) (SDPT3: less aggressive after short predictor steps).
    const double mu_aff = (s.dot(z) + ap * ds.dot(z) + ad * s.dot(dz) + ap * ad * ds.dot(dz)) / nu;
    const double q = std::max(1.0, 3.0 * std::min(ap, ad) * std::min(ap, ad));
    const double sigma = std::clamp(std::pow(std::max(mu_aff, 0.0) / mu, q), 0.0, 1.0);
    ds_aff_s = ds_s;
    dz_aff_s = dz_s;
    // Corrector: d_s = λ∘λ + (W⁻ᵀΔs_aff)∘(WΔz_aff) − σμe.
    cones.JordanProduct(ds_aff_s, dz_aff_s, &t_m);
    cones.LambdaSquared(&d_s);
    d_s += t_m - (sigma * mu) * e_m;
    InfeasibleNewtonStep();
    const double gamma = 0.9 + 0.09 * std::min(ap, ad);
    const double alpha_p = std::min(1.0, gamma * cones.StepLength(ds_s, 1.0 / gamma));
    const double alpha_d = std::min(1.0, gamma * cones.StepLength(dz_s, 1.0 / gamma));
    alpha = alpha_p;
    alpha_d_last = alpha_d;
    if (!std::isfinite(alpha_p) || !std::isfinite(alpha_d) ||
        std::max(alpha_p, alpha_d) < opt.min_step) {
      status = SolveStatus::kNumericalError;
      break;
    }
    x += alpha_p * dx;
    s += alpha_p * ds;
    z += alpha_d * dz;
    DualCleanUp(alpha_d);
  }
  return status;
}

void ConicSolver::Impl::DualCleanUp(double alpha_d) {
  // The direction is computed to an accuracy relative to its own size, so after a full dual step
  // Aᵀz + c is left at the rounding level of that (large) direction. With this iteration's scaling
  // and factor, the correction δz = W⁻¹W⁻ᵀA δx, M δx = −(Aᵀz + c), is small, hence accurate;
  // it is taken when z + δz stays interior: W z + W δz = λ + α_d WΔz + W⁻ᵀAδx must satisfy
  // λ + (α_d WΔz + W⁻ᵀAδx) / γ ∈ K with γ = step_fraction.
  MulAt(z, &t_n);
  t_n = -(t_n + chat);
  // Nothing to gain once Aᵀz + c is far below the tolerance (user units, as TerminationTest).
  const double dres = n ? (t_n.array() / D.array()).abs().maxCoeff() / cs : 0.0;
  if (dres <= kCleanUpThreshold * opt.tol_feas * std::max(1.0, norm_c)) return;
  SchurPcg(t_n, &ref_tn);
  MulA(ref_tn, &pcg_m);
  cones.ApplyWinvT(pcg_m, &ref_tm);
  d_s = alpha_d * dz_s + ref_tm;
  const double gamma = opt.step_fraction;
  if (cones.StepLength(d_s, 1.0 / gamma) < 1.0 / gamma) return;
  cones.ApplyWinv(ref_tm, &u_m);
  z += u_m;
}

const SolveResult& ConicSolver::Impl::Run(bool warm, const Eigen::VectorXd* x0,
                                          const Eigen::VectorXd* s0, const Eigen::VectorXd* y0) {
  start_time = io::Clock::now();
  solved = false;
  derivative_factored = false;
  if (opt.verbosity > 0) {
    std::fprintf(stderr, "%4s %14s %14s %10s %10s %10s %10s %9s\n", "iter", "primal", "dual", "gap",
                 "pres", "dres", "tau/kappa", "step");
  }
  int iter = 0;
  SolveStatus status = SolveStatus::kNumericalError;
  embedding = !infeasible_ipm;
  if (infeasible_ipm) {
    if (warm) {
      WarmStart(*x0, *s0, *y0);
      kappa = 0.0;
    } else {
      InfeasibleStart();
    }
    status = IterateInfeasible(&iter);
    // Anything but a solution or the time limit: start over with the embedding, which detects
    // infeasibility.
    embedding = status != SolveStatus::kSolved && status != SolveStatus::kTimeLimit;
    if (embedding && opt.verbosity > 0) {
      std::fprintf(stderr, "infeasible method ended (%s); homogeneous embedding from its start\n",
                   ToString(status));
    }
  }
  if (embedding) {
    if (warm) {
      WarmStart(*x0, *s0, *y0);
    } else {
      ColdStart();
    }
    status = IterateEmbedding(&iter);
  }
  Finalize(status, iter, Elapsed());
  return result;
}

void ConicSolver::Impl::UnscaleIterate(SolveResult* r) const {
  r->x.array() = D.array() * x.array() / tau;
  r->s.array() = s.array() / (E.array() * tau);
  ApplyRotation(r->s);
  r->y.array() = E.array() * z.array() / (cs * tau);
  ApplyRotation(r->y);
}

bool ConicSolver::Impl::UserResidualsWithin(double pres_scale, double dres_scale) {
  SolveResult& r = result;
  UnscaleIterate(&r);
  orig_n.noalias() = orig.P.selfadjointView<Eigen::Upper>() * r.x;
  orig_n += orig.c;
  orig_n.noalias() += orig.A.transpose() * r.y;
  orig_m.noalias() = orig.A * r.x;
  orig_m += r.s - orig.b;
  return InfNorm(orig_m) <= opt.tol_feas * std::max(1.0, pres_scale) &&
         InfNorm(orig_n) <= opt.tol_feas * std::max(1.0, dres_scale);
}

void ConicSolver::Impl::Finalize(SolveStatus status, int iterations, double seconds) {
  SolveResult& r = result;
  r.status = status;
  r.iterations = iterations;
  r.solve_time_s = seconds;
  if (status == SolveStatus::kPrimalInfeasible) {
    const double beta = -bhat.dot(z);
    r.y.array() = E.array() * z.array() / beta;
    ApplyRotation(r.y);
    r.x.setConstant(kNaN);
    r.s.setConstant(kNaN);
    orig_n.noalias() = orig.A.transpose() * r.y;
    r.primal_objective = r.dual_objective = kInf;
    r.gap = kNaN;
    r.primal_residual = InfNorm(orig_n);
    r.dual_residual = kNaN;
    return;
  }
  if (status == SolveStatus::kDualInfeasible) {
    const double gamma = -chat.dot(x) / cs;
    r.x.array() = D.array() * x.array() / gamma;
    r.s.array() = s.array() / (E.array() * gamma);
    ApplyRotation(r.s);
    r.y.setConstant(kNaN);
    orig_n.noalias() = orig.P.selfadjointView<Eigen::Upper>() * r.x;
    orig_m.noalias() = orig.A * r.x;
    orig_m += r.s;
    r.primal_objective = r.dual_objective = -kInf;
    r.gap = kNaN;
    r.primal_residual = kNaN;
    r.dual_residual = std::max(InfNorm(orig_n), InfNorm(orig_m));
    return;
  }
  UnscaleIterate(&r);
  orig_n.noalias() = orig.P.selfadjointView<Eigen::Upper>() * r.x;
  const double quad = 0.5 * r.x.dot(orig_n);
  r.primal_objective = quad + orig.c.dot(r.x);
  r.dual_objective = -quad - orig.b.dot(r.y);
  r.gap = std::abs(r.primal_objective - r.dual_objective);
  orig_n += orig.c;
  orig_n.noalias() += orig.A.transpose() * r.y;
  r.dual_residual = InfNorm(orig_n);
  orig_m.noalias() = orig.A * r.x;
  orig_m += r.s - orig.b;
  r.primal_residual = InfNorm(orig_m);
  solved = status == SolveStatus::kSolved;
}

void ConicSolver::Impl::EnsureDerivativeFactor() {
  if (!solved) {
    throw std::logic_error("ConicSolver: derivatives need a preceding solve that ended 'solved'");
  }
  if (derivative_factored) return;
  // v = ŷ − ŝ at the normalized solution; ŷ = Π_K*(v), ŝ = Π_K*(v) − v.
  t_m = (z - s) / tau;
  cones.ProjectionJacobian(t_m, &Dpi);
  if (dense) {
    deriv_Md.resize(n + m, n + m);
    deriv_Md.topLeftCorner(n, n) = Pd;
    deriv_Md.topRightCorner(n, m).noalias() = Ad.transpose() * Dpi;
    deriv_Md.bottomLeftCorner(m, n) = Ad;
    deriv_Md.bottomRightCorner(m, m) = Dpi;
    deriv_Md.bottomRightCorner(m, m).diagonal().array() -= 1.0;
    deriv_dense.compute(deriv_Md);
    // Partial pivoting factors a singular M without complaint: a pivot of U at rounding level
    // against the largest tells the singular (or numerically singular) case that the sparse LU
    // reports (rcond() would allocate).
    const auto pivots = deriv_dense.matrixLU().diagonal().cwiseAbs();
    if (!(pivots.minCoeff() > std::numeric_limits<double>::epsilon() * pivots.maxCoeff())) {
      throw std::runtime_error("ConicSolver: the derivative system at the solution is singular");
    }
    derivative_factored = true;
    return;
  }
  const SpMat P_full = Phat.selfadjointView<Eigen::Upper>();
  const SpMat AtD = Ahat.transpose() * Dpi;
  std::vector<Eigen::Triplet<double>> trips;
  const auto add = [&trips](const SpMat& block, int row0, int col0) {
    for (int j = 0; j < block.outerSize(); ++j) {
      for (SpMat::InnerIterator it(block, j); it; ++it) {
        trips.emplace_back(row0 + it.row(), col0 + j, it.value());
      }
    }
  };
  add(P_full, 0, 0);
  add(AtD, 0, n);
  add(Ahat, n, 0);
  add(Dpi, n, n);
  for (int i = 0; i < m; ++i) trips.emplace_back(n + i, n + i, -1.0);
  deriv_M.resize(n + m, n + m);
  deriv_M.setFromTriplets(trips.begin(), trips.end());
  deriv_M.makeCompressed();
  deriv_sparse.analyzePattern(deriv_M);
  deriv_sparse.factorize(deriv_M);
  if (deriv_sparse.info() != Eigen::Success) {
    throw std::runtime_error("ConicSolver: the derivative system at the solution is singular");
  }
  derivative_factored = true;
}

void ConicSolver::Impl::SolveDerivativeColumns() {
  if (dense) {
    deriv_sol.noalias() = deriv_dense.solve(deriv_rhs);
  } else {
    deriv_sol = deriv_sparse.solve(deriv_rhs);
  }
}

Eigen::VectorXd ConicSolver::Impl::SolveDerivative(const Eigen::VectorXd& rhs, bool transpose) {
  if (dense) {
    return transpose ? Eigen::VectorXd(deriv_dense.transpose().solve(rhs))
                     : Eigen::VectorXd(deriv_dense.solve(rhs));
  }
  return transpose ? Eigen::VectorXd(deriv_sparse.transpose().solve(rhs))
                   : Eigen::VectorXd(deriv_sparse.solve(rhs));
}

ConicSolver::ConicSolver() : impl_(std::make_unique<Impl>()) {}
ConicSolver::~ConicSolver() = default;
ConicSolver::ConicSolver(ConicSolver&&) noexcept = default;
ConicSolver& ConicSolver::operator=(ConicSolver&&) noexcept = default;

void ConicSolver::Setup(const ConicProblem& problem, const SolverOptions& options) {
  Validate(options);
  Validate(problem);
  impl_->opt = options;
  impl_->BuildStructure(problem);
  impl_->LoadValues();
  impl_->setup_done = true;
}

namespace {

// The field of `problem` whose structure differs from `setup` (the problem as normalized by
// Setup), or nullptr when cones and patterns all match.
const char* StructureMismatch(const ConicProblem& problem, const ConicProblem& setup) {
  const ConeSpec& a = problem.cones;
  const ConeSpec& b = setup.cones;
  if (!(a.zero == b.zero && a.nonnegative == b.nonnegative && a.second_order == b.second_order &&
        a.rotated == b.rotated && a.psd == b.psd)) {
    return "cones";
  }
  if (!(problem.A.isCompressed() && SamePattern(problem.A, setup.A))) return "A";
  const bool p_empty = problem.P.rows() == 0 || problem.P.nonZeros() == 0;
  if (!(p_empty && setup.P.nonZeros() == 0) &&
      !(problem.P.isCompressed() && SamePattern(problem.P, setup.P))) {
    return "P";
  }
  return nullptr;
}

}  // namespace

bool ConicSolver::HasStructure(const ConicProblem& problem) const {
  return impl_->setup_done && StructureMismatch(problem, impl_->orig) == nullptr;
}

void ConicSolver::set_time_limit_s(double seconds) {
  Require(seconds >= 0.0, "time_limit_s", "a wall time ≥ 0");
  impl_->opt.time_limit_s = seconds;
}

void ConicSolver::UpdateData(const ConicProblem& problem) {
  Impl& im = *impl_;
  if (!im.setup_done) throw std::logic_error("ConicSolver::UpdateData before Setup");
  Validate(problem);
  const char* mismatch = StructureMismatch(problem, im.orig);
  if (mismatch != nullptr) {
    Require(false, mismatch,
            std::strcmp(mismatch, "cones") == 0
                ? "the cones given to Setup"
                : "the (compressed) sparsity pattern given to Setup");
  }
  const bool p_empty = problem.P.rows() == 0 || problem.P.nonZeros() == 0;
  if (!(p_empty && im.orig.P.nonZeros() == 0)) {
    std::copy(problem.P.valuePtr(), problem.P.valuePtr() + problem.P.nonZeros(),
              im.orig.P.valuePtr());
  }
  std::copy(problem.A.valuePtr(), problem.A.valuePtr() + problem.A.nonZeros(),
            im.orig.A.valuePtr());
  im.orig.b = problem.b;
  im.orig.c = problem.c;
  im.LoadValues();
}

const SolveResult& ConicSolver::Solve() {
  if (!impl_->setup_done) throw std::logic_error("ConicSolver::Solve before Setup");
  return impl_->Run(false, nullptr, nullptr, nullptr);
}

const SolveResult& ConicSolver::Solve(const Eigen::VectorXd& x0, const Eigen::VectorXd& s0,
                                      const Eigen::VectorXd& y0) {
  Impl& im = *impl_;
  if (!im.setup_done) throw std::logic_error("ConicSolver::Solve before Setup");
  Require(x0.size() == im.n && AllFinite(x0.data(), x0.size()), "x0", "finite, length n");
  Require(s0.size() == im.m && AllFinite(s0.data(), s0.size()), "s0", "finite, length m");
  Require(y0.size() == im.m && AllFinite(y0.data(), y0.size()), "y0", "finite, length m");
  return im.Run(true, &x0, &s0, &y0);
}

const SolveResult& ConicSolver::result() const { return impl_->result; }

bool ConicSolver::uses_dense_kkt() const { return impl_->dense; }

KktMethod ConicSolver::kkt_method() const { return impl_->method; }

ConicSolutionDerivative ConicSolver::Derivative(const ConicDerivative& d) {
  Impl& im = *impl_;
  im.EnsureDerivativeFactor();
  const Eigen::VectorXd& x = im.result.x;
  const Eigen::VectorXd& y = im.result.y;
  Require(d.dc.size() == 0 || d.dc.size() == im.n, "dc", "empty or length n");
  Require(d.db.size() == 0 || d.db.size() == im.m, "db", "empty or length m");
  Require(d.dA.size() == 0 || (d.dA.rows() == im.m && d.dA.cols() == im.n), "dA", "empty or m×n");
  Require(d.dP.size() == 0 || (d.dP.rows() == im.n && d.dP.cols() == im.n), "dP",
          "empty or n×n (upper triangle)");
  // The right-hand side's data: dc + dP x + dAᵀ y and db − dA x.
  Eigen::MatrixXd dc = Eigen::MatrixXd::Zero(im.n, 1), db = Eigen::MatrixXd::Zero(im.m, 1);
  if (d.dc.size()) dc.col(0) += d.dc;
  if (d.dP.size()) dc.col(0) += d.dP.selfadjointView<Eigen::Upper>() * x;
  if (d.dA.size()) {
    dc.col(0) += d.dA.transpose() * y;
    db.col(0) -= d.dA * x;
  }
  if (d.db.size()) db.col(0) += d.db;
  ConicSolutionDerivatives columns;
  Derivatives(dc, db, &columns);
  ConicSolutionDerivative out;
  out.dx = columns.dx.col(0);
  out.dy = columns.dy.col(0);
  out.ds = columns.ds.col(0);
  return out;
}

void ConicSolver::Derivatives(const Eigen::MatrixXd& dc, const Eigen::MatrixXd& db,
                              ConicSolutionDerivatives* out) {
  Impl& im = *impl_;
  im.EnsureDerivativeFactor();
  const Eigen::Index k = std::max(dc.cols(), db.cols());
  Require(dc.cols() == 0 || (dc.rows() == im.n && dc.cols() == k), "dc",
          "a matrix with n rows and as many columns as db, or no columns");
  Require(db.cols() == 0 || (db.rows() == im.m && db.cols() == k), "db",
          "a matrix with m rows and as many columns as dc, or no columns");
  Require(AllFinite(dc.data(), dc.size()), "dc", "finite values");
  Require(AllFinite(db.data(), db.size()), "db", "finite values");
  // Equilibrated right-hand side (−cs D dc, E R db); M [dx̂; dv̂] = rhs; dŷ = DΠ dv̂, dŝ = dŷ − dv̂.
  // Column by column, so that no scaling vector is evaluated into a temporary.
  im.deriv_rhs.resize(im.n + im.m, k);
  if (dc.cols() == 0) im.deriv_rhs.topRows(im.n).setZero();
  if (db.cols() == 0) im.deriv_rhs.bottomRows(im.m).setZero();
  for (Eigen::Index j = 0; j < k; ++j) {
    if (dc.cols()) {
      im.deriv_rhs.col(j).head(im.n).array() = -im.cs * im.D.array() * dc.col(j).array();
    }
    if (db.cols()) im.deriv_rhs.col(j).tail(im.m) = db.col(j);
  }
  im.ApplyRotation(im.deriv_rhs.bottomRows(im.m));
  for (Eigen::Index j = 0; j < k && db.cols(); ++j) {
    im.deriv_rhs.col(j).tail(im.m).array() *= im.E.array();
  }
  im.SolveDerivativeColumns();
  const auto dv_hat = im.deriv_sol.bottomRows(im.m);
  out->dx.resize(im.n, k);
  out->dy.resize(im.m, k);
  out->dy.noalias() = im.Dpi * dv_hat;
  out->ds = out->dy - dv_hat;
  for (Eigen::Index j = 0; j < k; ++j) {
    out->dx.col(j).array() = im.D.array() * im.deriv_sol.col(j).head(im.n).array();
    out->dy.col(j).array() *= im.E.array() / im.cs;
    out->ds.col(j).array() /= im.E.array();
  }
  im.ApplyRotation(out->dy);
  im.ApplyRotation(out->ds);
}

ConicDerivative ConicSolver::AdjointDerivative(const ConicSolutionDerivative& g) {
  Impl& im = *impl_;
  im.EnsureDerivativeFactor();
  const Eigen::VectorXd& x = im.result.x;
  const Eigen::VectorXd& y = im.result.y;
  Require(g.dx.size() == 0 || g.dx.size() == im.n, "dx", "empty or length n");
  Require(g.dy.size() == 0 || g.dy.size() == im.m, "dy", "empty or length m");
  Require(g.ds.size() == 0 || g.ds.size() == im.m, "ds", "empty or length m");
  // ĝ = (D g_x, E R g_y / cs, E⁻¹ R g_s); w = M⁻ᵀ (ĝ_x, DΠ (ĝ_y + ĝ_s) − ĝ_s).
  Eigen::VectorXd gy_hat = g.dy.size() ? g.dy : Eigen::VectorXd::Zero(im.m);
  Eigen::VectorXd gs_hat = g.ds.size() ? g.ds : Eigen::VectorXd::Zero(im.m);
  im.ApplyRotation(gy_hat);
  gy_hat.array() *= im.E.array() / im.cs;
  im.ApplyRotation(gs_hat);
  gs_hat.array() /= im.E.array();
  Eigen::VectorXd rhs(im.n + im.m);
  if (g.dx.size()) {
    rhs.head(im.n).array() = im.D.array() * g.dx.array();
  } else {
    rhs.head(im.n).setZero();
  }
  rhs.tail(im.m) = im.Dpi * (gy_hat + gs_hat) - gs_hat;
  const Eigen::VectorXd w = im.SolveDerivative(rhs, true);
  const Eigen::VectorXd wx = im.cs * im.D.array() * w.head(im.n).array();
  Eigen::VectorXd wy = im.E.array() * w.tail(im.m).array();
  im.ApplyRotation(wy);
  ConicDerivative out;
  out.dc = -wx;
  out.db = wy;
  out.dA = im.orig.A;
  for (int j = 0; j < out.dA.outerSize(); ++j) {
    for (SpMat::InnerIterator it(out.dA, j); it; ++it) {
      it.valueRef() = -(y[it.row()] * wx[j] + wy[it.row()] * x[j]);
    }
  }
  out.dP = im.orig.P;
  for (int j = 0; j < out.dP.outerSize(); ++j) {
    for (SpMat::InnerIterator it(out.dP, j); it; ++it) {
      const int i = static_cast<int>(it.row());
      it.valueRef() = i == j ? -wx[i] * x[i] : -(wx[i] * x[j] + wx[j] * x[i]);
    }
  }
  return out;
}

SolveResult Solve(const ConicProblem& problem, const SolverOptions& options) {
  ConicSolver solver;
  solver.Setup(problem, options);
  return solver.Solve();
}

}  // namespace contactplan::opt
