// The CQDC simulator, rollouts, randomized smoothing and MuJoCo execution (contactplan/sim/) for
// Python. Every long call converts its inputs with the GIL held, then releases the GIL while C++
// runs; a Simulator serializes its own calls with a mutex (taken only after the GIL is released,
// so a thread waiting for it never holds the GIL).
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "contactplan/contact/contact_set.h"
#include "contactplan/io/error.h"
#include "contactplan/sim/cqdc.h"
#include "contactplan/sim/mujoco_plant.h"
#include "contactplan/sim/randomized.h"
#include "contactplan/sim/rollout.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"

namespace py = pybind11;

namespace contactplan::python {
namespace {

// Python's `Simulator`: one CqdcSimulator (and, once used, one RandomizedSmoother) per object.
class Simulator {
 public:
  Simulator(std::shared_ptr<const model::Model> model, const sim::CqdcOptions& options)
      : simulator_(std::move(model), options) {}

  sim::CqdcSimulator& simulator() { return simulator_; }
  std::mutex& mutex() { return mutex_; }
  // Created on first use; call with mutex() held.
  sim::RandomizedSmoother& smoother() {
    if (!smoother_) {
      smoother_ =
          std::make_unique<sim::RandomizedSmoother>(simulator_.model_ptr(), simulator_.options());
    }
    return *smoother_;
  }

 private:
  std::mutex mutex_;
  sim::CqdcSimulator simulator_;
  std::unique_ptr<sim::RandomizedSmoother> smoother_;
};

struct Contact {
  std::string geom_a, geom_b, body_a, body_b, category;
  int geom_a_id = -1, geom_b_id = -1, body_a_id = -1, body_b_id = -1;
  int object_a = -1, object_b = -1;
  double phi = 0.0, mu = 0.0;
  py::object p_WA, p_WB, n_W, t1_W, t2_W, J_c;
  bool in_plane = false;
  int lambda_index = -1;
};

struct StepResult {
  std::string status, solver_status;
  int iterations = 0, tangent_dim = 2;
  py::object u, v, q_next, lambda;
  py::list contacts;
  bool has_derivatives = false;
  py::object A = py::none(), B = py::none(), dlambda_du = py::none();
};

struct RolloutResult {
  py::object q, u;
  py::list lambda;
  std::string status;
  int failed_step = -1;
  int steps = 0;
};

struct RandomizedResult {
  py::object q_next, B, lambda, dlambda_du;
  int used_samples = 0, failed_samples = 0;
};

struct PlantResult {
  std::string status;
  py::object q;
  int mujoco_steps = 0;
  double wall_time_s = 0.0;
};

std::string Name(const mjModel* m, mjtObj type, int id) {
  const char* name = id >= 0 ? mj_id2name(m, type, id) : nullptr;
  return name ? name : "";
}

// Copies the simulator's last step (reused buffers) into Python objects; needs the GIL.
StepResult ToPython(const sim::CqdcSimulator& simulator, const sim::StepResult& step) {
  StepResult out;
  out.status = sim::ToString(step.status);
  out.solver_status = step.solver_status;
  out.iterations = step.iterations;
  out.tangent_dim = step.tangent_dim;
  out.u = ToVectorArray(step.u);
  out.v = ToVectorArray(step.v);
  out.q_next = ToVectorArray(step.q_next);
  out.lambda = ToVectorArray(step.lambda);
  out.has_derivatives = step.has_derivatives;
  if (step.has_derivatives) {
    out.A = ToMatrixArray(step.A);
    out.B = ToMatrixArray(step.B);
    out.dlambda_du = ToMatrixArray(step.dlambda_du);
  }
  const mjModel* m = simulator.model().mj();
  const contact::ContactSet& contacts = simulator.contacts();
  // The step's λ blocks follow the contacts it models (sim/cqdc.h), a subset of the candidates.
  const int rows = 1 + step.tangent_dim;
  std::vector<int> lambda_index(static_cast<size_t>(contacts.size()), -1);
  const std::vector<int>& used = simulator.used_contacts();
  for (size_t k = 0; k < used.size(); ++k) {
    lambda_index[static_cast<size_t>(used[k])] = rows * static_cast<int>(k);
  }
  for (int i = 0; i < contacts.size(); ++i) {
    const contact::Contact& c = contacts[i];
    Contact p;
    p.geom_a_id = c.geom_a;
    p.geom_b_id = c.geom_b;
    p.geom_a = Name(m, mjOBJ_GEOM, c.geom_a);
    p.geom_b = Name(m, mjOBJ_GEOM, c.geom_b);
    p.body_a_id = c.body_a;
    p.body_b_id = c.body_b;
    p.body_a = Name(m, mjOBJ_BODY, c.body_a);
    p.body_b = Name(m, mjOBJ_BODY, c.body_b);
    p.object_a = c.object_a;
    p.object_b = c.object_b;
    p.category = contact::PairCategoryName(c.category);
    p.phi = c.phi;
    p.mu = c.mu;
    p.p_WA = ToVectorArray(c.p_WA);
    p.p_WB = ToVectorArray(c.p_WB);
    p.n_W = ToVectorArray(c.n_W);
    p.t1_W = ToVectorArray(c.t1_W);
    p.t2_W = ToVectorArray(c.t2_W);
    p.in_plane = c.in_plane;
    p.J_c = contacts.has_jacobian() ? py::object(ToMatrixArray(c.J_c)) : py::none();
    p.lambda_index = lambda_index[static_cast<size_t>(i)];
    out.contacts.append(py::cast(std::move(p)));
  }
  return out;
}

StepResult Step(Simulator& s, const py::object& q_in, const py::object& u_in,
                bool with_derivatives) {
  const Eigen::VectorXd q = ToVector(q_in, "q");
  const Eigen::VectorXd u = ToVector(u_in, "u");
  StepResult out;
  {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(s.mutex());
    const sim::StepResult& step = s.simulator().Step(q, u, with_derivatives);
    py::gil_scoped_acquire acquire;
    out = ToPython(s.simulator(), step);
  }
  return out;
}

RolloutResult ToPython(const model::Model& model, const sim::RolloutResult& r) {
  RolloutResult out;
  out.q = StackRows(r.q, model.nq());
  out.u = StackRows(r.u, model.nq_r());
  for (const Eigen::VectorXd& lambda : r.lambda) out.lambda.append(ToVectorArray(lambda));
  out.status = sim::ToString(r.status);
  out.failed_step = r.failed_step;
  out.steps = static_cast<int>(r.u.size());
  return out;
}

void CheckInputs(const model::Model& model, const std::vector<Eigen::VectorXd>& inputs,
                 const std::string& field) {
  for (size_t k = 0; k < inputs.size(); ++k) {
    model.CheckCommand(inputs[k], field + "[" + std::to_string(k) + "]");
  }
}

RolloutResult Rollout(Simulator& s, const py::object& q0_in, const py::object& inputs_in) {
  const model::Model& model = s.simulator().model();
  const Eigen::VectorXd q0 = ToVector(q0_in, "q0");
  model.CheckConfiguration(q0, "q0");
  const std::vector<Eigen::VectorXd> inputs = ToRows(inputs_in, "U", model.nq_r());
  CheckInputs(model, inputs, "U");
  sim::RolloutResult result;
  {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(s.mutex());
    result = sim::Rollout(&s.simulator(), q0, inputs);
  }
  return ToPython(model, result);
}

RandomizedResult Smooth(Simulator& s, const py::object& q_in, const py::object& u_in,
                        const py::object& samples, const py::object& sigma, uint64_t seed,
                        int threads, const std::string& estimator) {
  const model::TaskSpec& task = s.simulator().model().task();
  sim::RandomizedOptions options;
  options.samples = samples.is_none()
                        ? task.sim.randomized_samples
                        : CastValue<int>(samples, "samples", "expected an integer or None");
  options.sigma = sigma.is_none() ? task.sim.randomized_sigma
                                  : CastValue<double>(sigma, "sigma", "expected a number or None");
  options.seed = seed;
  if (threads < 0) throw io::InputError("", "threads", "expected an integer >= 0 (0: all cores)");
  options.threads = threads;
  options.estimator = ParseEstimator(estimator, "estimator");
  const Eigen::VectorXd q = ToVector(q_in, "q");
  const Eigen::VectorXd u = ToVector(u_in, "u");
  sim::RandomizedResult r;
  {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(s.mutex());
    r = s.smoother().Smooth(q, u, options);
  }
  RandomizedResult out;
  out.q_next = ToVectorArray(r.q_next);
  out.B = ToMatrixArray(r.B);
  out.lambda = ToVectorArray(r.lambda);
  out.dlambda_du = ToMatrixArray(r.dlambda_du);
  out.used_samples = r.used_samples;
  out.failed_samples = r.failed_samples;
  return out;
}

void CheckOptions(const sim::CqdcOptions& o) {
  if (!(o.barrier.kappa > 0.0) || !std::isfinite(o.barrier.kappa)) {
    throw io::InputError("", "options.kappa", "expected a finite number > 0");
  }
  if (!(o.mass_scale >= 0.0) || !std::isfinite(o.mass_scale)) {
    throw io::InputError("", "options.mass_scale", "expected a finite number >= 0");
  }
  if (!(o.dJ_dq_step > 0.0) || !std::isfinite(o.dJ_dq_step)) {
    throw io::InputError("", "options.dJ_dq_step", "expected a finite number > 0");
  }
}

// None: the task's sim section; a SimulatorOptions; or a dict of SimulatorOptions fields that
// change the task's.
sim::CqdcOptions ResolveOptions(const model::Model& model, const py::object& options) {
  if (options.is_none()) return sim::CqdcOptions::FromTask(model.task());
  if (py::isinstance<sim::CqdcOptions>(options)) return options.cast<sim::CqdcOptions>();
  if (!py::isinstance<py::dict>(options)) {
    throw io::InputError("", "options", "expected None, a SimulatorOptions or a dict");
  }
  py::object resolved = py::cast(sim::CqdcOptions::FromTask(model.task()));
  for (const auto& item : py::reinterpret_borrow<py::dict>(options)) {
    const std::string key = py::str(item.first);
    if (key.empty() || key[0] == '_' || !py::hasattr(resolved, key.c_str()) || key == "from_task") {
      throw io::InputError("", "options['" + key + "']",
                           "expected one of mode, cone, kappa, mass_scale, include_dJ_dq, "
                           "dJ_dq_step, warm_start");
    }
    try {
      resolved.attr(key.c_str()) = item.second;
    } catch (const py::error_already_set& e) {
      // A value of the wrong type (pybind11's TypeError) is bad input like a wrong value.
      if (!e.matches(PyExc_TypeError)) throw;
      const py::object current = resolved.attr(key.c_str());
      throw io::InputError(
          "", "options['" + key + "']",
          "expected a value of type " +
              std::string(py::str(py::type::handle_of(current).attr("__name__"))) + ", got " +
              std::string(py::str(py::type::handle_of(item.second).attr("__name__"))));
    }
  }
  return resolved.cast<sim::CqdcOptions>();
}

void BindOptions(py::module_& m) {
  py::class_<sim::CqdcOptions>(
      m, "SimulatorOptions",
      "Options of the CQDC step (contactplan/sim/cqdc.h). Defaults are the C++ defaults;\n"
      "SimulatorOptions.from_task(model) gives the task's sim section.")
      .def(py::init([](const std::string& mode, const std::string& cone, double kappa,
                       double mass_scale, bool include_dJ_dq, double dJ_dq_step, bool warm_start) {
             sim::CqdcOptions o;
             o.mode = ParseStepMode(mode, "mode");
             o.barrier.cone = o.exact.cone = ParseConeModel(cone, "cone");
             o.barrier.kappa = kappa;
             o.mass_scale = mass_scale;
             o.include_dJ_dq = include_dJ_dq;
             o.dJ_dq_step = dJ_dq_step;
             o.warm_start = warm_start;
             CheckOptions(o);
             return o;
           }),
           py::arg("mode") = "smoothed", py::arg("cone") = "icecream", py::arg("kappa") = 100.0,
           py::arg("mass_scale") = 1.0, py::arg("include_dJ_dq") = false,
           py::arg("dJ_dq_step") = 1e-6, py::arg("warm_start") = false,
           "SimulatorOptions(mode='smoothed', cone='icecream', kappa=100.0, mass_scale=1.0,\n"
           "                 include_dJ_dq=False, dJ_dq_step=1e-6, warm_start=False)\n\n"
           "Raises InputError (a ValueError) for an unknown mode or cone, kappa <= 0,\n"
           "mass_scale < 0 or dJ_dq_step <= 0.")
      .def_static(
          "from_task",
          [](const py::object& task_or_model) {
            return sim::CqdcOptions::FromTask(ModelOf(task_or_model, "task")->task());
          },
          py::arg("task"),
          "from_task(task) -> SimulatorOptions\n\n"
          "The options of a Task's (or Model's) sim section: mode, cone, kappa, mass_scale.")
      .def_property(
          "mode", [](const sim::CqdcOptions& o) { return ToString(o.mode); },
          [](sim::CqdcOptions& o, const std::string& v) { o.mode = ParseStepMode(v, "mode"); },
          "'smoothed' (log-barrier, weight kappa) or 'exact' (SOCP / pyramid QP).")
      .def_property(
          "cone", [](const sim::CqdcOptions& o) { return ToString(o.barrier.cone); },
          [](sim::CqdcOptions& o, const std::string& v) {
            o.barrier.cone = o.exact.cone = ParseConeModel(v, "cone");
          },
          "Friction-cone form: 'icecream' (second-order cone) or 'pyramid' (halfspaces).")
      .def_property(
          "kappa", [](const sim::CqdcOptions& o) { return o.barrier.kappa; },
          [](sim::CqdcOptions& o, double v) {
            sim::CqdcOptions changed = o;
            changed.barrier.kappa = v;
            CheckOptions(changed);
            o = changed;
          },
          "Barrier weight κ > 0 of the smoothed step; larger is closer to the exact step.")
      .def_property(
          "mass_scale", [](const sim::CqdcOptions& o) { return o.mass_scale; },
          [](sim::CqdcOptions& o, double v) {
            sim::CqdcOptions changed = o;
            changed.mass_scale = v;
            CheckOptions(changed);
            o = changed;
          },
          "Multiplier >= 0 of the quasi-dynamic ε rule; 0 freezes the objects.")
      .def_readwrite("include_dJ_dq", &sim::CqdcOptions::include_dJ_dq,
                     "Add the ∂J/∂q term to A (2 nv extra contact evaluations).")
      .def_property(
          "dJ_dq_step", [](const sim::CqdcOptions& o) { return o.dJ_dq_step; },
          [](sim::CqdcOptions& o, double v) {
            sim::CqdcOptions changed = o;
            changed.dJ_dq_step = v;
            CheckOptions(changed);
            o = changed;
          },
          "Central-difference step for ∂J/∂q.")
      .def_readwrite("warm_start", &sim::CqdcOptions::warm_start,
                     "Start from the previous step's solution: smoothed mode offers its v* to\n"
                     "Newton (used when it is the best start), exact mode starts the interior-\n"
                     "point solver from it while the contact count is unchanged. Fewer iterations\n"
                     "along a rollout; results then depend on the previous step within the\n"
                     "solver's tolerance. Off by default.")
      .def("__repr__", [](const sim::CqdcOptions& o) {
        return "SimulatorOptions(mode='" + std::string(ToString(o.mode)) + "', cone='" +
               ToString(o.barrier.cone) +
               "', kappa=" + std::string(py::repr(py::float_(o.barrier.kappa))) +
               ", mass_scale=" + std::string(py::repr(py::float_(o.mass_scale))) +
               ", include_dJ_dq=" + (o.include_dJ_dq ? "True" : "False") +
               ", warm_start=" + (o.warm_start ? "True" : "False") + ")";
      });
}

void BindResults(py::module_& m) {
  py::class_<Contact>(m, "Contact",
                      "A contact candidate between geoms A and B at the step's q (read-only).\n"
                      "n_W points from A to B; p_WB - p_WA = phi n_W; J_c v is the relative\n"
                      "velocity of the witness points (contactplan/contact/contact_set.h).")
      .def_readonly("geom_a", &Contact::geom_a, "Name of geom A ('' when unnamed).")
      .def_readonly("geom_b", &Contact::geom_b, "Name of geom B ('' when unnamed).")
      .def_readonly("geom_a_id", &Contact::geom_a_id, "MuJoCo geom id of A.")
      .def_readonly("geom_b_id", &Contact::geom_b_id, "MuJoCo geom id of B.")
      .def_readonly("body_a", &Contact::body_a, "Name of A's body.")
      .def_readonly("body_b", &Contact::body_b, "Name of B's body.")
      .def_readonly("body_a_id", &Contact::body_a_id, "MuJoCo body id of A.")
      .def_readonly("body_b_id", &Contact::body_b_id, "MuJoCo body id of B.")
      .def_readonly("object_a", &Contact::object_a,
                    "Index of A in Model.objects, -1 for robot or environment.")
      .def_readonly("object_b", &Contact::object_b,
                    "Index of B in Model.objects, -1 for robot or environment.")
      .def_readonly("category", &Contact::category,
                    "'object-environment', 'object-robot', 'object-object' or "
                    "'robot-environment'.")
      .def_readonly("phi", &Contact::phi, "Signed distance φ [m] (< 0: penetration).")
      .def_readonly("mu", &Contact::mu, "Friction coefficient μ of the pair.")
      .def_readonly("p_WA", &Contact::p_WA, "Witness point on A, shape (3,).")
      .def_readonly("p_WB", &Contact::p_WB, "Witness point on B, shape (3,).")
      .def_readonly("n_W", &Contact::n_W, "Unit normal from A to B, shape (3,).")
      .def_readonly("t1_W", &Contact::t1_W, "First tangent, shape (3,).")
      .def_readonly("t2_W", &Contact::t2_W, "Second tangent (n × t1), shape (3,).")
      .def_readonly("in_plane", &Contact::in_plane,
                    "Planar tasks: whether n_W lies in the x-y plane.")
      .def_readonly("J_c", &Contact::J_c, "Contact Jacobian, shape (3, nv), or None.")
      .def_readonly("lambda_index", &Contact::lambda_index,
                    "First row of this contact's impulse in StepResult.lambda_ (1 + d rows),\n"
                    "or -1 when the contact is not part of the step (planar: out of plane;\n"
                    "mass_scale 0: no robot side).")
      .def("__repr__", [](const Contact& c) {
        return "Contact('" + c.geom_a + "', '" + c.geom_b +
               "', phi=" + std::string(py::repr(py::float_(c.phi))) + ")";
      });

  py::class_<StepResult>(
      m, "StepResult",
      "One CQDC step q+ = f(q, u) (read-only). Arrays are float64, C-contiguous, owned by\n"
      "the result: n_c = contacts in the step, d = tangent_dim, n_λ = n_c (1 + d).")
      .def_readonly("status", &StepResult::status,
                    "'solved', 'max_iterations', 'infeasible' or 'numerical_failure'.")
      .def_readonly("solver_status", &StepResult::solver_status,
                    "The underlying solver's own status.")
      .def_readonly("iterations", &StepResult::iterations, "Solver iterations.")
      .def_readonly("u", &StepResult::u, "The command after clamping to joint limits, (nq_r,).")
      .def_readonly("v", &StepResult::v, "Generalized velocity v*, (nv,).")
      .def_readonly("q_next", &StepResult::q_next, "Next configuration q+, (nq,).")
      .def_readonly("lambda_", &StepResult::lambda,
                    "Contact impulses [μ f_n; f_t] per contact, (n_λ,). (`lambda` is a keyword.)")
      .def_readonly("tangent_dim", &StepResult::tangent_dim, "d: 1 planar, 2 in 3D.")
      .def_readonly("contacts", &StepResult::contacts,
                    "list[Contact]: every candidate found at q (lambda_index locates its\n"
                    "impulse in lambda_).")
      .def_readonly("has_derivatives", &StepResult::has_derivatives,
                    "Whether A, B and dlambda_du were computed.")
      .def_readonly("A", &StepResult::A, "∂q+/∂q, (nq, nq), or None.")
      .def_readonly("B", &StepResult::B, "∂q+/∂u, (nq, nq_r), or None.")
      .def_readonly("dlambda_du", &StepResult::dlambda_du, "∂λ/∂u, (n_λ, nq_r), or None.")
      .def("__repr__", [](const StepResult& r) {
        return "StepResult(status='" + r.status + "', iterations=" + std::to_string(r.iterations) +
               ", contacts=" + std::to_string(py::len(r.contacts)) + ")";
      });

  py::class_<RolloutResult>(m, "RolloutResult",
                            "A rollout of K <= T steps (read-only); it stops at the first step\n"
                            "that does not solve.")
      .def_readonly("q", &RolloutResult::q, "Configurations q_0 … q_K, (K + 1, nq).")
      .def_readonly("u", &RolloutResult::u, "Clamped commands u_0 … u_{K-1}, (K, nq_r).")
      .def_readonly("lambda_", &RolloutResult::lambda,
                    "list of K impulse arrays (their lengths follow the contacts of each step).")
      .def_readonly("status", &RolloutResult::status, "'solved' when all T steps solved.")
      .def_readonly("failed_step", &RolloutResult::failed_step,
                    "First step that did not solve, -1 if none.")
      .def_readonly("steps", &RolloutResult::steps, "K: steps taken.")
      .def("__repr__", [](const RolloutResult& r) {
        return "RolloutResult(status='" + r.status + "', steps=" + std::to_string(r.steps) + ")";
      });

  py::class_<RandomizedResult>(m, "RandomizedResult",
                               "Randomized-smoothing estimates (contactplan/sim/randomized.h).")
      .def_readonly("q_next", &RandomizedResult::q_next, "f_ρ = E[f(q, u + w)], (nq,).")
      .def_readonly("B", &RandomizedResult::B, "B_ρ, (nq, nq_r).")
      .def_readonly("lambda_", &RandomizedResult::lambda, "λ_ρ, (n_λ,).")
      .def_readonly("dlambda_du", &RandomizedResult::dlambda_du, "∂λ_ρ/∂u, (n_λ, nq_r).")
      .def_readonly("used_samples", &RandomizedResult::used_samples,
                    "Samples in the estimates (0, estimates empty: none solved, or too few for the "
                    "zeroth-order fit).")
      .def_readonly("failed_samples", &RandomizedResult::failed_samples,
                    "Samples left out because their step did not solve.");

  py::class_<PlantResult>(m, "PlantResult", "An execution in MuJoCo (read-only).")
      .def_readonly("status", &PlantResult::status, "'ok', 'diverged' or 'time_limit'.")
      .def_readonly("q", &PlantResult::q,
                    "q at t = k h, k = 0 … T (plus the settled state when asked), (T + 1, nq).")
      .def_readonly("mujoco_steps", &PlantResult::mujoco_steps, "MuJoCo steps taken.")
      .def_readonly("wall_time_s", &PlantResult::wall_time_s, "Wall time [s].");
}

}  // namespace

std::shared_ptr<const model::Model> ModelOf(const py::object& object, const char* field) {
  if (py::isinstance<ModelHandle>(object)) return object.cast<const ModelHandle&>().model;
  if (py::isinstance<TaskHandle>(object)) return object.cast<const TaskHandle&>().model;
  throw io::InputError("", field, "expected a Model or a Task");
}

void BindSim(py::module_& m) {
  BindOptions(m);
  BindResults(m);

  py::class_<Simulator>(m, "Simulator",
                        "The CQDC step q+ = f(q, u) on a Model (contactplan/sim/cqdc.h).\n"
                        "Calls on one Simulator are serialized; use one per thread for\n"
                        "parallel work. Every call releases the GIL while it computes.")
      .def(py::init([](const py::object& model, const py::object& options) {
             std::shared_ptr<const model::Model> shared = ModelOf(model, "model");
             const sim::CqdcOptions resolved = ResolveOptions(*shared, options);
             CheckOptions(resolved);
             return std::make_unique<Simulator>(std::move(shared), resolved);
           }),
           py::arg("model"), py::arg("options") = py::none(),
           "Simulator(model, options=None)\n\n"
           "`model`: a Model (or a Task). `options`: None (the task's sim section), a\n"
           "SimulatorOptions, or a dict of SimulatorOptions fields changing the task's,\n"
           "e.g. {'mode': 'exact'}.")
      .def_property_readonly(
          "model", [](Simulator& s) { return ModelHandle{s.simulator().model_ptr()}; },
          "The Model.")
      .def_property_readonly(
          "options", [](Simulator& s) { return s.simulator().options(); },
          "The SimulatorOptions in use (a copy).")
      .def(
          "step",
          [](Simulator& s, const py::object& q, const py::object& u) {
            return Step(s, q, u, false);
          },
          py::arg("q"), py::arg("u"),
          "step(q, u) -> StepResult\n\n"
          "One step from configuration q (nq,) with commanded joint positions u (nq_r,).\n"
          "Raises InputError (ValueError) for wrong shapes or lengths or non-finite\n"
          "entries; solver failures are reported in StepResult.status.")
      .def(
          "step_with_derivatives",
          [](Simulator& s, const py::object& q, const py::object& u) {
            return Step(s, q, u, true);
          },
          py::arg("q"), py::arg("u"),
          "step_with_derivatives(q, u) -> StepResult\n\n"
          "As step, and also A = ∂q+/∂q (nq, nq; on quaternion tangent directions),\n"
          "B = ∂q+/∂u (nq, nq_r) and dlambda_du = ∂λ/∂u (n_λ, nq_r) when they could be\n"
          "computed (has_derivatives); otherwise they are None.")
      .def(
          "clear_warm_start",
          [](Simulator& s) {
            py::gil_scoped_release release;
            const std::lock_guard<std::mutex> lock(s.mutex());
            s.simulator().ClearWarmStart();
          },
          "clear_warm_start()\n\n"
          "Forgets the previous step's solution (SimulatorOptions.warm_start): the next\n"
          "step starts cold.")
      .def("rollout", &Rollout, py::arg("q0"), py::arg("U"),
           "rollout(q0, U) -> RolloutResult\n\n"
           "q_{k+1} = f(q_k, u_k) for the rows u_k of U (T, nq_r) from q0 (nq,); stops at\n"
           "the first step that does not solve. Inputs are validated before any step.")
      .def("randomized_smoothing", &Smooth, py::arg("q"), py::arg("u"),
           py::arg("samples") = py::none(), py::arg("sigma") = py::none(), py::arg("seed") = 0,
           py::arg("threads") = 0, py::arg("estimator") = "first_order",
           "randomized_smoothing(q, u, samples=None, sigma=None, seed=0, threads=0,\n"
           "                     estimator='first_order') -> RandomizedResult\n\n"
           "f_ρ(q, u) = E[f(q, u + w)], w ~ N(0, σ² I), and its B and λ estimates from\n"
           "`samples` steps of this simulator's options (usually mode='exact'), run on\n"
           "`threads` threads (0: all cores); bit-identical for a seed and any thread count.\n"
           "samples / sigma default to the task's sim.randomized_samples / _sigma.\n"
           "estimator: 'first_order' (mean of sample gradients) or 'zeroth_order'\n"
           "(least-squares fit; needs samples > nq_r + 1).");

  m.def(
      "batch_rollout",
      [](const py::object& model, const py::object& q0_in, const py::object& inputs_in,
         const py::object& options, int threads) {
        std::shared_ptr<const model::Model> shared = ModelOf(model, "model");
        const sim::CqdcOptions resolved = ResolveOptions(*shared, options);
        CheckOptions(resolved);
        if (threads < 0) {
          throw io::InputError("", "threads", "expected an integer >= 0 (0: all cores)");
        }
        const std::vector<Eigen::VectorXd> q0 = ToRows(q0_in, "q0", shared->nq());
        const std::vector<std::vector<Eigen::VectorXd>> inputs =
            ToBatch(inputs_in, "U", shared->nq_r());
        if (q0.size() != inputs.size()) {
          throw io::InputError("", "U", "expected one input sequence (U[i]) per row of q0");
        }
        for (size_t i = 0; i < q0.size(); ++i) {
          const std::string index = "[" + std::to_string(i) + "]";
          shared->CheckConfiguration(q0[i], "q0" + index);
          CheckInputs(*shared, inputs[i], "U" + index);
        }
        std::vector<sim::RolloutResult> results;
        {
          py::gil_scoped_release release;
          results = sim::BatchRollout(shared, resolved, q0, inputs, threads);
        }
        py::list out;
        for (const sim::RolloutResult& r : results) out.append(py::cast(ToPython(*shared, r)));
        return out;
      },
      py::arg("model"), py::arg("q0"), py::arg("U"), py::arg("options") = py::none(),
      py::arg("threads") = 0,
      "batch_rollout(model, q0, U, options=None, threads=0) -> list[RolloutResult]\n\n"
      "Independent rollouts of U[i] (N, T, nq_r) from q0[i] (N, nq) in parallel on\n"
      "`threads` threads (0: all cores), one simulator per thread; the results do not\n"
      "depend on the thread count. `options` as for Simulator.");

  m.def(
      "execute_in_mujoco",
      [](const py::object& model, const py::object& q0_in, const py::object& inputs_in,
         double timestep, double settle_time, double max_wall_time_s) {
        std::shared_ptr<const model::Model> shared = ModelOf(model, "model");
        if (!(timestep >= 0.0) || !std::isfinite(timestep)) {
          throw io::InputError("", "timestep", "expected a finite number >= 0 (0: the MJCF's)");
        }
        sim::CheckSettleTime(settle_time, "settle_time");
        if (!(max_wall_time_s > 0.0)) {
          throw io::InputError("", "max_wall_time_s", "expected a number > 0");
        }
        const Eigen::VectorXd q0 = ToVector(q0_in, "q0");
        shared->CheckConfiguration(q0, "q0");
        const std::vector<Eigen::VectorXd> inputs = ToRows(inputs_in, "U", shared->nq_r());
        CheckInputs(*shared, inputs, "U");
        sim::PlantOptions options;
        options.timestep = timestep;
        options.settle_time = settle_time;
        options.max_wall_time_s = max_wall_time_s;
        sim::PlantResult r;
        {
          py::gil_scoped_release release;
          sim::MujocoPlant plant(shared, options);
          r = plant.Execute(q0, inputs);
        }
        PlantResult out;
        out.status = sim::ToString(r.status);
        out.q = StackRows(r.q, shared->nq());
        out.mujoco_steps = r.mujoco_steps;
        out.wall_time_s = r.wall_time_s;
        return out;
      },
      py::arg("model"), py::arg("q0"), py::arg("U"), py::arg("timestep") = 0.0,
      py::arg("settle_time") = 0.0, py::arg("max_wall_time_s") = 60.0,
      "execute_in_mujoco(model, q0, U, timestep=0.0, settle_time=0.0,\n"
      "                  max_wall_time_s=60.0) -> PlantResult\n\n"
      "Executes the commands U (T, nq_r), one per CQDC step h, from q0 (nq,) at rest in\n"
      "MuJoCo's second-order dynamics with position actuators of gain K_r\n"
      "(contactplan/sim/mujoco_plant.h). timestep 0 keeps the MJCF's. settle_time\n"
      "(at most 60 s) holds the last command before one more sample; max_wall_time_s\n"
      "bounds the whole execution (status 'time_limit').");
}

}  // namespace contactplan::python
