#include "apps/bench_mpc.h"

#include <unistd.h>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "apps/cli_common.h"
#include "contactplan/io/atomic_file.h"
#include "contactplan/io/clock.h"
#include "contactplan/io/error.h"
#include "contactplan/plan/local/goal_set.h"
#include "contactplan/plan/local/local_plan.h"
#include "contactplan/plan/local/planner_options.h"

namespace contactplan::cli {
namespace {

constexpr double kSettleTime = 0.5;

// Throws io::InputError(--runs-out) unless `path` can take a file: not a directory, and its parent
// directory (created when missing) writable and searchable, as the temporary file and the rename
// of io::WriteFileAtomically need, so that a long benchmark does not fail at its end.
void CheckRunsOut(const std::string& path) {
  const std::filesystem::path file(path);
  const std::filesystem::path parent =
      file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
  const auto fail = [&path]() {
    throw io::InputError(path, "--runs-out", "a file path in a writable directory");
  };
  std::error_code error;  // A failure shows in the checks below.
  if (file.filename().empty() || std::filesystem::is_directory(file, error)) fail();
  std::filesystem::create_directories(parent, error);
  if (!std::filesystem::is_directory(parent, error) || ::access(parent.c_str(), W_OK | X_OK) != 0) {
    fail();
  }
}

}  // namespace

int RunMpcBench(const MpcBenchOptions& options) {
  if (options.goals < 1) throw io::InputError("", "--goals", "an integer >= 1");
  if (options.seed < 0) throw io::InputError("", "--seed", "an integer >= 0");
  const std::string set_path = std::filesystem::exists(options.task)
                                   ? options.task
                                   : options.goals_dir + "/" + options.task + ".yaml";
  const plan::GoalSet set = plan::ParseGoalSet(set_path);
  const plan::PlantKind plant = plan::ParsePlantKind(options.plant, "--plant");
  std::vector<plan::LocalModelKind> kinds;
  for (const std::string& name : options.models) {
    kinds.push_back(plan::ParseLocalModelKind(name, "--model"));
  }
  if (kinds.empty()) {
    kinds = {plan::LocalModelKind::kMotionSet, plan::LocalModelKind::kExactTaylor,
             plan::LocalModelKind::kSmoothedTaylor, plan::LocalModelKind::kRandomized};
  }
  // The goal set's task overrides, then the user's.
  std::vector<std::string> task_overrides = set.task_overrides;
  task_overrides.insert(task_overrides.end(), options.overrides.begin(), options.overrides.end());
  const auto base = model::Model::Load(model::ParseTaskFile(set.task_file, task_overrides));
  std::vector<std::vector<std::string>> goals;
  for (int i = 0; i < options.goals; ++i) {
    goals.push_back(plan::GoalOverrides(set, *base, static_cast<uint64_t>(options.seed), i));
  }
  if (!options.runs_out.empty()) CheckRunsOut(options.runs_out);  // After every other check.

  nlohmann::json runs = nlohmann::json::array();
  for (plan::LocalModelKind kind : kinds) {
    std::vector<double> position, orientation, step_ms;
    int successes = 0, plant_successes = 0;
    const io::Clock::time_point start = io::Clock::now();
    for (int i = 0; i < options.goals; ++i) {
      std::vector<std::string> overrides = task_overrides;
      overrides.insert(overrides.end(), goals[static_cast<size_t>(i)].begin(),
                       goals[static_cast<size_t>(i)].end());
      overrides.push_back(std::string("planner.model=") + plan::ToString(kind));
      overrides.push_back(std::string("planner.plant=") + plan::ToString(plant));
      const auto model = model::Model::Load(model::ParseTaskFile(set.task_file, overrides));
      plan::LocalPlanOptions plan_options;
      plan_options.planner = plan::PlannerKind::kMpc;
      plan_options.planner_options = plan::ParsePlannerOptions(model->task());
      plan_options.planner_options.mpc.trajopt.randomized.threads = 1;  // One core per step.
      plan_options.settle_time_s = kSettleTime;
      const plan::LocalPlan result = plan::PlanLocally(model, plan_options);
      std::vector<double> run_step_ms;
      for (const plan::MpcStep& step : result.mpc->steps) {
        run_step_ms.push_back(1e3 * step.planning_time_s);
      }
      step_ms.insert(step_ms.end(), run_step_ms.begin(), run_step_ms.end());
      const plan::Validation& validation = result.validation;
      const plan::PoseError start_error = result.goal.Error(model->q_start());
      runs.push_back({{"model", plan::ToString(kind)},
                      {"goal", i},
                      {"goal_overrides", goals[static_cast<size_t>(i)]},
                      {"start_position_error_m", start_error.position_m},
                      {"start_orientation_error_deg", start_error.orientation_deg},
                      {"success", validation.success},
                      {"position_error_m", validation.error.position_m},
                      {"orientation_error_deg", validation.error.orientation_deg},
                      {"mpc_status", plan::ToString(result.mpc->status)},
                      {"mpc_steps", result.mpc->steps.size()},
                      {"median_step_ms", run_step_ms.empty() ? 0.0 : Quantile(run_step_ms, 0.5)}});
      successes += validation.success ? 1 : 0;
      const bool reached = result.mpc->status == plan::MpcStatus::kGoalReached;
      plant_successes += reached ? 1 : 0;
      position.push_back(validation.error.position_m);
      orientation.push_back(validation.error.orientation_deg);
      const double elapsed = io::SecondsSince(start);
      std::cerr << "bench mpc " << plan::ToString(kind) << ": goal " << i + 1 << "/"
                << options.goals << " " << (validation.success ? "success" : "failure") << " ("
                << validation.error.position_m << " m, " << validation.error.orientation_deg
                << " deg; " << plan::ToString(plant)
                << " plant: " << plan::ToString(result.mpc->status) << " after "
                << result.mpc->steps.size() << " steps)  elapsed " << elapsed
                << " s\n  repeat: contactplan plan '" << set.task_file
                << "' --planner mpc --settle " << kSettleTime;
      // In the order this run applied them: the goal set's, the user's --set, the goal's, the
      // model and the plant.
      for (const std::string& o : overrides) std::cerr << " --set '" << o << "'";
      std::cerr << "\n";
    }
    const nlohmann::json row = {
        {"task", base->task().name},
        {"goal_set", std::filesystem::path(set_path).stem().string()},
        {"model", plan::ToString(kind)},
        {"goals", options.goals},
        {"seed", options.seed},
        {"plant", plan::ToString(plant)},
        {"success_rate", static_cast<double>(successes) / options.goals},
        {"plant_success_rate", static_cast<double>(plant_successes) / options.goals},
        {"median_position_error_m", Quantile(position, 0.5)},
        {"p90_position_error_m", Quantile(position, 0.9)},
        {"median_orientation_error_deg", Quantile(orientation, 0.5)},
        {"p90_orientation_error_deg", Quantile(orientation, 0.9)},
        {"median_step_ms", Quantile(step_ms, 0.5)}};
    if (options.json) {
      std::cout << row.dump() << std::endl;
    } else {
      std::cout << std::left << std::setw(16) << row["model"].get<std::string>() << " success "
                << row["success_rate"].get<double>() << " (on the " << plan::ToString(plant)
                << " plant " << row["plant_success_rate"].get<double>() << ")  position median/p90 "
                << row["median_position_error_m"].get<double>() << " / "
                << row["p90_position_error_m"].get<double>() << " m  orientation median/p90 "
                << row["median_orientation_error_deg"].get<double>() << " / "
                << row["p90_orientation_error_deg"].get<double>() << " deg  step "
                << row["median_step_ms"].get<double>() << " ms" << std::endl;
    }
  }
  if (!options.runs_out.empty()) {
    const nlohmann::json file = {{"task", base->task().name},
                                 {"goal_set", std::filesystem::path(set_path).stem().string()},
                                 {"goals", options.goals},
                                 {"seed", options.seed},
                                 {"plant", plan::ToString(plant)},
                                 {"settle_time_s", kSettleTime},
                                 {"overrides", options.overrides},
                                 {"runs", runs}};
    io::WriteFileAtomically(options.runs_out, file.dump(1) + "\n");
  }
  return kExitSuccess;
}

}  // namespace contactplan::cli
