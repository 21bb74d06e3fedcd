// Barrier-smoothed CQDC step kernels (contactplan/sim/barrier_step.h): the Newton solve alone
// and with the implicit-function derivatives, on synthetic step problems with the sizes,
// scaling and contact structure of two benchmark scenes (REFERENCES.md §1, tasks/*.yaml):
//
//   planar_hand: ball (x, y, θ) + 2 fingers × 2 joints, n_v = 7; 4 candidate contacts
//                (ground, two fingertip links pressing, one proximal link 2 cm away);
//                pyramid cone, κ = 100.
//   allegro:     ball (3 translations, 3 rotations) + 16 joints, n_v = 22; 16 candidates
//                (4 links per finger on the sphere), the 8 distal ones pressing;
//                icecream cone, κ = 100.
//
// Both: h = 0.1, μ = 0.8, Q = blkdiag(ε M_o, h² K_r) with ε from the mass-scaling rule,
// τ = gravity on the ball + h K_r (u − q_r) with the command 0.05 rad into the ball.
// Derivative cases: B (∂τ/∂u = [0; h K_r], k = n_u); A and B (also ∂τ/∂q = [0; −h K_r] and
// ∂φ/∂q = the normal rows of Jc, k = n_v + n_u); A and B with the ∂Jc/∂q term (k dense
// matrices); A and B with ∂λ/∂p for the command columns only (the simulator's ∂λ/∂u). Cold: start
// from v = 0 / Q⁻¹τ; warm: the previous step's v* as guess.
// Counters: Newton steps, parameters k, active contacts.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "contactplan/sim/barrier_step.h"
#include "contactplan/sim/step_problem.h"

namespace contactplan::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kH = 0.1;
constexpr double kMu = 0.8;
constexpr double kCommandOffset = 0.05;  // |u − q_r| (rad) along the pressing direction.

struct StepCase {
  StepProblem problem;
  BarrierOptions options;
  int num_object_velocities = 0;
  Eigen::VectorXd stiffness;  // K_r diagonal (n_u).
};

// Sets contact `i`'s rows [nᵀ J_rel; Tᵀ J_rel], J_rel the relative velocity Jacobian.
void SetContactRows(int i, const Eigen::MatrixXd& J_rel, const Eigen::VectorXd& n,
                    const Eigen::MatrixXd& T, StepProblem* p) {
  const int r = p->rows_per_contact();
  p->Jc.row(r * i) = n.transpose() * J_rel;
  p->Jc.middleRows(r * i + 1, p->tangent_dim) = T.transpose() * J_rel;
}

// Robot joints start pressing contact rows n_Jc (restricted to the robot block) into the ball.
void PressAlong(const Eigen::RowVectorXd& n_Jc, StepCase* c) {
  const int n_o = c->num_object_velocities;
  const Eigen::VectorXd direction = -n_Jc.tail(n_Jc.size() - n_o).transpose().normalized();
  c->problem.tau.tail(direction.size()) +=
      kH * c->stiffness.cwiseProduct(kCommandOffset * direction);
}

StepCase PlanarHand() {
  StepCase c;
  StepProblem& p = c.problem;
  const int n_v = 7;
  c.num_object_velocities = 3;
  c.stiffness = Eigen::Vector4d(50, 25, 50, 25);
  const double mass = 1.0, radius = 0.25, g = 9.81;
  // ε max(M_o) = min(h² K_r).
  const double epsilon = kH * kH * c.stiffness.minCoeff() / mass;
  p.tangent_dim = 1;
  p.h = kH;
  p.Q = Eigen::MatrixXd::Zero(n_v, n_v);
  p.Q.diagonal() << epsilon * mass, epsilon * mass, epsilon * 0.5 * mass * radius * radius,
      kH * kH * c.stiffness;
  p.tau = Eigen::VectorXd::Zero(n_v);
  p.tau(1) = -kH * mass * g;
  p.Jc = Eigen::MatrixXd::Zero(4 * 2, n_v);
  p.phi = Eigen::Vector4d(0.001, 0.002, 0.001, 0.02);
  p.mu = Eigen::VectorXd::Constant(4, kMu);
  // (direction from the ball centre to the contact, first finger joint, finger Jacobian 2 × 2).
  const Eigen::Vector2d directions[4] = {{0, -1}, {-1, 0.2}, {1, 0.2}, {-0.8, -0.6}};
  Eigen::Matrix2d finger_jacobians[4];
  finger_jacobians[0].setZero();  // The ground.
  finger_jacobians[1] << -0.15, -0.10, 0.20, 0.10;
  finger_jacobians[2] << 0.15, 0.10, 0.20, 0.10;
  finger_jacobians[3] << -0.10, 0.0, 0.05, 0.0;
  const int first_joint[4] = {3, 3, 5, 3};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d n = directions[i].normalized();
    const Eigen::Vector2d r = radius * n;
    Eigen::MatrixXd J_ball_point = Eigen::MatrixXd::Zero(2, n_v);
    J_ball_point.block<2, 2>(0, 0).setIdentity();
    J_ball_point.col(2) << -r.y(), r.x();
    Eigen::MatrixXd J_other = Eigen::MatrixXd::Zero(2, n_v);
    J_other.block<2, 2>(0, first_joint[i]) = finger_jacobians[i];
    // Normal from body A to body B with J_rel = J_B − J_A: ground → ball, ball → finger.
    const Eigen::Vector2d normal = i == 0 ? Eigen::Vector2d(-n) : n;
    const Eigen::MatrixXd J_rel =
        i == 0 ? Eigen::MatrixXd(J_ball_point - J_other) : Eigen::MatrixXd(J_other - J_ball_point);
    SetContactRows(i, J_rel, normal, Eigen::Vector2d(-normal.y(), normal.x()), &p);
    if (i == 1 || i == 2) PressAlong(p.Jc.row(2 * i), &c);
  }
  c.options.cone = ConeModel::kPyramid;
  c.options.kappa = 100.0;
  return c;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d S;
  S << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return S;
}

StepCase Allegro() {
  StepCase c;
  StepProblem& p = c.problem;
  const int n_v = 22, n_c = 16;
  c.num_object_velocities = 6;
  c.stiffness = Eigen::VectorXd::Constant(16, 100.0);
  const double mass = 0.1, radius = 0.06, g = 10.0, mass_scale = 5.0;
  const double epsilon = kH * kH * c.stiffness.minCoeff() / (mass * mass_scale);
  p.tangent_dim = 2;
  p.h = kH;
  p.Q = Eigen::MatrixXd::Zero(n_v, n_v);
  p.Q.diagonal().head(3).setConstant(epsilon * mass);
  p.Q.diagonal().segment(3, 3).setConstant(epsilon * 0.4 * mass * radius * radius);
  p.Q.diagonal().tail(16) = kH * kH * c.stiffness;
  p.tau = Eigen::VectorXd::Zero(n_v);
  p.tau(2) = -kH * mass * g;
  p.Jc = Eigen::MatrixXd::Zero(3 * n_c, n_v);
  p.phi.resize(n_c);
  p.mu = Eigen::VectorXd::Constant(n_c, kMu);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> link(-0.08, 0.08);
  for (int finger = 0; finger < 4; ++finger) {
    for (int l = 0; l < 4; ++l) {
      const int i = 4 * finger + l;
      const double azimuth = finger * kPi / 2, elevation = -0.3 + 0.25 * l;
      const Eigen::Vector3d n(std::cos(elevation) * std::cos(azimuth),
                              std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      Eigen::MatrixXd J_ball_point = Eigen::MatrixXd::Zero(3, n_v);
      J_ball_point.leftCols(3).setIdentity();
      J_ball_point.middleCols(3, 3) = -Skew(radius * n);
      // Link l moves with joints 0 … l of its finger.
      Eigen::MatrixXd J_link = Eigen::MatrixXd::Zero(3, n_v);
      for (int j = 0; j <= l; ++j) {
        for (int row = 0; row < 3; ++row) J_link(row, 6 + 4 * finger + j) = link(rng);
      }
      Eigen::Matrix<double, 3, 2> T;
      T.col(0) = n.cross(Eigen::Vector3d::UnitZ()).normalized();
      T.col(1) = n.cross(T.col(0));
      SetContactRows(i, J_link - J_ball_point, n, T, &p);
      const bool distal = l >= 2;
      p.phi(i) = distal ? 0.001 * (l - 1) : 0.01 + 0.005 * l;
      if (distal) PressAlong(p.Jc.row(3 * i), &c);
    }
  }
  c.options.cone = ConeModel::kIcecream;
  c.options.kappa = 100.0;
  return c;
}

// kABDualU: the parameters of kAB with the n_u command columns first and ∂λ/∂p for those only
// (CqdcSimulator's A, B and ∂λ/∂u).
enum class Derivatives { kNone, kB, kAB, kABWithDJc, kABDualU };

// Columns: q (n_v, absent for kB), then u (n_u); u first for kABDualU.
StepProblemTangent MakeTangent(const StepCase& c, Derivatives which) {
  const StepProblem& p = c.problem;
  const int n_v = p.num_velocities(), n_u = static_cast<int>(c.stiffness.size());
  const int n_q = which == Derivatives::kB ? 0 : n_v;
  const int u_first = which == Derivatives::kABDualU ? 0 : n_q;
  const int q_first = which == Derivatives::kABDualU ? n_u : 0;
  StepProblemTangent t;
  t.dtau = Eigen::MatrixXd::Zero(n_v, n_q + n_u);
  t.dphi = Eigen::MatrixXd::Zero(p.num_contacts(), n_q + n_u);
  t.dtau.block(n_v - n_u, u_first, n_u, n_u).diagonal() = kH * c.stiffness;
  if (n_q > 0) {
    t.dtau.block(n_v - n_u, q_first + n_v - n_u, n_u, n_u).diagonal() = -kH * c.stiffness;
    for (int i = 0; i < p.num_contacts(); ++i) {
      t.dphi.row(i).segment(q_first, n_v) = p.Jc.row(p.rows_per_contact() * i);
    }
  }
  if (which == Derivatives::kABWithDJc) {
    t.dJc.assign(n_q + n_u, Eigen::MatrixXd::Zero(p.Jc.rows(), n_v));
    for (int j = 0; j < n_q; ++j) t.dJc[j] = 0.01 * p.Jc;
  }
  return t;
}

// `warm`: each solve starts from the guess v* of the step with τ scaled by 0.95 (the previous step
// of a rollout, say).
void RunStep(benchmark::State& state, const StepCase& c, Derivatives which, bool warm) {
  const StepProblemTangent tangent = MakeTangent(c, which);
  BarrierWorkspace workspace;
  BarrierResult result;
  StepDerivatives derivatives;
  StepProblem previous = c.problem;
  previous.tau *= 0.95;
  SolveBarrierStep(previous, c.options, &workspace, &result);
  const Eigen::VectorXd guess = result.v;
  const Eigen::VectorXd* v_guess = warm ? &guess : nullptr;
  SolveBarrierStep(c.problem, c.options, &workspace, &result, v_guess);
  if (result.status != BarrierStatus::kConverged) {
    state.SkipWithError(result.Summary().c_str());
    return;
  }
  for (auto _ : state) {
    SolveBarrierStep(c.problem, c.options, &workspace, &result, v_guess);
    if (which != Derivatives::kNone) {
      const int num_dual =
          which == Derivatives::kABDualU ? static_cast<int>(c.stiffness.size()) : -1;
      ComputeBarrierStepDerivatives(c.problem, tangent, &workspace, &derivatives, num_dual);
      benchmark::DoNotOptimize(derivatives.dv.data());
    }
    benchmark::DoNotOptimize(result.v.data());
  }
  state.counters["newton_steps"] = result.newton_iterations;
  state.counters["parameters"] = static_cast<double>(tangent.dtau.cols());
  int active = 0;  // ‖λ_i‖ > 0.1 h, the reference's activity rule.
  const int r = c.problem.rows_per_contact();
  for (int i = 0; i < c.problem.num_contacts(); ++i) {
    if (result.lambda.segment(r * i, r).norm() > 0.1 * c.problem.h) ++active;
  }
  state.counters["active_contacts"] = active;
}

void BM_PlanarHand(benchmark::State& state, Derivatives which, bool warm) {
  RunStep(state, PlanarHand(), which, warm);
}
void BM_Allegro(benchmark::State& state, Derivatives which, bool warm) {
  RunStep(state, Allegro(), which, warm);
}

BENCHMARK_CAPTURE(BM_PlanarHand, step, Derivatives::kNone, false);
BENCHMARK_CAPTURE(BM_PlanarHand, step_B, Derivatives::kB, false);
BENCHMARK_CAPTURE(BM_PlanarHand, step_AB, Derivatives::kAB, false);
BENCHMARK_CAPTURE(BM_PlanarHand, step_AB_dJc, Derivatives::kABWithDJc, false);
BENCHMARK_CAPTURE(BM_PlanarHand, warm_step_AB, Derivatives::kAB, true);
BENCHMARK_CAPTURE(BM_Allegro, step, Derivatives::kNone, false);
BENCHMARK_CAPTURE(BM_Allegro, step_B, Derivatives::kB, false);
BENCHMARK_CAPTURE(BM_Allegro, step_AB, Derivatives::kAB, false);
BENCHMARK_CAPTURE(BM_Allegro, step_AB_dJc, Derivatives::kABWithDJc, false);
BENCHMARK_CAPTURE(BM_Allegro, step_AB_dlambda_du, Derivatives::kABDualU, false);
BENCHMARK_CAPTURE(BM_Allegro, warm_step, Derivatives::kNone, true);
BENCHMARK_CAPTURE(BM_Allegro, warm_step_AB, Derivatives::kAB, true);
BENCHMARK_CAPTURE(BM_Allegro, warm_step_AB_dlambda_du, Derivatives::kABDualU, true);

}  // namespace
}  // namespace contactplan::sim

BENCHMARK_MAIN();
