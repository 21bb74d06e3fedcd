// Task and Model (contactplan/model/task.h, model.h) for Python.
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "contactplan/io/error.h"
#include "contactplan/model/model.h"
#include "contactplan/model/task.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"

namespace py = pybind11;

namespace contactplan::python {
namespace {

// "key=value" strings from a mapping {key: python value} or a sequence of "key=value" strings.
std::vector<std::string> OverrideStrings(const py::object& overrides) {
  std::vector<std::string> strings;
  if (overrides.is_none()) return strings;
  if (py::isinstance<py::dict>(overrides)) {
    for (const auto& item : py::reinterpret_borrow<py::dict>(overrides)) {
      if (!py::isinstance<py::str>(item.first)) {
        throw io::InputError("", "overrides", "expected string keys such as 'sim.h'");
      }
      const std::string key = item.first.cast<std::string>();
      strings.push_back(key + "=" + ToYaml(item.second, "overrides['" + key + "']"));
    }
    return strings;
  }
  if (py::isinstance<py::str>(overrides) || !py::isinstance<py::sequence>(overrides)) {
    throw io::InputError("", "overrides",
                         "expected a dict {'sim.h': 0.05} or a list of 'key=value' strings");
  }
  for (const py::handle item : overrides) {
    if (!py::isinstance<py::str>(item)) {
      throw io::InputError("", "overrides", "expected a list of 'key=value' strings");
    }
    strings.push_back(item.cast<std::string>());
  }
  return strings;
}

std::vector<std::string> CoordinateNames(const model::Model& model) {
  std::vector<std::string> names;
  for (int i = 0; i < model.nq(); ++i) names.push_back(model.CoordinateName(i));
  return names;
}

}  // namespace

void BindModel(py::module_& m) {
  py::class_<model::SimSpec>(m, "SimSpec", "The `sim` section of a task file (read-only).")
      .def_readonly("h", &model::SimSpec::h, "Step h [s].")
      .def_property_readonly(
          "mode", [](const model::SimSpec& s) { return ToString(s.mode); },
          "'smoothed' (log-barrier) or 'exact' (SOCP / QP).")
      .def_property_readonly(
          "cone", [](const model::SimSpec& s) { return ToString(s.cone); },
          "Friction-cone form: 'icecream' (second-order) or 'pyramid'.")
      .def_readonly("kappa", &model::SimSpec::kappa, "Barrier weight κ of the smoothed step.")
      .def_readonly("mass_scale", &model::SimSpec::mass_scale,
                    "Multiplier of the quasi-dynamic ε rule; 0 freezes the objects.")
      .def_readonly("gravity", &model::SimSpec::gravity,
                    "Gravity [m/s²] as written in the task, or None (the model's).")
      .def_readonly("randomized_sigma", &model::SimSpec::randomized_sigma,
                    "σ of the command samples of randomized smoothing.")
      .def_readonly("randomized_samples", &model::SimSpec::randomized_samples,
                    "Number of samples of randomized smoothing.")
      .def("__repr__", [](const model::SimSpec& s) {
        return "SimSpec(h=" + std::string(py::repr(py::float_(s.h))) + ", mode='" +
               ToString(s.mode) + "', cone='" + ToString(s.cone) +
               "', kappa=" + std::string(py::repr(py::float_(s.kappa))) + ")";
      });

  py::class_<model::GoalSpec>(m, "Goal", "The `goal` section of a task file (read-only).")
      .def_readonly("object", &model::GoalSpec::object, "Body name of the object the goal is for.")
      .def_readonly("position", &model::GoalSpec::position,
                    "Goal position [x, y] (planar) or [x, y, z] (free), or None.")
      .def_readonly("yaw", &model::GoalSpec::yaw, "Goal rotation about world z [rad], or None.")
      .def_readonly("quaternion", &model::GoalSpec::quaternion,
                    "Goal orientation [w, x, y, z] (free objects), or None.")
      .def_readonly("position_tolerance_m", &model::GoalSpec::position_tolerance_m,
                    "Position tolerance [m].")
      .def_readonly("orientation_tolerance_deg", &model::GoalSpec::orientation_tolerance_deg,
                    "Orientation tolerance [deg].");

  py::class_<model::ObjectInfo>(m, "ObjectInfo", "One object of a model (read-only).")
      .def_readonly("body", &model::ObjectInfo::body, "MuJoCo body name.")
      .def_readonly("body_id", &model::ObjectInfo::body_id, "MuJoCo body id.")
      .def_property_readonly(
          "kind",
          [](const model::ObjectInfo& o) {
            return o.kind == model::ObjectKind::kFree ? "free" : "planar";
          },
          "'free' (q = p_WB, quat_WB: 7 numbers, w first; v: 6) or 'planar' (x, y, θ).")
      .def_readonly("q_index", &model::ObjectInfo::q_index, "First coordinate in q.")
      .def_readonly("v_index", &model::ObjectInfo::v_index, "First coordinate in v.")
      .def_readonly("nq", &model::ObjectInfo::nq, "Number of configuration coordinates (7 or 3).")
      .def_readonly("nv", &model::ObjectInfo::nv, "Number of velocity coordinates (6 or 3).")
      .def_readonly("mass", &model::ObjectInfo::mass,
                    "Mass of the body subtree the object's joints move [kg].")
      .def("__repr__", [](const model::ObjectInfo& o) {
        return "ObjectInfo(body='" + o.body + "', q_index=" + std::to_string(o.q_index) +
               ", nq=" + std::to_string(o.nq) + ")";
      });

  py::class_<model::RobotJointInfo>(m, "RobotJoint", "One robot joint of a model (read-only).")
      .def_readonly("name", &model::RobotJointInfo::name, "MuJoCo joint name.")
      .def_readonly("joint_id", &model::RobotJointInfo::joint_id, "MuJoCo joint id.")
      .def_readonly("q_index", &model::RobotJointInfo::q_index, "Coordinate in q and in v.")
      .def_readonly("stiffness", &model::RobotJointInfo::stiffness,
                    "Position-controller stiffness K_r [N·m/rad or N/m].")
      .def_readonly("limited", &model::RobotJointInfo::limited, "Whether the joint has limits.")
      .def_readonly("lower", &model::RobotJointInfo::lower, "Lower limit (when limited).")
      .def_readonly("upper", &model::RobotJointInfo::upper, "Upper limit (when limited).")
      .def("__repr__", [](const model::RobotJointInfo& j) {
        return "RobotJoint(name='" + j.name + "', q_index=" + std::to_string(j.q_index) + ")";
      });

  py::class_<ModelHandle>(m, "Model",
                          "The immutable model of a task: MuJoCo scene plus the split\n"
                          "q = (q_o, q_r) into object coordinates (task order) and robot joints.\n"
                          "Obtain it from Task.load(...).model; it is shared, never copied.")
      .def_property_readonly(
          "nq", [](const ModelHandle& h) { return h.model->nq(); }, "Length of q = (q_o, q_r).")
      .def_property_readonly(
          "nv", [](const ModelHandle& h) { return h.model->nv(); }, "Length of v = (v_o, v_r).")
      .def_property_readonly(
          "nq_o", [](const ModelHandle& h) { return h.model->nq_o(); },
          "Number of object configuration coordinates.")
      .def_property_readonly(
          "nv_o", [](const ModelHandle& h) { return h.model->nv_o(); },
          "Number of object velocity coordinates.")
      .def_property_readonly(
          "nq_r", [](const ModelHandle& h) { return h.model->nq_r(); },
          "Number of robot joints n_r (= length of u).")
      .def_property_readonly(
          "h", [](const ModelHandle& h) { return h.model->task().sim.h; }, "Step h [s].")
      .def_property_readonly(
          "name", [](const ModelHandle& h) { return h.model->task().name; }, "Task name.")
      .def_property_readonly(
          "objects", [](const ModelHandle& h) { return h.model->objects(); },
          "list[ObjectInfo], in q order.")
      .def_property_readonly(
          "robot_joints", [](const ModelHandle& h) { return h.model->robot_joints(); },
          "list[RobotJoint], in q_r order.")
      .def_property_readonly(
          "object_names",
          [](const ModelHandle& h) {
            std::vector<std::string> names;
            for (const model::ObjectInfo& o : h.model->objects()) names.push_back(o.body);
            return names;
          },
          "Body names of the objects, in q order.")
      .def_property_readonly(
          "robot_joint_names",
          [](const ModelHandle& h) {
            std::vector<std::string> names;
            for (const model::RobotJointInfo& j : h.model->robot_joints()) names.push_back(j.name);
            return names;
          },
          "Names of the robot joints, in q_r order.")
      .def_property_readonly(
          "coordinate_names", [](const ModelHandle& h) { return CoordinateNames(*h.model); },
          "Name of each coordinate of q ('ball.x', 'ball.qw', 'left_j0', ...).")
      .def_property_readonly(
          "q_start", [](const ModelHandle& h) { return ToVectorArray(h.model->q_start()); },
          "The task's start configuration, shape (nq,) (a new array each time).")
      .def_property_readonly(
          "u_start",
          [](const ModelHandle& h) { return ToVectorArray(Eigen::VectorXd(h.model->u_start())); },
          "Hold-still command for q_start (its q_r), shape (nq_r,).")
      .def_property_readonly(
          "K_r", [](const ModelHandle& h) { return ToVectorArray(h.model->K_r()); },
          "Diagonal of the robot stiffness K_r, shape (nq_r,).")
      .def_property_readonly(
          "gravity", [](const ModelHandle& h) { return ToVectorArray(h.model->gravity()); },
          "Gravity in the world frame [m/s²], shape (3,).")
      .def_property_readonly(
          "task", [](const ModelHandle& h) { return TaskHandle{h.model}; },
          "The Task this model was loaded for.")
      .def("__repr__", [](const ModelHandle& h) {
        return "Model('" + h.model->task().name + "', nq=" + std::to_string(h.model->nq()) +
               ", nv=" + std::to_string(h.model->nv()) +
               ", nq_r=" + std::to_string(h.model->nq_r()) + ")";
      });

  py::class_<TaskHandle>(m, "Task",
                         "A parsed task file (docs/task-format.md) and its loaded Model.\n"
                         "Create it with Task.load(path, overrides).")
      .def_static(
          "load",
          [](const py::object& path, const py::object& overrides) {
            const std::string file = py::str(py::module_::import("os").attr("fspath")(path));
            const std::vector<std::string> strings = OverrideStrings(overrides);
            model::TaskSpec spec = model::ParseTaskFile(file, strings);
            return TaskHandle{model::Model::Load(spec)};
          },
          py::arg("path"), py::arg("overrides") = py::none(),
          "load(path, overrides=None) -> Task\n\n"
          "Parses the task file at `path` (str or os.PathLike) and loads its model.\n"
          "`overrides` changes fields before validation, as the CLI's --set does:\n"
          "a dict {'sim.h': 0.05, 'sim.mode': 'exact', 'start.q_r': [0, 0.1]} (values are\n"
          "converted to YAML; a str value is YAML text) or a list of 'key=value' strings.\n"
          "Raises InputError (a ValueError) naming the file, field and line on bad input.")
      .def_property_readonly(
          "model", [](const TaskHandle& t) { return ModelHandle{t.model}; },
          "The loaded Model (shared).")
      .def_property_readonly(
          "name", [](const TaskHandle& t) { return t.model->task().name; }, "Task name.")
      .def_property_readonly(
          "file", [](const TaskHandle& t) { return t.model->task().file; },
          "Path of the task file.")
      .def_property_readonly(
          "model_file", [](const TaskHandle& t) { return t.model->task().model_file; },
          "Path of the MJCF/URDF file, resolved against the task file's directory.")
      .def_property_readonly(
          "robot_joints", [](const TaskHandle& t) { return t.model->task().robot_joints; },
          "Robot joint names, in q_r order.")
      .def_property_readonly(
          "stiffness", [](const TaskHandle& t) { return ToVectorArray(t.model->task().stiffness); },
          "K_r as written in the task, shape (nq_r,).")
      .def_property_readonly(
          "objects", [](const TaskHandle& t) { return t.model->task().objects; },
          "Object body names, in q order.")
      .def_property_readonly(
          "detection_distance",
          [](const TaskHandle& t) { return t.model->task().contact.detection_distance; },
          "Contact detection distance δ [m].")
      .def_property_readonly(
          "sim", [](const TaskHandle& t) { return t.model->task().sim; },
          "The sim section (SimSpec).")
      .def_property_readonly(
          "goal", [](const TaskHandle& t) { return t.model->task().goal; },
          "The goal section (Goal), or None.")
      .def_property_readonly(
          "seed", [](const TaskHandle& t) { return t.model->task().seed; }, "Task seed.")
      .def("__repr__", [](const TaskHandle& t) {
        return "Task('" + t.model->task().name + "', file='" + t.model->task().file + "')";
      });
}

}  // namespace contactplan::python
