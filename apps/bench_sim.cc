#include "apps/bench_sim.h"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "contactplan/contact/contact_query.h"
#include "contactplan/io/clock.h"
#include "contactplan/io/error.h"
#include "contactplan/sim/cqdc.h"
#include "contactplan/sim/randomized.h"

namespace contactplan::cli {
namespace {

struct Timing {
  double median_us = 0.0, p90_us = 0.0;
  int runs = 0;
};

// Times `call` repeatedly (after one warm-up call) for about `seconds`, at least `min_runs` times.
Timing Measure(const std::function<void()>& call, double seconds, int min_runs) {
  call();
  std::vector<double> samples;
  const io::Clock::time_point start = io::Clock::now();
  while (static_cast<int>(samples.size()) < min_runs || io::SecondsSince(start) < seconds) {
    const io::Clock::time_point t0 = io::Clock::now();
    call();
    samples.push_back(1e6 * io::SecondsSince(t0));
    if (samples.size() >= 200000) break;
  }
  std::sort(samples.begin(), samples.end());
  Timing t;
  t.runs = static_cast<int>(samples.size());
  t.median_us = samples[samples.size() / 2];
  t.p90_us = samples[std::min(samples.size() - 1, samples.size() * 9 / 10)];
  return t;
}

Eigen::VectorXd PressingCommand(const model::Model& model) {
  Eigen::VectorXd u = model.u_start();
  for (int i = 0; i < u.size(); ++i) u[i] += 0.02 * ((i % 2 == 0) ? 1.0 : -1.0);
  model.ClampCommand(u);
  return u;
}

constexpr double kSqueeze = 0.005;     // [rad or m] per joint.
constexpr double kPressSeconds = 0.5;  // MuJoCo time under the squeezing command.

// u = q_r − kSqueeze sign(∂Σφ/∂q_r) over the robot-object contacts at q (∂φ/∂q_r = nᵀ J_c on the
// joint's velocity column): each robot joint that moves one of them closes it, the others hold;
// clamped.
Eigen::VectorXd SqueezingCommand(const std::shared_ptr<const model::Model>& model,
                                 const Eigen::VectorXd& q) {
  const contact::ContactQuery query(model);
  model::Data data(model);
  data.SetConfiguration(q);
  contact::ContactSet contacts;
  query.Compute(&data, &contacts, true);
  // Robot joint j is v[nv_o + j].
  const int nv_o = model->nv_o(), nr = model->nq_r();
  Eigen::VectorXd dphi = Eigen::VectorXd::Zero(nr);
  for (const contact::Contact& c : contacts) {
    if (c.category != contact::PairCategory::kObjectRobot) continue;
    for (int j = 0; j < nr; ++j) dphi[j] += c.n_W.dot(c.J_c.col(nv_o + j));
  }
  Eigen::VectorXd u = q.tail(model->nq_r());
  for (Eigen::Index j = 0; j < u.size(); ++j) {
    if (dphi[j] != 0.0) u[j] -= dphi[j] > 0.0 ? kSqueeze : -kSqueeze;
  }
  model->ClampCommand(u);
  return u;
}

// d->ctrl = u on the robot joints' position actuators, 0 on the others.
void SetCommand(const model::Model& model, const mjModel* m, mjData* d, const Eigen::VectorXd& u) {
  for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 0.0;
  for (size_t k = 0; k < model.robot_joints().size(); ++k) {
    for (int a = 0; a < m->nu; ++a) {
      if (m->actuator_trntype[a] == mjTRN_JOINT &&
          m->actuator_trnid[2 * a] == model.robot_joints()[k].joint_id) {
        d->ctrl[a] = u[static_cast<int>(k)];
      }
    }
  }
}

}  // namespace

int RunSimBench(const SimBenchOptions& options) {
  namespace fs = std::filesystem;
  std::vector<std::string> scenes = options.scenes;
  if (!fs::is_directory(options.tasks_dir)) {
    throw io::InputError(options.tasks_dir, "--tasks", "expected a directory of task files");
  }
  if (scenes.empty()) {
    for (const auto& entry : fs::directory_iterator(options.tasks_dir)) {
      if (entry.path().extension() == ".yaml") scenes.push_back(entry.path().stem().string());
    }
    std::sort(scenes.begin(), scenes.end());
  }
  nlohmann::json rows = nlohmann::json::array();
  nlohmann::json ratios = nlohmann::json::array();
  bool all_solved = true;
  auto add = [&](const std::string& scene, const std::string& name, const Timing& t,
                 nlohmann::json extra = nlohmann::json::object()) {
    nlohmann::json row = {{"scene", scene},           {"case", name},       {"state", "start"},
                          {"median_us", t.median_us}, {"p90_us", t.p90_us}, {"runs", t.runs}};
    row.update(extra);
    rows.push_back(row);
    if (!options.json) {
      const std::string state = row["state"];
      std::cout << std::left << std::setw(26) << scene << std::setw(36)
                << (state == "start" ? name : name + " @" + state) << std::right << std::setw(12)
                << std::fixed << std::setprecision(2) << t.median_us << std::setw(12) << t.p90_us
                << std::setw(9) << t.runs;
      if (extra.contains("threads")) std::cout << "  threads " << extra["threads"];
      std::cout << "\n";
    }
  };
  if (!options.json) {
    std::cout << std::left << std::setw(26) << "scene" << std::setw(36) << "case" << std::right
              << std::setw(12) << "median_us" << std::setw(12) << "p90_us" << std::setw(9)
              << "runs\n";
  }
  for (const std::string& scene : scenes) {
    const std::string path = (fs::path(options.tasks_dir) / (scene + ".yaml")).string();
    const auto model = model::Model::Load(model::ParseTaskFile(path, options.overrides));
    const Eigen::VectorXd q = model->q_start();
    const Eigen::VectorXd u = PressingCommand(*model);
    const double seconds = options.seconds_per_case;
    const int runs = options.min_runs;

    // The smoothed step cold (every call starts from v = 0 or Q⁻¹τ, phase 1 if neither is
    // strictly feasible) and warm (CqdcOptions::warm_start: the previous call's v*).
    // The cases set their own mode: a --set sim.mode does not relabel them.
    sim::CqdcOptions smoothed_options = sim::CqdcOptions::FromTask(model->task());
    smoothed_options.mode = model::StepMode::kSmoothed;
    sim::CqdcSimulator smoothed(model, smoothed_options);
    const int cold_iterations = smoothed.Step(q, u, true).iterations;
    all_solved &= smoothed.Step(q, u, true).status == sim::StepStatus::kSolved;
    const Timing step = Measure([&]() { smoothed.Step(q, u, false); }, seconds, runs);
    add(scene, "smoothed_step", step,
        {{"contacts", smoothed.problem().num_contacts()},
         {"warm_start", false},
         {"newton_iterations", cold_iterations}});
    const Timing step_derivatives = Measure([&]() { smoothed.Step(q, u, true); }, seconds, runs);
    add(scene, "smoothed_step_derivatives", step_derivatives, {{"warm_start", false}});
    sim::CqdcOptions warm_options = smoothed_options;
    warm_options.warm_start = true;
    sim::CqdcSimulator warm(model, warm_options);
    warm.Step(q, u, true);
    const sim::StepResult& warm_result = warm.Step(q, u, true);
    all_solved &= warm_result.status == sim::StepStatus::kSolved;
    const int warm_iterations = warm_result.iterations;
    const Timing warm_step = Measure([&]() { warm.Step(q, u, false); }, seconds, runs);
    add(scene, "smoothed_step_warm", warm_step,
        {{"warm_start", true}, {"newton_iterations", warm_iterations}});
    const Timing warm_step_derivatives = Measure([&]() { warm.Step(q, u, true); }, seconds, runs);
    add(scene, "smoothed_step_derivatives_warm", warm_step_derivatives, {{"warm_start", true}});

    sim::CqdcOptions exact_options = smoothed_options;
    exact_options.mode = model::StepMode::kExact;
    sim::CqdcSimulator exact(model, exact_options);
    all_solved &= exact.Step(q, u).status == sim::StepStatus::kSolved;
    add(scene, "exact_step", Measure([&]() { exact.Step(q, u); }, seconds, runs));

    // MuJoCo on the same model and state: position actuators at u, at rest, the task's gravity.
    mjModel* m = mj_copyModel(nullptr, model->mj());
    for (int i = 0; i < 3; ++i) m->opt.gravity[i] = model->gravity()[i];
    mjData* d = mj_makeData(m);
    std::vector<double> qpos(static_cast<size_t>(m->nq));
    model->ToQpos(q, qpos.data());
    const std::vector<double> qvel(static_cast<size_t>(m->nv), 0.0);
    // Restores a state and a command; `cold` also zeroes MuJoCo's warm start (the previous call's
    // qacc), so that its solver starts from the better of 0 and the unconstrained qacc.
    auto restore = [&](const std::vector<double>& qpos_r, const std::vector<double>& qvel_r,
                       const Eigen::VectorXd& command, bool cold) {
      if (cold) std::fill(d->qacc_warmstart, d->qacc_warmstart + m->nv, 0.0);
      std::copy(qpos_r.begin(), qpos_r.end(), d->qpos);
      std::copy(qvel_r.begin(), qvel_r.end(), d->qvel);
      SetCommand(*model, m, d, command);
    };
    std::vector<double> A(static_cast<size_t>(2 * m->nv + m->na) * (2 * m->nv + m->na));
    std::vector<double> B(static_cast<size_t>(2 * m->nv + m->na) * std::max(1, m->nu));
    // mjd_transitionFD (forward differences) at MuJoCo's current state.
    auto transition_fd_call = [&]() {
      mjd_transitionFD(m, d, 1e-6, 0, A.data(), m->nu > 0 ? B.data() : nullptr, nullptr, nullptr);
    };
    const Timing mujoco_step = Measure(
        [&]() {
          restore(qpos, qvel, u, false);
          mj_step(m, d);
        },
        seconds, runs);
    add(scene, "mujoco_step", mujoco_step, {{"warm_start", true}});
    const Timing mujoco_step_cold = Measure(
        [&]() {
          restore(qpos, qvel, u, true);
          mj_step(m, d);
        },
        seconds, runs);
    add(scene, "mujoco_step_cold", mujoco_step_cold, {{"warm_start", false}});
    restore(qpos, qvel, u, false);
    mj_forward(m, d);
    const Timing transition_fd = Measure(transition_fd_call, seconds, std::min(runs, 20));
    add(scene, "mujoco_transition_fd", transition_fd);

    // The pressed state (bench_sim.h): MuJoCo's state after kPressSeconds under the squeezing
    // command, and ours at its configuration with that command.
    mj_resetData(m, d);
    std::copy(qpos.begin(), qpos.end(), d->qpos);
    const Eigen::VectorXd u_press = SqueezingCommand(model, q);
    SetCommand(*model, m, d, u_press);
    while (d->time < kPressSeconds) mj_step(m, d);
    const std::vector<double> qpos_press(d->qpos, d->qpos + m->nq);
    const std::vector<double> qvel_press(d->qvel, d->qvel + m->nv);
    Eigen::VectorXd q_press(model->nq());
    model->FromQpos(qpos_press.data(), q_press);
    model->NormalizeQuaternions(q_press);
    const nlohmann::json pressed = {{"state", "pressed"}};
    sim::CqdcSimulator pressed_cold(model, smoothed_options);
    all_solved &= pressed_cold.Step(q_press, u_press, true).status == sim::StepStatus::kSolved;
    const Timing press_cold =
        Measure([&]() { pressed_cold.Step(q_press, u_press, true); }, seconds, runs);
    nlohmann::json extra = pressed;
    extra.update({{"contacts", pressed_cold.problem().num_contacts()}, {"warm_start", false}});
    add(scene, "smoothed_step_derivatives", press_cold, extra);
    sim::CqdcSimulator pressed_warm(model, warm_options);
    pressed_warm.Step(q_press, u_press, true);
    all_solved &= pressed_warm.Step(q_press, u_press, true).status == sim::StepStatus::kSolved;
    const Timing press_warm =
        Measure([&]() { pressed_warm.Step(q_press, u_press, true); }, seconds, runs);
    extra = pressed;
    extra["warm_start"] = true;
    add(scene, "smoothed_step_derivatives_warm", press_warm, extra);
    const Timing press_mujoco = Measure(
        [&]() {
          restore(qpos_press, qvel_press, u_press, false);
          mj_step(m, d);
        },
        seconds, runs);
    restore(qpos_press, qvel_press, u_press, false);
    mj_forward(m, d);
    const int press_contacts = d->ncon;
    extra = pressed;
    extra.update({{"warm_start", true}, {"mujoco_contacts", press_contacts}});
    add(scene, "mujoco_step", press_mujoco, extra);
    const Timing press_fd = Measure(transition_fd_call, seconds, std::min(runs, 20));
    add(scene, "mujoco_transition_fd", press_fd, pressed);
    mj_deleteData(d);
    mj_deleteModel(m);

    ratios.push_back({{"scene", scene},
                      {"smoothed_step_derivatives_over_mujoco_step",
                       step_derivatives.median_us / mujoco_step.median_us},
                      {"smoothed_step_derivatives_over_mujoco_step_cold",
                       step_derivatives.median_us / mujoco_step_cold.median_us},
                      {"smoothed_step_derivatives_warm_over_mujoco_step",
                       warm_step_derivatives.median_us / mujoco_step.median_us},
                      {"transition_fd_over_smoothed_step_derivatives",
                       transition_fd.median_us / step_derivatives.median_us},
                      {"transition_fd_over_smoothed_step_derivatives_warm",
                       transition_fd.median_us / warm_step_derivatives.median_us},
                      {"pressed",
                       {{"mujoco_contacts", press_contacts},
                        {"smoothed_step_derivatives_warm_over_mujoco_step",
                         press_warm.median_us / press_mujoco.median_us},
                        {"transition_fd_over_smoothed_step_derivatives",
                         press_fd.median_us / press_cold.median_us},
                        {"transition_fd_over_smoothed_step_derivatives_warm",
                         press_fd.median_us / press_warm.median_us}}}});

    // Randomized smoothing, 100 samples of the exact step, on 1 and 2 threads.
    sim::RandomizedSmoother smoother(model, exact_options);
    sim::RandomizedOptions randomized;
    randomized.samples = 100;
    randomized.sigma = model->task().sim.randomized_sigma;
    double t1 = 0.0;
    for (int threads : {1, 2}) {
      randomized.threads = threads;
      const Timing t = Measure([&]() { smoother.Smooth(q, u, randomized); }, seconds, 5);
      add(scene, "randomized_100", t, {{"threads", threads}});
      if (threads == 1) {
        t1 = t.median_us;
      } else {
        ratios.back()["randomized_speedup_2_threads"] = t1 / t.median_us;
      }
    }
  }
  if (options.json) {
    std::cout << nlohmann::json({{"rows", rows}, {"ratios", ratios}}).dump(1) << "\n";
  } else {
    std::cout << "\nratios\n" << ratios.dump(1) << "\n";
  }
  return all_solved ? 0 : 1;
}

}  // namespace contactplan::cli
