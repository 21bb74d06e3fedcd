// The CQDC step on the benchmark scenes, against independent references: central finite
// differences of re-solved steps, the weight of a resting object, the exact step as κ → ∞, the
// pyramid where it is exact, and MuJoCo's second-order dynamics.
#include "contactplan/sim/cqdc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "contactplan/io/error.h"
#include "contactplan/model/model.h"
#include "contactplan/sim/mujoco_plant.h"
#include "contactplan/testing/source_dir.h"

namespace contactplan::sim {
namespace {

std::shared_ptr<const model::Model> LoadTask(const std::string& name,
                                             const std::vector<std::string>& overrides = {}) {
  const std::string path = contactplan::testing::SourceDir() + "/tasks/" + name + ".yaml";
  return model::Model::Load(model::ParseTaskFile(path, overrides));
}

const std::vector<std::string> kTasks = {
    "planar_pusher_box", "planar_pusher_sugar_box", "planar_pusher_tee", "planar_hand_ball",
    "allegro_hand_ball", "iiwa_bimanual_planar",    "iiwa_box"};

// A command that presses the robot into its contacts: u = q_r + offset toward the objects.
Eigen::VectorXd PressingCommand(const model::Model& model, double offset) {
  Eigen::VectorXd u = model.u_start();
  for (int i = 0; i < u.size(); ++i) u[i] += offset * ((i % 2 == 0) ? 1.0 : -1.0);
  model.ClampCommand(u);
  return u;
}

double RelativeError(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& reference) {
  return (analytic - reference).norm() / std::max(1e-6, reference.norm());
}

// Expects `step` = simulator.Step(q, u, true)'s B, ∂λ/∂u (when there are contacts) and A to
// match central differences (step eps) of re-solved steps to relative error 1e-4, with the same
// contacts on both sides of every u difference. `what` labels the failures.
void ExpectDerivativesMatchCentralDifferences(CqdcSimulator* simulator, const model::Model& model,
                                              const Eigen::VectorXd& q, const Eigen::VectorXd& u,
                                              const StepResult& step, const std::string& what) {
  const int nc = simulator->problem().num_contacts();
  const int nq = model.nq(), nv = model.nv(), nr = model.nq_r();
  const double eps = 1e-6;
  Eigen::MatrixXd B_fd(nq, nr), dlambda_fd(step.lambda.size(), nr);
  for (int j = 0; j < nr; ++j) {
    Eigen::VectorXd du = Eigen::VectorXd::Zero(nr);
    du[j] = eps;
    const StepResult plus = simulator->Step(q, u + du);
    ASSERT_EQ(simulator->problem().num_contacts(), nc) << what;
    const StepResult minus = simulator->Step(q, u - du);
    B_fd.col(j) = (plus.q_next - minus.q_next) / (2 * eps);
    dlambda_fd.col(j) = (plus.lambda - minus.lambda) / (2 * eps);
  }
  EXPECT_LT(RelativeError(step.B, B_fd), 1e-4) << what << "\nB\n" << step.B << "\nfd\n" << B_fd;
  if (nc > 0) {
    EXPECT_LT(RelativeError(step.dlambda_du, dlambda_fd), 1e-4) << what << "\ndlambda_du\n"
                                                                << step.dlambda_du << "\nfd\n"
                                                                << dlambda_fd;
  }

  Eigen::MatrixXd E(nq, nv);
  model.ConfigurationJacobian(q, E);
  Eigen::MatrixXd AE_fd(nq, nv);
  Eigen::VectorXd q_plus(nq), q_minus(nq);
  for (int j = 0; j < nv; ++j) {
    Eigen::VectorXd direction = Eigen::VectorXd::Zero(nv);
    direction[j] = 1.0;
    model.Integrate(q, direction, eps, q_plus);
    model.Integrate(q, direction, -eps, q_minus);
    const StepResult plus = simulator->Step(q_plus, u);
    ASSERT_EQ(simulator->problem().num_contacts(), nc) << what;
    const StepResult minus = simulator->Step(q_minus, u);
    AE_fd.col(j) = (plus.q_next - minus.q_next) / (2 * eps);
  }
  EXPECT_LT(RelativeError(step.A * E, AE_fd), 1e-4) << what << "\nA E\n"
                                                    << step.A * E << "\nfd\n"
                                                    << AE_fd;
}

class CqdcDerivatives : public ::testing::TestWithParam<std::string> {};

// B, ∂λ/∂u and A (with ∂J/∂q) against central differences at κ = 100 on every scene.
TEST_P(CqdcDerivatives, SmoothedDerivativesMatchCentralDifferences) {
  const auto model = LoadTask(GetParam(), {"sim.mode=smoothed", "sim.kappa=100"});
  CqdcOptions options = CqdcOptions::FromTask(model->task());
  options.include_dJ_dq = true;
  options.barrier.newton_decrement_tol = 1e-14;
  CqdcSimulator simulator(model, options);
  const Eigen::VectorXd q = model->q_start();
  const Eigen::VectorXd u = PressingCommand(*model, 0.02);
  const StepResult step = simulator.Step(q, u, true);
  ASSERT_EQ(step.status, StepStatus::kSolved) << step.solver_status;
  ASSERT_TRUE(step.has_derivatives);
  ExpectDerivativesMatchCentralDifferences(&simulator, *model, q, u, step, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Scenes, CqdcDerivatives, ::testing::ValuesIn(kTasks));

// Away from contact switches the exact SOCP step is smooth: B against central differences.
TEST(CqdcExact, ExactDerivativeOfPushMatchesCentralDifferences) {
  const auto model = LoadTask("planar_pusher_box", {"sim.mode=exact", "sim.cone=icecream"});
  CqdcOptions options = CqdcOptions::FromTask(model->task());
  options.exact.conic.tol_gap_abs = 1e-12;
  options.exact.conic.tol_gap_rel = 1e-12;
  options.exact.conic.tol_feas = 1e-12;
  CqdcSimulator simulator(model, options);
  const Eigen::VectorXd q = model->q_start();
  Eigen::VectorXd u = model->u_start();
  u[0] += 0.05;  // Push into the box: a sliding-free push along x.
  u[1] += 0.01;
  const StepResult step = simulator.Step(q, u, true);
  ASSERT_EQ(step.status, StepStatus::kSolved) << step.solver_status;
  ASSERT_GT(simulator.problem().num_contacts(), 0);
  const double eps = 1e-6;
  Eigen::MatrixXd B_fd(model->nq(), model->nq_r());
  for (int j = 0; j < model->nq_r(); ++j) {
    Eigen::VectorXd du = Eigen::VectorXd::Zero(model->nq_r());
    du[j] = eps;
    const Eigen::VectorXd plus = simulator.Step(q, u + du).q_next;   // Step's result is reused:
    const Eigen::VectorXd minus = simulator.Step(q, u - du).q_next;  // copy before the next call.
    B_fd.col(j) = (plus - minus) / (2 * eps);
  }
  EXPECT_LT(RelativeError(step.B, B_fd), 1e-4) << "B\n" << step.B << "\nfd\n" << B_fd;
}

// A box resting on the table: the exact normal impulses sum to m g h, and the smoothed step
// approaches the exact one monotonically as κ grows.
TEST(CqdcResting, ContactImpulseBalancesWeightAndSmoothedConvergesToExact) {
  const std::vector<std::string> exact_overrides = {"sim.mode=exact", "sim.cone=icecream"};
  const auto model = LoadTask("iiwa_box", exact_overrides);
  CqdcSimulator exact(model, CqdcOptions::FromTask(model->task()));
  const Eigen::VectorXd q = model->q_start();
  const Eigen::VectorXd u = model->u_start();
  const StepResult rest = exact.Step(q, u);
  ASSERT_EQ(rest.status, StepStatus::kSolved) << rest.solver_status;
  const model::ObjectInfo& box = model->objects().front();
  double normal_impulse_z = 0.0;
  int table_contacts = 0;
  for (int k = 0; k < exact.problem().num_contacts(); ++k) {
    const contact::Contact& c = exact.contacts()[k];
    if (c.category != contact::PairCategory::kObjectEnvironment) continue;
    ++table_contacts;
    const double f_n = rest.lambda[3 * k] / c.mu;
    normal_impulse_z +=
        f_n * c.n_W.z() + rest.lambda[3 * k + 1] * c.t1_W.z() + rest.lambda[3 * k + 2] * c.t2_W.z();
  }
  ASSERT_GT(table_contacts, 0);
  const double h = model->task().sim.h;
  const double weight_impulse = box.mass * -model->gravity().z() * h;
  EXPECT_NEAR(normal_impulse_z, weight_impulse, 1e-6 * weight_impulse);
  EXPECT_LT((rest.q_next - q).head(3).norm(), 1e-6);

  double previous = std::numeric_limits<double>::infinity();
  for (double kappa : {1e1, 1e2, 1e3, 1e4, 1e5}) {
    const auto smoothed_model = LoadTask("iiwa_box", {"sim.mode=smoothed", "sim.cone=icecream",
                                                      "sim.kappa=" + std::to_string(kappa)});
    CqdcSimulator smoothed(smoothed_model, CqdcOptions::FromTask(smoothed_model->task()));
    const StepResult step = smoothed.Step(q, u);
    ASSERT_EQ(step.status, StepStatus::kSolved) << kappa << " " << step.solver_status;
    const double difference = (step.q_next - rest.q_next).norm();
    EXPECT_LT(difference, previous) << "kappa " << kappa;
    previous = difference;
  }
  EXPECT_LT(previous, 1e-4);
}

// In the plane one tangent makes the pyramid exact: both forms give the same step, exact and
// smoothed.
TEST(CqdcPlanar, PyramidAndIcecreamAgreeInThePlane) {
  for (const std::string mode : {"exact", "smoothed"}) {
    const auto icecream = LoadTask("planar_hand_ball", {"sim.mode=" + mode, "sim.cone=icecream"});
    const auto pyramid = LoadTask("planar_hand_ball", {"sim.mode=" + mode, "sim.cone=pyramid"});
    CqdcSimulator a(icecream, CqdcOptions::FromTask(icecream->task()));
    CqdcSimulator b(pyramid, CqdcOptions::FromTask(pyramid->task()));
    const Eigen::VectorXd q = icecream->q_start();
    const Eigen::VectorXd u = PressingCommand(*icecream, 0.05);
    const StepResult sa = a.Step(q, u);
    const StepResult sb = b.Step(q, u);
    ASSERT_EQ(sa.status, StepStatus::kSolved) << mode;
    ASSERT_EQ(sb.status, StepStatus::kSolved) << mode;
    ASSERT_GT(sa.lambda.size(), 0);
    EXPECT_LT((sa.q_next - sb.q_next).norm(), 1e-6) << mode;
    EXPECT_LT((sa.lambda - sb.lambda).norm(), 1e-6 * std::max(1.0, sa.lambda.norm())) << mode;
  }
}

// Frozen objects (mass_scale = 0) do not move however hard they are pushed.
TEST(CqdcFrozen, MassScaleZeroFreezesObjects) {
  const auto model = LoadTask("planar_pusher_box", {"sim.mass_scale=0"});
  CqdcSimulator simulator(model, CqdcOptions::FromTask(model->task()));
  Eigen::VectorXd u = model->u_start();
  u[0] += 0.1;
  const StepResult step = simulator.Step(model->q_start(), u);
  ASSERT_EQ(step.status, StepStatus::kSolved);
  EXPECT_EQ((step.q_next - model->q_start()).head(model->nq_o()).norm(), 0.0);
  EXPECT_GT(step.q_next[model->nq_o()] - model->q_start()[model->nq_o()], 0.0);
}

// Resting on a support, frozen objects (mass_scale = 0) keep the robot's step well posed: the
// smoothed and the exact step solve, the object stays, and B, ∂λ/∂u and A (with ∂J/∂q) are finite
// and match central differences of re-solved steps.
TEST(CqdcFrozen, FrozenObjectOnASupportGivesARobotStepWithDerivatives) {
  for (const std::string mode : {"smoothed", "exact"}) {
    const auto model = LoadTask("planar_hand_ball", {"sim.mode=" + mode, "sim.mass_scale=0"});
    CqdcOptions options = CqdcOptions::FromTask(model->task());
    options.include_dJ_dq = true;
    options.barrier.newton_decrement_tol = 1e-20;
    options.exact.conic.tol_gap_abs = options.exact.conic.tol_gap_rel = 1e-12;
    options.exact.conic.tol_feas = 1e-12;
    CqdcSimulator simulator(model, options);
    const Eigen::VectorXd q = model->q_start();
    const Eigen::VectorXd u = PressingCommand(*model, 0.02);
    const int nr = model->nq_r(), nq_o = model->nq_o();
    const StepResult step = simulator.Step(q, u, true);
    ASSERT_EQ(step.status, StepStatus::kSolved) << mode << " " << step.solver_status;
    ASSERT_TRUE(step.has_derivatives) << mode;
    ASSERT_GT(simulator.problem().num_contacts(), 0) << mode;
    EXPECT_EQ(step.q_next.head(nq_o), q.head(nq_o)) << mode;
    EXPECT_GT((step.q_next - q).tail(nr).norm(), 0.0) << mode;
    ASSERT_TRUE(step.A.allFinite() && step.B.allFinite() && step.dlambda_du.allFinite()) << mode;

    ExpectDerivativesMatchCentralDifferences(&simulator, *model, q, u, step, mode);
  }
}

// A contact just inside the detection distance δ leaves it on one side of the ∂J/∂q central
// difference: A (with ∂J/∂q) is still the derivative of the step, here against central differences
// of re-solved steps small enough that the contact stays on both sides.
TEST(CqdcDJDq, ContactAtTheDetectionDistanceKeepsABoundedDerivative) {
  const auto model = LoadTask("planar_pusher_box", {"sim.mode=smoothed"});
  CqdcOptions options = CqdcOptions::FromTask(model->task());
  options.include_dJ_dq = true;
  options.barrier.newton_decrement_tol = 1e-20;
  CqdcSimulator simulator(model, options);
  const int nq = model->nq(), nv = model->nv(), nr = model->nq_r(), nq_o = model->nq_o();
  const double delta = model->task().contact.detection_distance;
  // The pusher moved straight back (−x) from the box's face, to φ = δ − 0.5 dJ_dq_step.
  Eigen::VectorXd q = model->q_start();
  simulator.Step(q, q.tail(nr));
  ASSERT_EQ(simulator.problem().num_contacts(), 1);
  q[nq_o] -= delta - simulator.problem().phi[0] - 0.5 * options.dJ_dq_step;
  Eigen::VectorXd u = q.tail(nr);
  u[0] += 0.01;
  const StepResult step = simulator.Step(q, u, true);
  ASSERT_EQ(step.status, StepStatus::kSolved) << step.solver_status;
  ASSERT_TRUE(step.has_derivatives);
  ASSERT_EQ(simulator.problem().num_contacts(), 1);
  ASSERT_GT(simulator.problem().phi[0], delta - options.dJ_dq_step);

  const double eps = 1e-7;  // Below δ − φ: the contact stays in the model.
  Eigen::MatrixXd E(nq, nv);
  model->ConfigurationJacobian(q, E);
  Eigen::MatrixXd AE_fd(nq, nv);
  Eigen::VectorXd q_plus(nq), q_minus(nq);
  for (int j = 0; j < nv; ++j) {
    Eigen::VectorXd direction = Eigen::VectorXd::Zero(nv);
    direction[j] = 1.0;
    model->Integrate(q, direction, eps, q_plus);
    model->Integrate(q, direction, -eps, q_minus);
    const StepResult plus = simulator.Step(q_plus, u);
    ASSERT_EQ(simulator.problem().num_contacts(), 1) << "direction " << j;
    const StepResult minus = simulator.Step(q_minus, u);
    ASSERT_EQ(simulator.problem().num_contacts(), 1) << "direction " << j;
    AE_fd.col(j) = (plus.q_next - minus.q_next) / (2 * eps);
  }
  EXPECT_LT(RelativeError(step.A * E, AE_fd), 1e-4) << "A E\n" << step.A * E << "\nfd\n" << AE_fd;
}

// Step may be given its own previous result (q_next, the clamped u): it gives the step from copies
// of them, bit for bit, on a simulator with the same history.
TEST(CqdcAliasing, StepFromThePreviousResultEqualsStepFromACopy) {
  for (const std::string mode : {"smoothed", "exact"}) {
    const auto model = LoadTask("allegro_hand_ball", {"sim.mode=" + mode});
    const CqdcOptions options = CqdcOptions::FromTask(model->task());
    CqdcSimulator aliased(model, options), copied(model, options);
    Eigen::VectorXd u = model->u_start();
    for (int i = 0; i < u.size(); ++i) u[i] += 0.05 * ((i % 2 == 0) ? 1.0 : -1.0);
    const StepResult& previous = aliased.Step(model->q_start(), u);
    ASSERT_EQ(previous.status, StepStatus::kSolved) << mode;
    const Eigen::VectorXd q_next = previous.q_next, u_clamped = previous.u;
    ASSERT_EQ(copied.Step(model->q_start(), u).q_next, q_next) << mode;
    const StepResult& reference = copied.Step(q_next, u_clamped, true);
    const StepResult& step = aliased.Step(previous.q_next, previous.u, true);
    ASSERT_EQ(reference.status, StepStatus::kSolved) << mode;
    ASSERT_TRUE(step.has_derivatives) << mode;
    EXPECT_EQ(step.q_next, reference.q_next) << mode;
    EXPECT_EQ(step.u, reference.u) << mode;
    EXPECT_EQ(step.A, reference.A) << mode;
    EXPECT_EQ(step.B, reference.B) << mode;
  }
}

// Out of contact the robot reaches its command in one step (Q_r = h² K_r, τ_r = h K_r (u − q_r)).
TEST(CqdcFreeMotion, RobotReachesItsCommandOutOfContact) {
  const auto model = LoadTask("planar_pusher_box", {"sim.mode=exact"});
  CqdcSimulator simulator(model, CqdcOptions::FromTask(model->task()));
  Eigen::VectorXd u = model->u_start();
  u[0] -= 0.1;  // Away from the box.
  const StepResult step = simulator.Step(model->q_start(), u);
  ASSERT_EQ(step.status, StepStatus::kSolved);
  EXPECT_LT((step.q_next.tail(model->nq_r()) - u).norm(), 1e-6);
}

// A slow push of the box: the CQDC trajectory tracks MuJoCo's second-order one.
TEST(CqdcVsMujoco, SlowPushTracksSecondOrderDynamics) {
  const auto model = LoadTask("planar_pusher_box", {"sim.mode=exact", "sim.cone=pyramid"});
  CqdcSimulator simulator(model, CqdcOptions::FromTask(model->task()));
  MujocoPlant plant(model);
  const int steps = 20;
  std::vector<Eigen::VectorXd> inputs;
  Eigen::VectorXd u = model->u_start();
  for (int k = 0; k < steps; ++k) {
    u[0] += 0.01;  // 1 cm per step of 0.1 s: 0.2 m in 2 s.
    inputs.push_back(u);
  }
  Eigen::VectorXd q = model->q_start();
  std::vector<Eigen::VectorXd> cqdc = {q};
  for (const Eigen::VectorXd& uk : inputs) {
    const StepResult step = simulator.Step(q, uk);
    ASSERT_EQ(step.status, StepStatus::kSolved);
    q = step.q_next;
    cqdc.push_back(q);
  }
  const PlantResult executed = plant.Execute(model->q_start(), inputs);
  ASSERT_EQ(executed.status, PlantStatus::kOk);
  ASSERT_EQ(executed.q.size(), cqdc.size());
  // Integral of the box position error over the push, and the displacement both produce.
  double integral = 0.0;
  for (size_t k = 0; k < cqdc.size(); ++k) {
    integral += (cqdc[k].head(2) - executed.q[k].head(2)).norm() * model->task().sim.h;
  }
  const double cqdc_travel = cqdc.back()[0] - cqdc.front()[0];
  const double mujoco_travel = executed.q.back()[0] - executed.q.front()[0];
  EXPECT_GT(cqdc_travel, 0.1);
  EXPECT_GT(mujoco_travel, 0.1);
  EXPECT_LT(integral, 0.01) << "integral position error [m s] over 2 s";
}

// A hold of a negative, non-finite or more than INT_MAX-step duration is a settle_time input error,
// for Hold and, before any step, for Execute.
TEST(MujocoPlantHold, InvalidDurationsAreSettleTimeInputErrors) {
  const auto model = LoadTask("planar_pusher_box");
  MujocoPlant plant(model);
  plant.Reset(model->q_start());
  Eigen::VectorXd q;
  for (const double seconds :
       {-1.0, std::nan(""), std::numeric_limits<double>::infinity(), 1e300}) {
    try {
      plant.Hold(seconds, &q);
      ADD_FAILURE() << "no error for " << seconds;
    } catch (const io::InputError& e) {
      EXPECT_EQ(e.field(), "settle_time") << seconds;
    }
  }
  EXPECT_EQ(plant.Hold(0.0, &q), PlantStatus::kOk);
  PlantOptions options;
  options.settle_time = std::numeric_limits<double>::infinity();
  MujocoPlant settling(model, options);
  EXPECT_THROW(settling.Execute(model->q_start(), {model->u_start()}), io::InputError);
}

// A settle adds round(settle_time / timestep) MuJoCo steps and one sample, the settled state.
TEST(MujocoPlantHold, SettleAddsItsStepsAndTheSettledSample) {
  const auto model = LoadTask("planar_pusher_box");
  PlantOptions options;
  options.settle_time = 0.25;
  MujocoPlant plant(model, options);
  const PlantResult result = plant.Execute(model->q_start(), {model->u_start(), model->u_start()});
  ASSERT_EQ(result.status, PlantStatus::kOk);
  EXPECT_EQ(result.q.size(), 4u);
  EXPECT_EQ(result.mujoco_steps,
            2 * plant.substeps() + std::lround(options.settle_time / plant.mj()->opt.timestep));
}

// max_wall_time_s bounds a hold, alone or as the settle of an execution, which then ends at the
// last step's sample without a settled state.
TEST(MujocoPlantHold, HoldStopsAtTheWallTimeLimit) {
  const auto model = LoadTask("planar_pusher_box");
  PlantOptions options;
  options.max_wall_time_s = 0.01;
  options.settle_time = 1e5;  // About 1e8 MuJoCo steps: far more than 0.01 s of wall time.
  MujocoPlant plant(model, options);
  plant.Reset(model->q_start());
  Eigen::VectorXd q;
  EXPECT_EQ(plant.Hold(options.settle_time, &q), PlantStatus::kTimeLimit);
  const PlantResult result = plant.Execute(model->q_start(), {model->u_start()});
  EXPECT_EQ(result.status, PlantStatus::kTimeLimit);
  EXPECT_EQ(result.q.size(), 2u);
  EXPECT_LT(result.mujoco_steps, std::lround(options.settle_time / plant.mj()->opt.timestep));
}

TEST(CqdcInput, WrongLengthsAndNonFiniteValuesAreInputErrors) {
  const auto model = LoadTask("planar_hand_ball");
  CqdcSimulator simulator(model, CqdcOptions::FromTask(model->task()));
  const Eigen::VectorXd q = model->q_start();
  const Eigen::VectorXd u = model->u_start();
  EXPECT_THROW(simulator.Step(q.head(q.size() - 1), u), io::InputError);
  EXPECT_THROW(simulator.Step(q, u.head(u.size() - 1)), io::InputError);
  Eigen::VectorXd bad = u;
  bad[0] = std::nan("");
  EXPECT_THROW(simulator.Step(q, bad), io::InputError);
  CqdcOptions options = CqdcOptions::FromTask(model->task());
  options.barrier.kappa = 0.0;
  EXPECT_THROW(CqdcSimulator(model, options), io::InputError);
  EXPECT_THROW(simulator.set_kappa(-1.0), io::InputError);
  EXPECT_THROW(simulator.set_kappa(std::nan("")), io::InputError);
}

// set_kappa gives the step of a simulator built with that κ, bit for bit, in both directions of
// an annealing schedule.
TEST(CqdcKappa, SetKappaMatchesASimulatorBuiltWithIt) {
  const auto model = LoadTask("allegro_hand_ball", {"sim.mode=smoothed"});
  const Eigen::VectorXd q = model->q_start();
  const Eigen::VectorXd u = PressingCommand(*model, 0.02);
  CqdcSimulator annealed(model, CqdcOptions::FromTask(model->task()));
  for (double kappa : {200.0, 1500.0, 6000.0, 300.0}) {
    CqdcOptions options = CqdcOptions::FromTask(model->task());
    options.barrier.kappa = kappa;
    CqdcSimulator fresh(model, options);
    annealed.set_kappa(kappa);
    const StepResult a = annealed.Step(q, u, true);
    const StepResult b = fresh.Step(q, u, true);
    ASSERT_EQ(a.status, StepStatus::kSolved) << "kappa " << kappa;
    EXPECT_EQ(a.q_next, b.q_next) << "kappa " << kappa;
    EXPECT_EQ(a.lambda, b.lambda) << "kappa " << kappa;
    EXPECT_EQ(a.B, b.B) << "kappa " << kappa;
    EXPECT_EQ(a.dlambda_du, b.dlambda_du) << "kappa " << kappa;
  }
}

// A capped Newton solve reports its status instead of returning a silent wrong step.
TEST(CqdcStatus, IterationCapIsReportedNotHidden) {
  const auto model = LoadTask("allegro_hand_ball", {"sim.mode=smoothed"});
  CqdcOptions options = CqdcOptions::FromTask(model->task());
  options.barrier.max_newton_iterations = 1;
  options.barrier.continuation = ContinuationMode::kNever;
  CqdcSimulator simulator(model, options);
  const StepResult step = simulator.Step(model->q_start(), PressingCommand(*model, 0.05), true);
  EXPECT_NE(step.status, StepStatus::kSolved);
  EXPECT_FALSE(step.has_derivatives);
}

// Relative difference of two steps' outputs; q_next is compared through the increment q+ − q.
double StepDifference(const StepResult& a, const StepResult& b, const Eigen::VectorXd& q) {
  return std::max({RelativeError(a.q_next - q, b.q_next - q), RelativeError(a.lambda, b.lambda),
                   RelativeError(a.A, b.A), RelativeError(a.B, b.B),
                   RelativeError(a.dlambda_du, b.dlambda_du)});
}

class CqdcWarmStart : public ::testing::TestWithParam<std::string> {};

// Starting each Newton solve from the previous step's v* gives the cold step (within the Newton
// tolerance): along a rollout, and for the nearby commands a planner tries around one state, where
// it also takes fewer Newton steps. Repeating a step from its own v* takes none, and
// ClearWarmStart starts cold again.
TEST_P(CqdcWarmStart, WarmStartedStepsMatchColdStepsAndNearbyOnesTakeFewerNewtonSteps) {
  const auto model = LoadTask(GetParam(), {"sim.mode=smoothed", "sim.kappa=100"});
  const CqdcOptions cold_options = CqdcOptions::FromTask(model->task());
  CqdcOptions warm_options = cold_options;
  warm_options.warm_start = true;
  CqdcSimulator cold(model, cold_options);
  CqdcSimulator warm(model, warm_options);
  Eigen::VectorXd q = model->q_start();
  for (int t = 0; t < 6; ++t) {
    const Eigen::VectorXd u = PressingCommand(*model, 0.005 * (t + 1));
    const StepResult cold_step = cold.Step(q, u, true);
    const StepResult warm_step = warm.Step(q, u, true);
    ASSERT_EQ(cold_step.status, StepStatus::kSolved) << "rollout step " << t;
    ASSERT_EQ(warm_step.status, StepStatus::kSolved) << "rollout step " << t;
    ASSERT_TRUE(warm_step.has_derivatives);
    EXPECT_LT(StepDifference(warm_step, cold_step, q), 1e-6) << "rollout step " << t;
    q = cold_step.q_next;
  }

  q = model->q_start();
  const Eigen::VectorXd u = PressingCommand(*model, 0.02);
  int cold_iterations = 0, warm_iterations = 0;
  for (int j = 0; j < 6; ++j) {
    Eigen::VectorXd u_j = u;
    u_j[j % u.size()] += 1e-3;
    const StepResult cold_step = cold.Step(q, u_j, true);
    const StepResult warm_step = warm.Step(q, u_j, true);
    ASSERT_EQ(warm_step.status, StepStatus::kSolved) << "command " << j;
    EXPECT_LT(StepDifference(warm_step, cold_step, q), 1e-6) << "command " << j;
    cold_iterations += cold_step.iterations;
    warm_iterations += warm_step.iterations;
  }
  EXPECT_LT(warm_iterations, cold_iterations);

  const StepResult first = warm.Step(q, u, true);
  const StepResult again = warm.Step(q, u, true);
  EXPECT_EQ(again.iterations, 0) << again.solver_status;
  EXPECT_LT(StepDifference(again, first, q), 1e-9);
  warm.ClearWarmStart();
  EXPECT_EQ(warm.Step(q, u).iterations, cold.Step(q, u).iterations);
}

// Exact mode: the interior-point solver started from the previous step's solution gives the cold
// step (both at tight conic tolerances) along a rollout, in fewer iterations; ClearWarmStart
// starts cold again. At a gap g the conic solution fixes v* only to about √(g / λ_min(Q)), and the
// free ball's block of Q is the small ε M_o (REFERENCES.md §1): 5e-4 relative on the Allegro
// scene, where warm and cold differ by up to 7e-5 (1e-5 would do for the planar scenes).
TEST_P(CqdcWarmStart, ExactWarmStartedStepsMatchColdStepsInFewerIterations) {
  const auto model = LoadTask(GetParam(), {"sim.mode=exact"});
  CqdcOptions cold_options = CqdcOptions::FromTask(model->task());
  cold_options.exact.conic.tol_gap_abs = cold_options.exact.conic.tol_gap_rel = 1e-11;
  cold_options.exact.conic.tol_feas = 1e-11;
  CqdcOptions warm_options = cold_options;
  warm_options.warm_start = true;
  CqdcSimulator cold(model, cold_options);
  CqdcSimulator warm(model, warm_options);
  Eigen::VectorXd q = model->q_start();
  int cold_iterations = 0, warm_iterations = 0;
  for (int t = 0; t < 8; ++t) {
    const Eigen::VectorXd u = PressingCommand(*model, 0.002 * (t + 1));
    const StepResult cold_step = cold.Step(q, u);
    const StepResult warm_step = warm.Step(q, u);
    ASSERT_EQ(cold_step.status, StepStatus::kSolved) << "rollout step " << t;
    ASSERT_EQ(warm_step.status, StepStatus::kSolved) << "rollout step " << t;
    EXPECT_LT(RelativeError(warm_step.q_next - q, cold_step.q_next - q), 5e-4)
        << "rollout step " << t;
    EXPECT_LT(RelativeError(warm_step.lambda, cold_step.lambda), 5e-4) << "rollout step " << t;
    if (t > 0) {
      cold_iterations += cold_step.iterations;
      warm_iterations += warm_step.iterations;
    }
    q = cold_step.q_next;
  }
  EXPECT_LT(warm_iterations, cold_iterations);
  const Eigen::VectorXd u = PressingCommand(*model, 0.02);
  warm.ClearWarmStart();
  EXPECT_EQ(warm.Step(q, u).iterations, cold.Step(q, u).iterations);
}

INSTANTIATE_TEST_SUITE_P(Scenes, CqdcWarmStart,
                         ::testing::Values("planar_hand_ball", "allegro_hand_ball",
                                           "planar_pusher_box"));

}  // namespace
}  // namespace contactplan::sim
