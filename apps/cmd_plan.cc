#include "apps/cmd_plan.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/bench_mpc.h"
#include "apps/cli_common.h"
#include "apps/plots.h"
#include "apps/view_page.h"
#include "contactplan/io/atomic_file.h"
#include "contactplan/io/clock.h"
#include "contactplan/io/error.h"
#include "contactplan/io/json_eigen.h"
#include "contactplan/model/scene_export.h"
#include "contactplan/plan/local/local_plan.h"
#include "contactplan/sim/cqdc.h"
#include "contactplan/sim/mujoco_plant.h"

namespace contactplan::cli {
namespace {

struct PlanArgs {
  TaskArgs task;
  std::string planner = "mpc";
  std::optional<int> seed;  // --seed; the task's seed when not given.
  std::string model;
  std::string plant;
  double settle_time_s = 0.5;
  std::string out;
  bool json = false;
  bool no_html = false;
  bool no_plots = false;
};

using io::Clock;
using io::SecondsSince;

nlohmann::json IterationJson(const plan::TrajoptIteration& it) {
  return {{"cost", it.cost},
          {"predicted_cost", io::NumberOrNull(it.predicted_cost)},
          {"candidate_cost", io::NumberOrNull(it.candidate_cost)},
          {"ratio", io::NumberOrNull(it.ratio)},
          {"trust_radius", it.trust_radius},
          {"kappa", it.kappa},
          {"accepted", it.accepted},
          {"solver_status", it.solver_status},
          {"solver_iterations", it.solver_iterations},
          {"invalid_models", it.invalid_models},
          {"model_time_s", it.model_time_s},
          {"solve_time_s", it.solve_time_s},
          {"rollout_time_s", it.rollout_time_s}};
}

nlohmann::json Trajectory(const std::vector<Eigen::VectorXd>& x) {
  nlohmann::json rows = nlohmann::json::array();
  for (const Eigen::VectorXd& row : x) rows.push_back(io::ToJson(row));
  return rows;
}

nlohmann::json ObjectTrajectory(const std::vector<Eigen::VectorXd>& q,
                                const model::ObjectInfo& object) {
  nlohmann::json rows = nlohmann::json::array();
  for (const Eigen::VectorXd& row : q)
    rows.push_back(io::ToJson(row.segment(object.q_index, object.nq)));
  return rows;
}

nlohmann::json ErrorJson(const plan::PoseError& error) {
  return {{"position_m", error.position_m}, {"orientation_deg", error.orientation_deg}};
}

// Frames {"t": t_k, "poses": X_WB per geom-carrying body} of configurations q_k at t_k = k h, the
// last at `t_last` instead when t_last ≥ 0 (the settled state of the validation).
nlohmann::json PoseFrames(const model::Model& model, model::Data& data,
                          const std::vector<Eigen::VectorXd>& q, double t_last) {
  nlohmann::json poses = model::BodyPosesJson(model, data, q)["poses"];
  nlohmann::json frames = nlohmann::json::array();
  for (size_t k = 0; k < q.size(); ++k) {
    const bool settled = t_last >= 0.0 && k + 1 == q.size();
    const double t = settled ? t_last : static_cast<double>(k) * model.task().sim.h;
    frames.push_back({{"t", t}, {"poses", std::move(poses[k])}});
  }
  return frames;
}

// Geom-carrying bodies moved by a robot joint (the joint's body or one of its ancestors').
nlohmann::json RobotBodies(const model::Model& model) {
  const mjModel* m = model.mj();
  std::vector<bool> robot(m->nbody, false);
  for (const model::RobotJointInfo& joint : model.robot_joints()) {
    robot[m->jnt_bodyid[joint.joint_id]] = true;
  }
  for (int b = 1; b < m->nbody; ++b) robot[b] = robot[b] || robot[m->body_parentid[b]];
  // GeomBodyNames lists the geom-carrying bodies in body-id order.
  const std::vector<std::string> bodies = model::GeomBodyNames(model);
  nlohmann::json names = nlohmann::json::array();
  size_t row = 0;
  for (int b = 0; b < m->nbody; ++b) {
    if (m->body_geomnum[b] == 0) continue;
    if (robot[b]) names.push_back(bodies[row]);
    ++row;
  }
  return names;
}

// Per frame q_k the CQDC contacts of the step at (q_k, u_k) (u_{K−1} held at the last frame): the
// contact point ½ (p_WA + p_WB), the normal n_W (from A to B) and the impulse on B in the world
// frame, f_n n_W + f_t1 t1_W (+ f_t2 t2_W) with f_n = λ_0 / μ (λ in cone coordinates, sim/cqdc.h).
nlohmann::json ContactFrames(const std::shared_ptr<const model::Model>& model,
                             const std::vector<Eigen::VectorXd>& q,
                             const std::vector<Eigen::VectorXd>& inputs) {
  sim::CqdcSimulator simulator(model, sim::CqdcOptions::FromTask(model->task()));
  const mjModel* m = model->mj();
  auto name = [&](mjtObj type, int id) {
    const char* n = mj_id2name(m, type, id);
    return n != nullptr ? std::string(n) : "#" + std::to_string(id);
  };
  nlohmann::json frames = nlohmann::json::array();
  for (size_t k = 0; k < q.size(); ++k) {
    const Eigen::VectorXd& u =
        inputs.empty() ? model->u_start() : inputs[std::min(k, inputs.size() - 1)];
    const sim::StepResult& step = simulator.Step(q[k], u);
    const int d = step.tangent_dim;
    // Planar steps leave out the contacts whose normal leaves the x-y plane (sim/cqdc.h).
    std::vector<const contact::Contact*> used;
    for (const contact::Contact& c : simulator.contacts()) {
      if (d == 2 || c.in_plane) used.push_back(&c);
    }
    if (static_cast<Eigen::Index>(used.size()) * (1 + d) != step.lambda.size()) {
      throw std::logic_error("CQDC step: " + std::to_string(step.lambda.size()) +
                             " impulse entries for " + std::to_string(used.size()) + " contacts");
    }
    nlohmann::json contacts = nlohmann::json::array();
    for (size_t i = 0; i < used.size(); ++i) {
      const contact::Contact& c = *used[i];
      const Eigen::VectorXd lambda = step.lambda.segment((1 + d) * i, 1 + d);
      Eigen::Vector3d impulse = lambda[0] / c.mu * c.n_W + lambda[1] * c.t1_W;
      if (d == 2) impulse += lambda[2] * c.t2_W;
      contacts.push_back({{"geoms", {name(mjOBJ_GEOM, c.geom_a), name(mjOBJ_GEOM, c.geom_b)}},
                          {"phi", c.phi},
                          {"point", io::ToJson(0.5 * (c.p_WA + c.p_WB))},
                          {"normal", io::ToJson(c.n_W)},
                          {"impulse", io::ToJson(impulse)}});
    }
    frames.push_back({{"t", static_cast<double>(k) * model->task().sim.h},
                      {"step_status", sim::ToString(step.status)},
                      {"contacts", std::move(contacts)}});
  }
  return frames;
}

// Position and orientation error of the goal object along q, at the frames' times.
nlohmann::json ErrorSeries(const plan::ObjectGoal& goal, const std::vector<Eigen::VectorXd>& q,
                           const nlohmann::json& frames) {
  nlohmann::json t = nlohmann::json::array(), position = nlohmann::json::array(),
                 orientation = nlohmann::json::array();
  for (size_t k = 0; k < q.size(); ++k) {
    const plan::PoseError error = goal.Error(q[k]);
    t.push_back(frames[k]["t"]);
    position.push_back(error.position_m);
    orientation.push_back(error.orientation_deg);
  }
  return {{"t", std::move(t)},
          {"position_m", std::move(position)},
          {"orientation_deg", std::move(orientation)}};
}

int RunPlan(const PlanArgs& args) {
  const Clock::time_point start = Clock::now();
  plan::LocalPlanOptions options;
  options.planner = plan::ParsePlannerKind(args.planner, "--planner");
  TaskArgs task_args = args.task;
  if (args.seed) {
    if (*args.seed < 0) throw io::InputError("", "--seed", "an integer >= 0");
    task_args.overrides.push_back("seed=" + std::to_string(*args.seed));
  }
  if (!args.model.empty()) task_args.overrides.push_back("planner.model=" + args.model);
  if (!args.plant.empty()) task_args.overrides.push_back("planner.plant=" + args.plant);
  sim::CheckSettleTime(args.settle_time_s, "--settle");
  options.settle_time_s = args.settle_time_s;
  const auto model = LoadTaskModel(task_args);
  options.planner_options = plan::ParsePlannerOptions(model->task());

  // Progress lines once the run is longer than a second.
  const std::string what = options.planner == plan::PlannerKind::kMpc ? "step" : "iteration";
  const plan::LocalPlan local =
      plan::PlanLocally(model, options, [&](int index, double cost, const plan::PoseError* error) {
        const double seconds = SecondsSince(start);
        if (seconds < 1.0) return;
        std::cerr << "contactplan plan: " << what << " " << index << "  cost " << cost;
        if (error != nullptr) {
          std::cerr << "  error " << error->position_m << " m " << error->orientation_deg << " deg";
        }
        std::cerr << "  elapsed " << seconds << " s\n";
      });
  const plan::ObjectGoal* goal = &local.goal;
  const plan::Validation& validation = local.validation;
  const std::vector<Eigen::VectorXd>& inputs = local.u;
  const std::vector<Eigen::VectorXd>& predicted = local.q_predicted;

  nlohmann::json result;
  result["format"] = "contactplan.result";
  result["version"] = kPageResultVersion;
  result["task"] = model->task().name;
  result["task_file"] = model->task().file;
  result["model_file"] = model->task().model_file;
  result["planner"] = plan::ToString(local.planner);
  result["model"] = plan::ToString(options.planner_options.trajopt.model);
  result["seed"] = model->task().seed;
  result["h"] = model->task().sim.h;
  nlohmann::json names = nlohmann::json::array();
  for (int i = 0; i < model->nq(); ++i) names.push_back(model->CoordinateName(i));
  result["coordinates"] = std::move(names);
  result["status"] = local.status;

  std::map<std::string, int> solver_statuses;
  nlohmann::json iterations = nlohmann::json::array();
  for (const auto& [step, it] : local.Iterations()) {
    ++solver_statuses[it->solver_status];
    nlohmann::json j = IterationJson(*it);
    if (local.mpc) j["step"] = step;
    iterations.push_back(std::move(j));
  }
  if (local.trajopt) {
    result["initial_cost"] = local.trajopt->initial_cost;
    result["cost"] = local.trajopt->cost;
    result["final_error"] = ErrorJson(goal->Error(local.q.back()));
  } else {
    nlohmann::json steps = nlohmann::json::array();
    std::vector<double> step_ms;
    for (size_t k = 0; k < local.mpc->steps.size(); ++k) {
      const plan::MpcStep& step = local.mpc->steps[k];
      step_ms.push_back(1e3 * step.planning_time_s);
      steps.push_back({{"step", k},
                       {"trajopt_status", plan::ToString(step.trajopt_status)},
                       {"trajopt_iterations", step.trajopt_iterations},
                       {"cost", step.cost},
                       {"planning_time_s", step.planning_time_s},
                       {"error", ErrorJson(step.error)}});
    }
    result["plant"] = plan::ToString(options.planner_options.mpc.plant);
    result["mpc_steps"] = std::move(steps);
    result["final_error"] = ErrorJson(local.mpc->final_error);
    result["median_step_ms"] = step_ms.empty() ? 0.0 : Quantile(step_ms, 0.5);
  }
  const double planning_s = local.planning_time_s;

  result["inputs"] = Trajectory(inputs);
  result["states"] = Trajectory(local.q);
  model::Data data(model);
  const double h = model->task().sim.h;
  // The plant samples t = k h, k = 0 … K, then the settled state (when it held the last command
  // for a settle time and did not stop early).
  const bool settled = validation.q.size() == inputs.size() + 2;
  const double t_settled =
      settled ? static_cast<double>(inputs.size()) * h + validation.settle_time_s : -1.0;
  nlohmann::json frames = {{"bodies", model::GeomBodyNames(*model)},
                           {"robot_bodies", RobotBodies(*model)},
                           {"predicted", PoseFrames(*model, data, predicted, -1.0)},
                           {"executed", PoseFrames(*model, data, validation.q, t_settled)}};
  result["object"] = {
      {"body", goal->object().body},
      {"kind", goal->object().kind == model::ObjectKind::kPlanar ? "planar" : "free"},
      {"target", io::ToJson(goal->target())},
      {"predicted", ObjectTrajectory(predicted, goal->object())},
      {"executed", ObjectTrajectory(validation.q, goal->object())},
      {"errors",
       {{"predicted", ErrorSeries(*goal, predicted, frames["predicted"])},
        {"executed", ErrorSeries(*goal, validation.q, frames["executed"])}}}};
  result["scene"] = model::SceneJson(*model);
  result["frames"] = std::move(frames);
  result["contacts"] = ContactFrames(model, predicted, inputs);
  result["iterations"] = std::move(iterations);
  result["solver_statuses"] = solver_statuses;
  result["validation"] = {{"plant", "mujoco"},
                          {"plant_status", sim::ToString(validation.plant_status)},
                          {"success", validation.success},
                          {"position_error_m", validation.error.position_m},
                          {"orientation_error_deg", validation.error.orientation_deg},
                          {"position_tolerance_m", goal->position_tolerance_m()},
                          {"orientation_tolerance_deg", goal->orientation_tolerance_deg()},
                          {"settle_time_s", validation.settle_time_s}};
  result["timings"] = {{"planning_s", planning_s},
                       {"validation_s", validation.wall_time_s},
                       {"total_s", SecondsSince(start)}};

  std::vector<std::string> written;
  if (!args.out.empty()) {
    const std::string result_path = args.out + "/result.json";
    io::WriteFileAtomically(result_path, result.dump(1) + "\n");
    written.push_back(result_path);
    if (!args.no_html) {
      WritePage(result, result_path, args.out + "/plan.html");
      written.push_back(args.out + "/plan.html");
    }
    if (!args.no_plots) {
      for (std::string& path : WritePlots(result, args.out)) written.push_back(std::move(path));
    }
  }
  if (args.json) {
    std::cout << result.dump() << "\n";
  } else {
    std::cout << "status      " << result["status"].get<std::string>() << "\nvalidation  "
              << (validation.success ? "success" : "failure") << " (MuJoCo: position error "
              << validation.error.position_m << " m, orientation error "
              << validation.error.orientation_deg << " deg)\n";
    for (const std::string& path : written) std::cout << "wrote       " << path << "\n";
  }
  return validation.success ? kExitSuccess : kExitFailure;
}

}  // namespace

void RegisterPlanCommands(CLI::App* app, int* exit_code) {
  auto* command = app->add_subcommand(
      "plan", "Plan with local models (trajopt or MPC) and validate the plan in MuJoCo");
  auto args = std::make_shared<PlanArgs>();
  AddTaskOptions(command, &args->task);
  command->add_option("--planner", args->planner, "mpc | trajopt")->capture_default_str();
  command->add_option("--seed", args->seed, "Override the task's seed (an integer >= 0)");
  command->add_option("--model", args->model,
                      "Local model: motion_set | exact_taylor | smoothed_taylor | randomized "
                      "(default: planner.model)");
  command->add_option("--plant", args->plant, "MPC plant: mujoco | cqdc (default: planner.plant)");
  command
      ->add_option("--settle", args->settle_time_s,
                   "MuJoCo validation: hold the last command this long before measuring [s], "
                   "0 to " +
                       std::to_string(sim::kMaxSettleTimeS))
      ->capture_default_str();
  command->add_option("--out", args->out,
                      "Write DIR/result.json, DIR/plan.html and DIR/{cost,error,plan}.svg");
  command->add_flag("--json", args->json, "Print the result as one JSON object");
  command->add_flag("--no-html", args->no_html, "With --out: do not write DIR/plan.html");
  command->add_flag("--no-plots", args->no_plots,
                    "With --out: do not write the gnuplot plots DIR/{cost,error,plan}.svg");
  command->callback(
      [args, exit_code]() { *exit_code = RunCommand([&]() { return RunPlan(*args); }); });

  auto bench_args = std::make_shared<MpcBenchOptions>();
  bench_args->goals_dir = std::string(CONTACTPLAN_SOURCE_DIR) + "/tasks/goals";
  CLI::App* bench = BenchCommand(app)->add_subcommand(
      "mpc", "MPC on a seeded goal set in MuJoCo, motion set vs Taylor and randomized models");
  bench
      ->add_option("--task", bench_args->task,
                   "Task name (tasks/goals/<task>.yaml) or goal-set file")
      ->required();
  bench->add_option("--goals", bench_args->goals, "Number of goals")->capture_default_str();
  bench->add_option("--seed", bench_args->seed, "Goal-set seed")->capture_default_str();
  bench->add_option("--model", bench_args->models, "Local model (repeatable; default: all four)");
  bench->add_option("--set", bench_args->overrides, "Task override key.path=value (repeatable)");
  bench
      ->add_option("--plant", bench_args->plant,
                   "MPC plant: mujoco (reported) or cqdc (the planner's own model)")
      ->capture_default_str();
  bench->add_option("--goals-dir", bench_args->goals_dir, "Directory of goal-set files")
      ->capture_default_str();
  bench->add_flag("--json", bench_args->json, "Print one JSON row per model");
  bench->add_option("--runs-out", bench_args->runs_out,
                    "Write every run (goal, model, start and final errors, MPC status) to FILE "
                    "as JSON");
  bench->callback([bench_args, exit_code]() {
    *exit_code = RunCommand([&]() { return RunMpcBench(*bench_args); });
  });
}

}  // namespace contactplan::cli
