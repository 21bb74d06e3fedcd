// Local planning (contactplan/plan/local/local_plan.h) for Python: `plan(task, planner='mpc', ...)`
// runs the task's planner from its start and validates the inputs in MuJoCo, with the GIL
// released while C++ runs.
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "contactplan/io/error.h"
#include "contactplan/plan/local/local_plan.h"
#include "contactplan/plan/local/planner_options.h"
#include "contactplan/sim/mujoco_plant.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"

namespace py = pybind11;

namespace contactplan::python {
namespace {

struct Iteration {
  int step = 0;
  double cost = 0.0, predicted_cost = 0.0, candidate_cost = 0.0, ratio = 0.0;
  double trust_radius = 0.0, kappa = 0.0;
  bool accepted = false;
  std::string solver_status;
  int solver_iterations = 0;
};

struct Validation {
  bool success = false;
  std::string plant_status;
  double position_error_m = 0.0, orientation_error_deg = 0.0;
  double position_tolerance_m = 0.0, orientation_tolerance_deg = 0.0;
  double settle_time_s = 0.0;
  py::object q;
};

struct PlanResult {
  std::string planner, model, status;
  py::object u, q, q_predicted, object_target;
  double position_error_m = 0.0, orientation_error_deg = 0.0;  // The planner's final state.
  std::vector<Iteration> iterations;
  Validation validation;
  double planning_time_s = 0.0;
};

PlanResult ToPython(const model::Model& model, const plan::LocalPlan& plan,
                    const plan::PlannerOptions& options) {
  PlanResult out;
  out.planner = plan::ToString(plan.planner);
  out.model = plan::ToString(options.trajopt.model);
  out.status = plan.status;
  out.u = StackRows(plan.u, model.nq_r());
  out.q = StackRows(plan.q, model.nq());
  out.q_predicted = StackRows(plan.q_predicted, model.nq());
  out.object_target = ToVectorArray(plan.goal.target());
  if (!plan.q.empty()) {
    const plan::PoseError error = plan.goal.Error(plan.q.back());
    out.position_error_m = error.position_m;
    out.orientation_error_deg = error.orientation_deg;
  }
  for (const auto& [step, it] : plan.Iterations()) {
    Iteration i;
    i.step = step;
    i.cost = it->cost;
    i.predicted_cost = it->predicted_cost;
    i.candidate_cost = it->candidate_cost;
    i.ratio = it->ratio;
    i.trust_radius = it->trust_radius;
    i.kappa = it->kappa;
    i.accepted = it->accepted;
    i.solver_status = it->solver_status;
    i.solver_iterations = it->solver_iterations;
    out.iterations.push_back(std::move(i));
  }
  const plan::Validation& v = plan.validation;
  out.validation.success = v.success;
  out.validation.plant_status = sim::ToString(v.plant_status);
  out.validation.position_error_m = v.error.position_m;
  out.validation.orientation_error_deg = v.error.orientation_deg;
  out.validation.position_tolerance_m = plan.goal.position_tolerance_m();
  out.validation.orientation_tolerance_deg = plan.goal.orientation_tolerance_deg();
  out.validation.settle_time_s = v.settle_time_s;
  out.validation.q = StackRows(v.q, model.nq());
  out.planning_time_s = plan.planning_time_s;
  return out;
}

}  // namespace

void BindPlan(py::module_& m) {
  py::class_<Iteration>(m, "PlanIteration", "One trust-region iteration (read-only).")
      .def_readonly("step", &Iteration::step, "MPC step (0 for trajopt).")
      .def_readonly("cost", &Iteration::cost, "J at the start of the iteration.")
      .def_readonly("predicted_cost", &Iteration::predicted_cost, "J_lin of the subproblem.")
      .def_readonly("candidate_cost", &Iteration::candidate_cost, "J of the candidate (NaN: none).")
      .def_readonly("ratio", &Iteration::ratio, "Actual over predicted decrease.")
      .def_readonly("trust_radius", &Iteration::trust_radius, "ε used.")
      .def_readonly("kappa", &Iteration::kappa, "κ of the smoothed local models.")
      .def_readonly("accepted", &Iteration::accepted, "True when the candidate was taken.")
      .def_readonly("solver_status", &Iteration::solver_status, "The conic subproblem's status.")
      .def_readonly("solver_iterations", &Iteration::solver_iterations,
                    "Interior-point iterations of the subproblem.");

  py::class_<Validation>(m, "PlanValidation", "The plan executed in MuJoCo (read-only).")
      .def_readonly("success", &Validation::success,
                    "Plant ok and the settled object within both tolerances.")
      .def_readonly("plant_status", &Validation::plant_status, "'ok', 'diverged' or 'time_limit'.")
      .def_readonly("position_error_m", &Validation::position_error_m,
                    "Settled object position error [m].")
      .def_readonly("orientation_error_deg", &Validation::orientation_error_deg,
                    "Settled object orientation error [deg].")
      .def_readonly("position_tolerance_m", &Validation::position_tolerance_m,
                    "The task's position tolerance [m].")
      .def_readonly("orientation_tolerance_deg", &Validation::orientation_tolerance_deg,
                    "The task's orientation tolerance [deg].")
      .def_readonly("settle_time_s", &Validation::settle_time_s,
                    "How long the last command was held [s].")
      .def_readonly("q", &Validation::q,
                    "MuJoCo q at t = k h, k = 0 … K, then settled: (K + 2, nq).");

  py::class_<PlanResult>(m, "PlanResult", "A local plan and its MuJoCo validation (read-only).")
      .def_readonly("planner", &PlanResult::planner, "'mpc' or 'trajopt'.")
      .def_readonly("model", &PlanResult::model, "The local model kind.")
      .def_readonly("status", &PlanResult::status, "The planner's status (docs/result-format.md).")
      .def_readonly("u", &PlanResult::u, "Inputs (K, nq_r).")
      .def_readonly("q", &PlanResult::q,
                    "trajopt: its CQDC rollout; MPC: the plant's observations (K + 1, nq).")
      .def_readonly("q_predicted", &PlanResult::q_predicted,
                    "trajopt: the rollout; MPC: q_0 and each step's one-step prediction.")
      .def_readonly("object_target", &PlanResult::object_target, "Goal in object coordinates.")
      .def_readonly("position_error_m", &PlanResult::position_error_m,
                    "Final position error of the planner's own last state.")
      .def_readonly("orientation_error_deg", &PlanResult::orientation_error_deg,
                    "Final orientation error of the planner's own last state [deg].")
      .def_readonly("iterations", &PlanResult::iterations, "Every trust-region iteration.")
      .def_readonly("validation", &PlanResult::validation, "The MuJoCo verdict.")
      .def_readonly("planning_time_s", &PlanResult::planning_time_s, "Wall time of planning [s].");

  m.def(
      "plan",
      [](const py::object& task, const std::string& planner, const py::object& local_model,
         const py::object& plant, double settle_time) {
        std::shared_ptr<const model::Model> shared = ModelOf(task, "task");
        plan::LocalPlanOptions options;
        options.planner = plan::ParsePlannerKind(planner, "planner");
        options.planner_options = plan::ParsePlannerOptions(shared->task());
        if (!local_model.is_none()) {
          const plan::LocalModelKind kind = plan::ParseLocalModelKind(
              CastValue<std::string>(local_model, "model", "expected a local model name or None"),
              "model");
          options.planner_options.trajopt.model = kind;
          options.planner_options.mpc.trajopt.model = kind;
        }
        if (!plant.is_none()) {
          options.planner_options.mpc.plant = plan::ParsePlantKind(
              CastValue<std::string>(plant, "plant", "expected a plant name or None"), "plant");
        }
        options.settle_time_s = settle_time;
        std::unique_ptr<plan::LocalPlan> result;
        {
          py::gil_scoped_release release;
          result = std::make_unique<plan::LocalPlan>(plan::PlanLocally(shared, options));
        }
        return ToPython(*shared, *result, options.planner_options);
      },
      py::arg("task"), py::arg("planner") = "mpc", py::arg("model") = py::none(),
      py::arg("plant") = py::none(), py::arg("settle_time") = 0.5,
      "plan(task, planner='mpc', model=None, plant=None, settle_time=0.5) -> PlanResult\n\n"
      "Plans from the task's start with its planner section (docs/task-format.md):\n"
      "planner 'mpc' or 'trajopt'; model overrides planner.model ('motion_set',\n"
      "'exact_taylor', 'smoothed_taylor', 'randomized'), plant planner.plant ('mujoco',\n"
      "'cqdc'). The inputs are then executed in MuJoCo and held settle_time seconds\n"
      "(at most 60, as `contactplan plan --settle`);\n"
      "result.validation.success is the verdict (`contactplan plan`'s exit code).");
}

}  // namespace contactplan::python
