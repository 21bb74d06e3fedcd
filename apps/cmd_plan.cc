#include "apps/cmd_plan.h"

#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/bench_mpc.h"
#include "apps/cli_common.h"
#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"
#include "contactplan/io/json_eigen.h"
#include "contactplan/plan/local/mpc.h"
#include "contactplan/plan/local/planner_options.h"
#include "contactplan/plan/local/trajopt.h"
#include "contactplan/plan/local/validation.h"

namespace contactplan::cli {
namespace {

struct PlanArgs {
  TaskArgs task;
  std::string planner = "mpc";
  int seed = -1;
  std::string model;
  std::string plant;
  double settle_time_s = 0.5;
  std::string out;
  bool json = false;
};

using Clock = std::chrono::steady_clock;

nlohmann::json IterationJson(const plan::TrajoptIteration& it) {
  return {{"cost", it.cost},
          {"predicted_cost", it.predicted_cost},
          {"candidate_cost",
           std::isfinite(it.candidate_cost) ? nlohmann::json(it.candidate_cost) : nlohmann::json()},
          {"ratio", std::isfinite(it.ratio) ? nlohmann::json(it.ratio) : nlohmann::json()},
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

int RunPlan(const PlanArgs& args) {
  const Clock::time_point start = Clock::now();
  auto elapsed = [&]() { return std::chrono::duration<double>(Clock::now() - start).count(); };
  if (args.planner != "mpc" && args.planner != "trajopt") {
    throw io::InputError("", "--planner", "mpc or trajopt (got '" + args.planner + "')");
  }
  TaskArgs task_args = args.task;
  if (args.seed >= 0) task_args.overrides.push_back("seed=" + std::to_string(args.seed));
  if (!args.model.empty()) task_args.overrides.push_back("planner.model=" + args.model);
  if (!args.plant.empty()) task_args.overrides.push_back("planner.plant=" + args.plant);
  if (!(args.settle_time_s >= 0)) throw io::InputError("", "--settle", "a time >= 0");
  const auto model = LoadTaskModel(task_args);
  const plan::PlannerOptions options = plan::ParsePlannerOptions(model->task());
  const Eigen::VectorXd q0 = model->q_start();

  // Progress lines once the run is longer than a second.
  auto report = [&](const std::string& what, int index, double cost, const plan::PoseError* error,
                    double seconds) {
    if (seconds < 1.0) return;
    std::cerr << "contactplan plan: " << what << " " << index << "  cost " << cost;
    if (error != nullptr) {
      std::cerr << "  error " << error->position_m << " m " << error->orientation_deg << " deg";
    }
    std::cerr << "  elapsed " << seconds << " s\n";
  };

  nlohmann::json result;
  result["format"] = "contactplan.result";
  result["version"] = 1;
  result["task"] = model->task().name;
  result["task_file"] = model->task().file;
  result["model_file"] = model->task().model_file;
  result["planner"] = args.planner;
  result["model"] = plan::ToString(options.trajopt.model);
  result["seed"] = model->task().seed;
  result["h"] = model->task().sim.h;
  nlohmann::json names = nlohmann::json::array();
  for (int i = 0; i < model->nq(); ++i) names.push_back(model->CoordinateName(i));
  result["coordinates"] = std::move(names);

  std::vector<Eigen::VectorXd> inputs, states, predicted;
  std::map<std::string, int> solver_statuses;
  nlohmann::json iterations = nlohmann::json::array();
  double planning_s = 0.0;
  std::unique_ptr<plan::ObjectGoal> goal;
  if (args.planner == "trajopt") {
    plan::TrajectoryOptimizer optimizer(model, options.trajopt);
    goal = std::make_unique<plan::ObjectGoal>(optimizer.goal());
    optimizer.SetProgress([&](int i, const plan::TrajoptIteration& it, double) {
      report("iteration", i, it.accepted ? it.candidate_cost : it.cost, nullptr, elapsed());
    });
    const plan::TrajoptResult plan = optimizer.Solve(q0, model->u_start(), {});
    planning_s = plan.time_s;
    inputs = plan.u;
    states = plan.q;
    predicted = plan.q;
    for (const plan::TrajoptIteration& it : plan.iterations) {
      ++solver_statuses[it.solver_status];
      iterations.push_back(IterationJson(it));
    }
    result["status"] = plan::ToString(plan.status);
    result["initial_cost"] = plan.initial_cost;
    result["cost"] = plan.cost;
    result["final_error"] = ErrorJson(goal->Error(plan.q.back()));
  } else {
    plan::MpcController controller(model, options.mpc);
    goal = std::make_unique<plan::ObjectGoal>(controller.goal());
    const plan::MpcResult mpc = controller.Run(q0, [&](int k, const plan::MpcStep& step, double) {
      report("step", k, step.cost, &step.error, elapsed());
    });
    planning_s = mpc.time_s;
    inputs = mpc.u;
    states = mpc.q;
    predicted.push_back(q0);
    nlohmann::json steps = nlohmann::json::array();
    std::vector<double> step_ms;
    for (size_t k = 0; k < mpc.steps.size(); ++k) {
      const plan::MpcStep& step = mpc.steps[k];
      if (step.q_predicted.size() > 0) predicted.push_back(step.q_predicted);
      for (const plan::TrajoptIteration& it : step.iterations) {
        ++solver_statuses[it.solver_status];
        nlohmann::json j = IterationJson(it);
        j["step"] = k;
        iterations.push_back(std::move(j));
      }
      step_ms.push_back(1e3 * step.planning_time_s);
      steps.push_back({{"step", k},
                       {"trajopt_status", plan::ToString(step.trajopt_status)},
                       {"trajopt_iterations", step.trajopt_iterations},
                       {"cost", step.cost},
                       {"planning_time_s", step.planning_time_s},
                       {"error", ErrorJson(step.error)}});
    }
    result["status"] = plan::ToString(mpc.status);
    result["plant"] = plan::ToString(options.mpc.plant);
    result["mpc_steps"] = std::move(steps);
    result["final_error"] = ErrorJson(mpc.final_error);
    std::sort(step_ms.begin(), step_ms.end());
    result["median_step_ms"] = step_ms.empty() ? 0.0 : step_ms[step_ms.size() / 2];
  }

  const plan::Validation validation =
      plan::ValidateInMujoco(model, *goal, q0, inputs, args.settle_time_s);
  result["inputs"] = Trajectory(inputs);
  result["states"] = Trajectory(states);
  result["object"] = {{"body", goal->object().body},
                      {"target", io::ToJson(goal->target())},
                      {"predicted", ObjectTrajectory(predicted, goal->object())},
                      {"executed", ObjectTrajectory(validation.q, goal->object())}};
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
  result["timings"] = {
      {"planning_s", planning_s}, {"validation_s", validation.wall_time_s}, {"total_s", elapsed()}};

  if (!args.out.empty()) io::WriteFileAtomically(args.out + "/result.json", result.dump(1) + "\n");
  if (args.json) {
    std::cout << result.dump() << "\n";
  } else {
    std::cout << "status      " << result["status"].get<std::string>() << "\nvalidation  "
              << (validation.success ? "success" : "failure") << " (MuJoCo: position error "
              << validation.error.position_m << " m, orientation error "
              << validation.error.orientation_deg << " deg)\n";
    if (!args.out.empty()) std::cout << "wrote       " << args.out << "/result.json\n";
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
  command->add_option("--seed", args->seed, "Override the task's seed");
  command->add_option("--model", args->model,
                      "Local model: motion_set | exact_taylor | smoothed_taylor | randomized "
                      "(default: planner.model)");
  command->add_option("--plant", args->plant, "MPC plant: mujoco | cqdc (default: planner.plant)");
  command
      ->add_option("--settle", args->settle_time_s,
                   "MuJoCo validation: hold the last command this long before measuring [s]")
      ->capture_default_str();
  command->add_option("--out", args->out, "Write DIR/result.json");
  command->add_flag("--json", args->json, "Print the result as one JSON object");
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
  bench->add_option("--goals-dir", bench_args->goals_dir, "Directory of goal-set files")
      ->capture_default_str();
  bench->add_flag("--json", bench_args->json, "Print one JSON row per model");
  bench->callback([bench_args, exit_code]() {
    *exit_code = RunCommand([&]() { return RunMpcBench(*bench_args); });
  });
}

}  // namespace contactplan::cli
