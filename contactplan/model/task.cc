#include "contactplan/model/task.h"

#include <cmath>
#include <filesystem>
#include <set>

#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"

namespace contactplan::model {
namespace {

using io::InputError;

// The override among `overridden` that gave `field` (the field itself or an enclosing one).
const std::string* OverrideOf(const std::set<std::string>& overridden, const std::string& field) {
  for (const std::string& key : overridden) {
    if (field == key || field.rfind(key + ".", 0) == 0 || field.rfind(key + "[", 0) == 0) {
      return &key;
    }
  }
  return nullptr;
}

// The error for `field` whose node is `node` (its line, when it has one).
InputError LocatedError(const std::string& file, const std::set<std::string>& overridden,
                        const YAML::Node& node, const std::string& field,
                        const std::string& expected) {
  if (const std::string* key = OverrideOf(overridden, field)) {
    return InputError("--set " + *key, field, expected);
  }
  const int line = node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : -1;
  return InputError(file, field, expected, line);
}

// Validates fields of one document, naming the file, the field path and the line of each error.
// Nodes that came from a --set override are reported against that override, not the file.
class Reader {
 public:
  Reader(std::string file, std::set<std::string> overridden)
      : file_(std::move(file)), overridden_(std::move(overridden)) {}

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& field,
                         const std::string& expected) const {
    throw LocatedError(file_, overridden_, node, field, expected);
  }

  // Fails with "missing" for an absent field (yaml-cpp's invalid node for a missing key).
  void Require(const YAML::Node& node, const std::string& field) const {
    if (!node.IsDefined()) Fail(node, field, "missing");
  }

  void CheckKeys(const YAML::Node& map, const std::string& field,
                 const std::set<std::string>& allowed) const {
    Require(map, field);
    if (!map.IsMap()) Fail(map, field, "expected a mapping");
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) Fail(kv.first, field, "expected field names, not a nested key");
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) Fail(kv.first, Join(field, key), "given once, not repeated");
      if (allowed.count(key) == 0) {
        std::string names;
        for (const std::string& a : allowed) names += (names.empty() ? "" : ", ") + a;
        Fail(kv.first, Join(field, key), "unknown field (expected one of: " + names + ")");
      }
    }
  }

  double Double(const YAML::Node& node, const std::string& field) const {
    Require(node, field);
    if (!node.IsScalar()) Fail(node, field, "expected a number");
    double value = 0.0;
    const std::string text = node.Scalar();
    if (text == ".nan" || text == ".NaN" || text == "nan" || text == "NaN") {
      Fail(node, field, "expected a finite number, got NaN");
    }
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      Fail(node, field, "expected a number, got '" + text + "'");
    }
    if (!std::isfinite(value)) Fail(node, field, "expected a finite number, got '" + text + "'");
    return value;
  }

  double Positive(const YAML::Node& node, const std::string& field) const {
    const double value = Double(node, field);
    if (value <= 0.0) Fail(node, field, "expected a number > 0, got " + node.Scalar());
    return value;
  }

  double NonNegative(const YAML::Node& node, const std::string& field) const {
    const double value = Double(node, field);
    if (value < 0.0) Fail(node, field, "expected a number >= 0, got " + node.Scalar());
    return value;
  }

  int Int(const YAML::Node& node, const std::string& field) const {
    Require(node, field);
    if (!node.IsScalar()) Fail(node, field, "expected an integer");
    try {
      return node.as<int>();
    } catch (const YAML::Exception&) {
      Fail(node, field, "expected an integer, got '" + node.Scalar() + "'");
    }
  }

  bool Bool(const YAML::Node& node, const std::string& field) const {
    Require(node, field);
    if (!node.IsScalar()) Fail(node, field, "expected true or false");
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
      Fail(node, field, "expected true or false, got '" + node.Scalar() + "'");
    }
  }

  std::string String(const YAML::Node& node, const std::string& field) const {
    Require(node, field);
    if (!node.IsScalar() || node.Scalar().empty()) Fail(node, field, "expected a non-empty string");
    return node.Scalar();
  }

  std::vector<double> Doubles(const YAML::Node& node, const std::string& field,
                              int expected_size = -1) const {
    Require(node, field);
    if (!node.IsSequence()) Fail(node, field, "expected a list of numbers");
    if (expected_size >= 0 && static_cast<int>(node.size()) != expected_size) {
      Fail(node, field,
           "expected " + std::to_string(expected_size) + " numbers, got " +
               std::to_string(node.size()));
    }
    std::vector<double> values;
    for (size_t i = 0; i < node.size(); ++i) {
      values.push_back(Double(node[i], field + "[" + std::to_string(i) + "]"));
    }
    return values;
  }

  std::vector<std::string> Strings(const YAML::Node& node, const std::string& field) const {
    Require(node, field);
    if (!node.IsSequence() || node.size() == 0)
      Fail(node, field, "expected a non-empty list of names");
    std::vector<std::string> values;
    std::set<std::string> seen;
    for (size_t i = 0; i < node.size(); ++i) {
      const std::string item = field + "[" + std::to_string(i) + "]";
      values.push_back(String(node[i], item));
      if (!seen.insert(values.back()).second)
        Fail(node[i], item, "duplicate name '" + values.back() + "'");
    }
    return values;
  }

  static std::string Join(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
  }

 private:
  std::string file_;
  std::set<std::string> overridden_;
};

// Applies "a.b.c=value" to `root`, creating intermediate mappings; inserts into `overridden` the
// key path and the path of every mapping it created (errors there are the override's).
void ApplyOverride(YAML::Node root, const std::string& assignment,
                   std::set<std::string>* overridden) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--set " + assignment, "", "expected key.path=value");
  }
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError("--set " + assignment, key, "expected a YAML value (" + e.msg + ")");
  }
  std::vector<std::string> parts;
  size_t begin = 0;
  while (true) {
    const size_t dot = key.find('.', begin);
    parts.push_back(key.substr(begin, dot - begin));
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  for (const std::string& part : parts) {
    if (part.empty()) throw InputError("--set " + assignment, key, "expected key.path=value");
  }
  // yaml-cpp nodes are handles: walk by reassigning a handle to the child.
  std::vector<YAML::Node> chain{root};
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node parent = chain.back();
    if (!parent.IsMap() && parent.IsDefined() && !parent.IsNull()) {
      throw InputError("--set " + assignment, key,
                       "'" + parts[i] + "' is inside a non-mapping field");
    }
    YAML::Node child = parent[parts[i]];
    if (!child.IsDefined() || child.IsNull()) {
      parent[parts[i]] = YAML::Node(YAML::NodeType::Map);
      child = parent[parts[i]];
      std::string created = parts[0];
      for (size_t k = 1; k <= i; ++k) created += "." + parts[k];
      overridden->insert(created);
    }
    chain.push_back(child);
  }
  if (!chain.back().IsMap() && chain.back().IsDefined() && !chain.back().IsNull()) {
    throw InputError("--set " + assignment, key,
                     "parent of '" + parts.back() + "' is not a mapping");
  }
  chain.back()[parts.back()] = value;
  overridden->insert(key);
}

ContactSpec ParseContact(const Reader& r, const YAML::Node& node) {
  ContactSpec spec;
  if (!node.IsDefined() || node.IsNull()) return spec;
  r.CheckKeys(node, "contact", {"detection_distance", "robot_environment", "exclude", "friction"});
  if (node["detection_distance"]) {
    spec.detection_distance =
        r.NonNegative(node["detection_distance"], "contact.detection_distance");
  }
  if (node["robot_environment"]) {
    spec.robot_environment = r.Bool(node["robot_environment"], "contact.robot_environment");
  }
  if (const YAML::Node exclude = node["exclude"]) {
    if (!exclude.IsSequence())
      r.Fail(exclude, "contact.exclude", "expected a list of [name, name] pairs");
    for (size_t i = 0; i < exclude.size(); ++i) {
      const std::string field = "contact.exclude[" + std::to_string(i) + "]";
      if (!exclude[i].IsSequence() || exclude[i].size() != 2) {
        r.Fail(exclude[i], field, "expected a pair [name, name]");
      }
      spec.exclude.emplace_back(r.String(exclude[i][0], field + "[0]"),
                                r.String(exclude[i][1], field + "[1]"));
    }
  }
  if (const YAML::Node friction = node["friction"]) {
    if (!friction.IsSequence())
      r.Fail(friction, "contact.friction", "expected a list of {pair, mu}");
    for (size_t i = 0; i < friction.size(); ++i) {
      const std::string field = "contact.friction[" + std::to_string(i) + "]";
      r.CheckKeys(friction[i], field, {"pair", "mu"});
      const YAML::Node pair = friction[i]["pair"];
      if (!pair.IsSequence() || pair.size() != 2)
        r.Fail(pair, field + ".pair", "expected [name, name]");
      FrictionOverride f;
      f.a = r.String(pair[0], field + ".pair[0]");
      f.b = r.String(pair[1], field + ".pair[1]");
      if (!friction[i]["mu"]) r.Fail(friction[i], field + ".mu", "missing (expected μ > 0)");
      f.mu = r.Positive(friction[i]["mu"], field + ".mu");
      spec.friction.push_back(f);
    }
  }
  return spec;
}

SimSpec ParseSim(const Reader& r, const YAML::Node& node) {
  SimSpec spec;
  if (!node.IsDefined() || node.IsNull()) return spec;
  r.CheckKeys(node, "sim",
              {"h", "mode", "cone", "kappa", "mass_scale", "gravity", "randomized_sigma",
               "randomized_samples"});
  if (node["h"]) spec.h = r.Positive(node["h"], "sim.h");
  if (node["mode"]) {
    const std::string mode = r.String(node["mode"], "sim.mode");
    if (mode == "smoothed") {
      spec.mode = StepMode::kSmoothed;
    } else if (mode == "exact") {
      spec.mode = StepMode::kExact;
    } else {
      r.Fail(node["mode"], "sim.mode", "expected 'smoothed' or 'exact', got '" + mode + "'");
    }
  }
  if (node["cone"]) {
    const std::string cone = r.String(node["cone"], "sim.cone");
    if (cone == "icecream") {
      spec.cone = ConeModel::kIcecream;
    } else if (cone == "pyramid") {
      spec.cone = ConeModel::kPyramid;
    } else {
      r.Fail(node["cone"], "sim.cone", "expected 'icecream' or 'pyramid', got '" + cone + "'");
    }
  }
  if (node["kappa"]) spec.kappa = r.Positive(node["kappa"], "sim.kappa");
  if (node["mass_scale"]) spec.mass_scale = r.NonNegative(node["mass_scale"], "sim.mass_scale");
  if (node["gravity"]) spec.gravity = r.Doubles(node["gravity"], "sim.gravity", 3);
  if (node["randomized_sigma"]) {
    spec.randomized_sigma = r.Positive(node["randomized_sigma"], "sim.randomized_sigma");
  }
  if (node["randomized_samples"]) {
    spec.randomized_samples = r.Int(node["randomized_samples"], "sim.randomized_samples");
    if (spec.randomized_samples < 1) {
      r.Fail(node["randomized_samples"], "sim.randomized_samples", "expected an integer >= 1");
    }
  }
  return spec;
}

GoalSpec ParseGoal(const Reader& r, const YAML::Node& node,
                   const std::vector<std::string>& objects) {
  r.CheckKeys(node, "goal", {"object", "position", "yaw", "quaternion", "tolerance"});
  GoalSpec goal;
  if (node["object"]) {
    goal.object = r.String(node["object"], "goal.object");
    bool known = false;
    for (const std::string& o : objects) known = known || o == goal.object;
    if (!known) r.Fail(node["object"], "goal.object", "expected one of the task's objects");
  } else if (objects.size() == 1) {
    goal.object = objects.front();
  } else {
    r.Fail(node, "goal.object", "missing (the task has several objects)");
  }
  if (node["position"]) {
    goal.position = r.Doubles(node["position"], "goal.position");
    if (goal.position->size() != 2 && goal.position->size() != 3) {
      r.Fail(node["position"], "goal.position", "expected [x, y] or [x, y, z]");
    }
  }
  // A null yaw or quaternion is absent (`--set goal.yaw=null` drops the file's yaw).
  if (node["yaw"] && !node["yaw"].IsNull()) goal.yaw = r.Double(node["yaw"], "goal.yaw");
  if (node["quaternion"] && !node["quaternion"].IsNull()) {
    goal.quaternion = r.Doubles(node["quaternion"], "goal.quaternion", 4);
    double norm2 = 0.0;
    for (double x : *goal.quaternion) norm2 += x * x;
    if (std::abs(std::sqrt(norm2) - 1.0) > 1e-6) {
      r.Fail(node["quaternion"], "goal.quaternion", "expected a unit quaternion [w, x, y, z]");
    }
  }
  if (goal.yaw && goal.quaternion) {
    r.Fail(node["yaw"], "goal.yaw", "give either yaw or quaternion, not both");
  }
  if (const YAML::Node tolerance = node["tolerance"]) {
    r.CheckKeys(tolerance, "goal.tolerance", {"position_m", "orientation_deg"});
    if (tolerance["position_m"]) {
      goal.position_tolerance_m = r.Positive(tolerance["position_m"], "goal.tolerance.position_m");
    }
    if (tolerance["orientation_deg"]) {
      goal.orientation_tolerance_deg =
          r.Positive(tolerance["orientation_deg"], "goal.tolerance.orientation_deg");
    }
  }
  return goal;
}

}  // namespace

namespace {

TaskSpec ParseTaskDocument(const std::string& text, const std::string& file,
                           const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(file, "", "malformed YAML: " + e.msg, e.mark.line >= 0 ? e.mark.line + 1 : -1);
  }
  if (!root.IsMap()) throw InputError(file, "", "expected a YAML mapping at the top level");
  std::set<std::string> overridden;
  for (const std::string& o : overrides) ApplyOverride(root, o, &overridden);
  const Reader r(file, overridden);
  r.CheckKeys(
      root, "",
      {"name", "model", "robot", "objects", "contact", "sim", "start", "goal", "planner", "seed"});

  TaskSpec task;
  task.file = file;
  task.document = root;
  task.overridden = overridden;
  const std::filesystem::path dir = std::filesystem::path(file).parent_path();
  task.name =
      root["name"] ? r.String(root["name"], "name") : std::filesystem::path(file).stem().string();
  if (!root["model"]) r.Fail(root, "model", "missing (expected the path of an MJCF or URDF file)");
  const std::string model = r.String(root["model"], "model");
  task.model_file = std::filesystem::path(model).is_absolute() ? model : (dir / model).string();

  const YAML::Node robot = root["robot"];
  if (!robot) r.Fail(root, "robot", "missing (expected {joints, stiffness})");
  r.CheckKeys(robot, "robot", {"joints", "stiffness"});
  task.robot_joints = r.Strings(robot["joints"], "robot.joints");
  const YAML::Node stiffness = robot["stiffness"];
  if (!stiffness) r.Fail(robot, "robot.stiffness", "missing (expected K_r > 0 per joint)");
  if (stiffness.IsScalar()) {
    task.stiffness.assign(task.robot_joints.size(), r.Positive(stiffness, "robot.stiffness"));
  } else {
    task.stiffness =
        r.Doubles(stiffness, "robot.stiffness", static_cast<int>(task.robot_joints.size()));
    for (size_t i = 0; i < task.stiffness.size(); ++i) {
      if (task.stiffness[i] <= 0.0) {
        r.Fail(stiffness[i], "robot.stiffness[" + std::to_string(i) + "]", "expected a number > 0");
      }
    }
  }

  if (!root["objects"]) r.Fail(root, "objects", "missing (expected a list of body names)");
  task.objects = r.Strings(root["objects"], "objects");
  task.contact = ParseContact(r, root["contact"]);
  task.sim = ParseSim(r, root["sim"]);

  if (const YAML::Node start = root["start"]) {
    r.CheckKeys(start, "start", {"q_r", "objects"});
    if (start["q_r"]) {
      task.start_q_r =
          r.Doubles(start["q_r"], "start.q_r", static_cast<int>(task.robot_joints.size()));
    }
    if (const YAML::Node objects = start["objects"]) {
      r.CheckKeys(objects, "start.objects",
                  std::set<std::string>(task.objects.begin(), task.objects.end()));
      for (const auto& kv : objects) {
        const std::string body = kv.first.Scalar();
        task.start_objects[body] = r.Doubles(kv.second, "start.objects." + body);
      }
    }
  }
  if (root["goal"]) task.goal = ParseGoal(r, root["goal"], task.objects);
  task.planner = root["planner"] ? root["planner"] : YAML::Node(YAML::NodeType::Map);
  if (!task.planner.IsMap())
    r.Fail(task.planner, "planner", "expected a mapping of planner options");
  if (root["seed"]) {
    task.seed = r.Int(root["seed"], "seed");
    if (task.seed < 0) r.Fail(root["seed"], "seed", "expected an integer >= 0");
  }
  return task;
}

}  // namespace

TaskSpec ParseTaskText(const std::string& text, const std::string& file,
                       const std::vector<std::string>& overrides) {
  try {
    return ParseTaskDocument(text, file, overrides);
  } catch (const YAML::Exception& e) {
    // A structure the validation above did not anticipate: still bad input, never a crash.
    throw InputError(file, "", "unexpected YAML structure: " + e.msg,
                     e.mark.line >= 0 ? e.mark.line + 1 : -1);
  }
}

io::InputError TaskSpec::FieldError(const std::string& field, const std::string& expected) const {
  // Walk `field` ("a.b[3].c") down the document as far as it exists. yaml-cpp's Node::operator=
  // assigns content, so handles are rebound with reset(); lookups go through const nodes, which do
  // not insert.
  YAML::Node found;
  found.reset(document);
  size_t begin = 0;
  while (found.IsDefined() && !found.IsNull() && begin < field.size()) {
    const size_t end = field.find_first_of(".[", begin);
    const std::string part = field.substr(begin, end == std::string::npos ? end : end - begin);
    const YAML::Node& parent = found;
    YAML::Node child;
    if (!part.empty()) {
      if (!parent.IsMap() || !parent[part]) break;
      child.reset(parent[part]);
    } else {
      child.reset(parent);
    }
    if (end != std::string::npos && field[end] == '[') {
      const size_t close = field.find(']', end);
      const std::size_t index = std::stoul(field.substr(end + 1, close - end - 1));
      const YAML::Node& sequence = child;
      if (!sequence.IsSequence() || index >= sequence.size()) {
        found.reset(child);
        break;
      }
      child.reset(sequence[index]);
      begin = close + 1;
      if (begin < field.size() && field[begin] == '.') ++begin;
    } else {
      begin = end == std::string::npos ? field.size() : end + 1;
    }
    found.reset(child);
  }
  return LocatedError(file, overridden, found, field, expected);
}

TaskSpec ParseTaskFile(const std::string& path, const std::vector<std::string>& overrides) {
  return ParseTaskText(io::ReadFile(path), path, overrides);
}

}  // namespace contactplan::model
