#include "apps/cmd_sim.h"

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/bench_sim.h"
#include "apps/cli_common.h"
#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"
#include "contactplan/io/json_eigen.h"
#include "contactplan/sim/cqdc.h"

namespace contactplan::cli {
namespace {

struct SimArgs {
  TaskArgs task;
  int steps = 10;
  std::string inputs_csv;
  std::string q0;
  std::string u;
  bool derivatives = false;
  bool json = false;
  std::string out;
};

std::string GeomName(const mjModel* m, int geom) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, geom);
  return name ? name : "geom#" + std::to_string(geom);
}

nlohmann::json StepJson(int k, const Eigen::VectorXd& q, const sim::CqdcSimulator& simulator,
                        const sim::StepResult& step) {
  const mjModel* m = simulator.model().mj();
  nlohmann::json j;
  j["step"] = k;
  j["q"] = io::ToJson(q);
  j["u"] = io::ToJson(step.u);
  j["q_next"] = io::ToJson(step.q_next);
  j["lambda"] = io::ToJson(step.lambda);
  j["status"] = sim::ToString(step.status);
  j["solver_status"] = step.solver_status;
  j["iterations"] = step.iterations;
  nlohmann::json contacts = nlohmann::json::array();
  for (const contact::Contact& c : simulator.contacts()) {
    contacts.push_back({{"geom_a", GeomName(m, c.geom_a)},
                        {"geom_b", GeomName(m, c.geom_b)},
                        {"phi", c.phi},
                        {"mu", c.mu},
                        {"p_WA", io::ToJson(c.p_WA)},
                        {"p_WB", io::ToJson(c.p_WB)},
                        {"n_W", io::ToJson(c.n_W)}});
  }
  j["contacts"] = std::move(contacts);
  if (step.has_derivatives) {
    j["A"] = io::MatrixToJson(step.A);
    j["B"] = io::MatrixToJson(step.B);
    j["dlambda_du"] = io::MatrixToJson(step.dlambda_du);
  }
  return j;
}

// The most steps one `contactplan sim` runs (with --u or hold-still inputs).
constexpr int kMaxSimSteps = 1000000;

int RunSim(const SimArgs& args) {
  if (!args.out.empty() && std::filesystem::is_directory(args.out)) {
    throw io::InputError("", "--out", "a file path, not the directory '" + args.out + "'");
  }
  const auto model = LoadTaskModel(args.task);
  const int nr = model->nq_r();
  Eigen::VectorXd q =
      args.q0.empty() ? model->q_start() : ParseVector(args.q0, "--q0", model->nq());
  model->CheckConfiguration(q, "--q0");
  model->NormalizeQuaternions(q);
  std::vector<Eigen::VectorXd> inputs;
  if (!args.inputs_csv.empty()) {
    if (!args.u.empty()) throw io::InputError("", "--u", "give either --u or --inputs, not both");
    inputs = ReadInputsCsv(args.inputs_csv, nr);
  } else {
    if (args.steps < 1 || args.steps > kMaxSimSteps) {
      throw io::InputError("", "--steps",
                           "expected an integer in [1, " + std::to_string(kMaxSimSteps) + "]");
    }
    const Eigen::VectorXd u =
        args.u.empty() ? Eigen::VectorXd(q.tail(nr)) : ParseVector(args.u, "--u", nr);
    inputs.assign(static_cast<size_t>(args.steps), u);
  }

  sim::CqdcSimulator simulator(model, sim::CqdcOptions::FromTask(model->task()));
  nlohmann::json steps = nlohmann::json::array();  // Kept for --out only.
  size_t executed = 0;
  bool ok = true;
  for (size_t k = 0; k < inputs.size(); ++k) {
    const sim::StepResult& step = simulator.Step(q, inputs[k], args.derivatives);
    ++executed;
    if (args.json || !args.out.empty()) {
      nlohmann::json j = StepJson(static_cast<int>(k), q, simulator, step);
      if (args.json) std::cout << j.dump() << "\n";
      if (!args.out.empty()) steps.push_back(std::move(j));
    }
    if (step.status != sim::StepStatus::kSolved) {
      std::cerr << "contactplan: step " << k << " did not solve: " << sim::ToString(step.status)
                << " (" << step.solver_status << ")\n";
      ok = false;
      break;
    }
    q = step.q_next;
  }
  if (!args.json) {
    std::cout << "steps     " << executed << " of " << inputs.size() << " (h "
              << model->task().sim.h << " s)\nq_final   " << io::ToJson(q) << "\n";
  }
  if (!args.out.empty()) {
    nlohmann::json traj;
    traj["format"] = "contactplan.traj";
    traj["version"] = 1;
    traj["task"] = model->task().name;
    traj["task_file"] = model->task().file;
    traj["model_file"] = model->task().model_file;
    traj["h"] = model->task().sim.h;
    traj["mode"] = model->task().sim.mode == model::StepMode::kSmoothed ? "smoothed" : "exact";
    nlohmann::json names = nlohmann::json::array();
    for (int i = 0; i < model->nq(); ++i) names.push_back(model->CoordinateName(i));
    traj["coordinates"] = std::move(names);
    traj["success"] = ok;
    traj["steps"] = std::move(steps);
    io::WriteFileAtomically(args.out, traj.dump(1) + "\n");
    if (!args.json) std::cout << "wrote     " << args.out << "\n";
  }
  return ok ? kExitSuccess : kExitFailure;
}

}  // namespace

void RegisterSimCommand(CLI::App* app, int* exit_code) {
  auto* command = app->add_subcommand("sim", "Roll out the quasi-dynamic contact step (CQDC)");
  auto args = std::make_shared<SimArgs>();
  AddTaskOptions(command, &args->task);
  command
      ->add_option(
          "--steps", args->steps,
          "Number of steps (with --u or hold-still inputs), 1 to " + std::to_string(kMaxSimSteps))
      ->capture_default_str();
  command->add_option("--inputs", args->inputs_csv, "CSV of commands u, one row per step");
  command->add_option("--q0", args->q0, "Start configuration q = (q_o, q_r) (default: the task's)");
  command->add_option("--u", args->u, "Constant command u for every step (default: hold still)");
  command->add_flag("--derivatives", args->derivatives, "Also compute A, B and dlambda/du");
  command->add_flag("--json", args->json, "Print one JSON object per step");
  command->add_option("--out", args->out, "Write the trajectory (JSON) to this file");
  command->callback(
      [args, exit_code]() { *exit_code = RunCommand([&]() { return RunSim(*args); }); });

  auto bench_args = std::make_shared<SimBenchOptions>();
  bench_args->tasks_dir = std::string(CONTACTPLAN_SOURCE_DIR) + "/tasks";
  CLI::App* bench = BenchCommand(app)->add_subcommand(
      "sim",
      "CQDC step (smoothed, with derivatives, exact) beside MuJoCo mj_step and mjd_transitionFD");
  bench->add_flag("--json", bench_args->json, "Print one JSON object");
  bench->add_option("--tasks", bench_args->tasks_dir, "Directory of task files")
      ->capture_default_str();
  bench->add_option("--scene", bench_args->scenes, "Task name (repeatable; default: every task)");
  bench->add_option("--seconds", bench_args->seconds_per_case, "Timing budget per case")
      ->capture_default_str();
  bench->add_option("--set", bench_args->overrides,
                    "Task override key.path=value for every scene (repeatable)");
  bench->callback([bench_args, exit_code]() {
    *exit_code = RunCommand([&]() { return RunSimBench(*bench_args); });
  });
}

}  // namespace contactplan::cli
