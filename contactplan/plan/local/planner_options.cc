#include "contactplan/plan/local/planner_options.h"

#include <algorithm>
#include <set>
#include <string>
#include <type_traits>

#include "contactplan/io/error.h"

namespace contactplan::plan {
namespace {

// The subproblem's Newton directions are refined to a relative KKT residual of this fraction of
// `solver_tolerance` (or to the solver's own refinement_reltol where that is looser). A direction
// error far below the tolerance leaves the iterates' progress as it is, while each refinement pass
// costs a sparse solve and a residual: on the Allegro tasks (tolerance 1e-5) refining to 1e-8
// rather than the solver's 1e-13 made the median MPC step 10–26% shorter on the same goals, with
// the same interior-point iterations, reaching 66 of 120 tilted goals against 67
// (docs/architecture.md).
constexpr double kRefinementPerTolerance = 1e-3;

class Reader {
 public:
  explicit Reader(const model::TaskSpec& task) : task_(task), node_(task.planner) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& expected) const {
    throw task_.FieldError("planner." + key, expected);
  }

  template <typename T>
  void Read(const std::string& key, T* value) {
    seen_.insert(key);
    const YAML::Node node = node_[key];
    if (!node) return;
    try {
      *value = node.as<T>();
    } catch (const YAML::Exception&) {
      Fail(key, std::is_same<T, std::string>::value ? "a string"
                : std::is_same<T, bool>::value      ? "true or false"
                : std::is_integral<T>::value        ? "an integer"
                                                    : "a number");
    }
  }

  void CheckKnown() const {
    if (!node_.IsDefined() || node_.IsNull()) return;
    if (!node_.IsMap()) throw task_.FieldError("planner", "a mapping of planner options");
    std::set<std::string> given;
    for (const auto& entry : node_) {
      if (!entry.first.IsScalar()) throw task_.FieldError("planner", "option names as keys");
      const std::string key = entry.first.Scalar();
      if (seen_.count(key) == 0) Fail(key, "a known planner option");
      if (!given.insert(key).second) Fail(key, "given once, not repeated");
    }
  }

 private:
  const model::TaskSpec& task_;
  YAML::Node node_;
  std::set<std::string> seen_;
};

}  // namespace

PlannerOptions ParsePlannerOptions(const model::TaskSpec& task) {
  Reader reader(task);
  TrajoptOptions t;
  std::string model_name = ToString(t.model);
  reader.Read("model", &model_name);
  reader.Read("horizon", &t.horizon);
  reader.Read("iterations", &t.max_iterations);
  int iterations_per_step = 3;
  reader.Read("iterations_per_step", &iterations_per_step);
  int accepted_per_step = 0;
  reader.Read("accepted_per_step", &accepted_per_step);
  reader.Read("time_limit_s", &t.time_limit_s);
  reader.Read("trust_radius", &t.trust_radius);
  reader.Read("min_trust_radius", &t.min_trust_radius);
  reader.Read("max_trust_radius", &t.max_trust_radius);
  reader.Read("accept_ratio", &t.accept_ratio);
  reader.Read("cost_tolerance", &t.cost_tolerance);
  reader.Read("running_weight", &t.running_weight);
  reader.Read("input_weight", &t.input_weight);
  reader.Read("proximal_weight", &t.proximal_weight);
  reader.Read("max_command_offset", &t.max_command_offset);
  reader.Read("kappa_start", &t.kappa_start);
  reader.Read("kappa_end", &t.kappa_end);
  reader.Read("kappa_iterations", &t.kappa_iterations);
  double solver_tolerance = t.solver.tol_feas;
  reader.Read("solver_tolerance", &solver_tolerance);
  reader.Read("warm_start", &t.warm_start);
  MpcOptions m;
  reader.Read("steps", &m.max_steps);
  reader.Read("mpc_time_limit_s", &m.time_limit_s);
  reader.Read("goal_hold_steps", &m.goal_hold_steps);
  reader.Read("stop_tolerance_scale", &m.stop_tolerance_scale);
  std::string plant_name = ToString(m.plant);
  reader.Read("plant", &plant_name);
  reader.CheckKnown();
  if (!(solver_tolerance > 0) || !(solver_tolerance < 1)) {
    reader.Fail("solver_tolerance", "a tolerance in (0, 1)");
  }
  t.solver.tol_gap_abs = t.solver.tol_gap_rel = t.solver.tol_feas = solver_tolerance;
  t.solver.refinement_reltol =
      std::max(t.solver.refinement_reltol, kRefinementPerTolerance * solver_tolerance);
  if (iterations_per_step < 1) reader.Fail("iterations_per_step", "an integer >= 1");
  t.randomized.samples = task.sim.randomized_samples;
  t.randomized.sigma = task.sim.randomized_sigma;
  t.randomized.seed = static_cast<uint64_t>(task.seed);
  PlannerOptions options;
  try {
    t.model = ParseLocalModelKind(model_name, "planner.model");
    m.plant = ParsePlantKind(plant_name, "planner.plant");
    options.trajopt = t;
    options.mpc = m;
    options.mpc.trajopt = t;
    options.mpc.trajopt.max_iterations = iterations_per_step;
    options.mpc.trajopt.max_accepted_iterations = accepted_per_step;
    CheckTrajoptOptions(options.trajopt);
    CheckMpcOptions(options.mpc);
  } catch (const io::InputError& e) {
    throw task.FieldError(e.field(), e.expected());
  }
  return options;
}

}  // namespace contactplan::plan
