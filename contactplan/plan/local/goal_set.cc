#include "contactplan/plan/local/goal_set.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <sstream>

#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"

namespace contactplan::plan {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Uniform in [0, 1) from the top 53 bits (the same on every standard library).
double Uniform(std::mt19937_64* rng) { return static_cast<double>((*rng)() >> 11) * 0x1.0p-53; }

std::string Number(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

std::string List(const std::vector<double>& values) {
  std::string text = "[";
  for (size_t i = 0; i < values.size(); ++i) text += (i ? ", " : "") + Number(values[i]);
  return text + "]";
}

}  // namespace

GoalSet ParseGoalSet(const std::string& path) {
  // io::ReadFile rejects a missing or unreadable path and a directory, naming the file.
  const std::string text = io::ReadFile(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw io::InputError(path, "file", "valid YAML (" + e.msg + ")", e.mark.line + 1);
  }
  auto fail = [&](const YAML::Node& node, const std::string& field, const std::string& expected) {
    throw io::InputError(path, field, expected, node ? node.Mark().line + 1 : -1);
  };
  if (!root.IsMap()) fail(root, "file", "a mapping");
  for (const auto& entry : root) {
    if (!entry.first.IsScalar()) fail(entry.first, "file", "field names, not a nested key");
    const std::string key = entry.first.as<std::string>();
    if (key != "task" && key != "set" && key != "generator" && key != "position_radius_m" &&
        key != "yaw_range_deg" && key != "max_angle_deg") {
      fail(entry.first, key,
           "one of task, set, generator, position_radius_m, yaw_range_deg, max_angle_deg");
    }
  }
  GoalSet set;
  set.file = path;
  if (!root["task"] || !root["task"].IsScalar()) fail(root["task"], "task", "a task file path");
  set.task_file = (std::filesystem::path(path).parent_path() / root["task"].as<std::string>())
                      .lexically_normal()
                      .string();
  if (const YAML::Node overrides = root["set"]) {
    const char* expected = "a list of task overrides \"key.path=value\"";
    if (!overrides.IsSequence()) fail(overrides, "set", expected);
    for (const YAML::Node& item : overrides) {
      if (!item.IsScalar() || item.as<std::string>().find('=') == std::string::npos) {
        fail(item, "set", expected);
      }
      set.task_overrides.push_back(item.as<std::string>());
    }
  }
  const YAML::Node generator_node = root["generator"];
  const std::string generator =
      generator_node && generator_node.IsScalar() ? generator_node.as<std::string>() : "";
  if (generator == "planar_pose") {
    set.generator = GoalGenerator::kPlanarPose;
  } else if (generator == "planar_yaw") {
    set.generator = GoalGenerator::kPlanarYaw;
  } else if (generator == "rotation") {
    set.generator = GoalGenerator::kRotation;
  } else {
    fail(generator_node, "generator", "planar_pose, planar_yaw or rotation");
  }
  // A finite number in [0, max].
  auto number = [&](const char* key, double max, const char* expected, double* value) {
    const YAML::Node node = root[key];
    if (!node) return;
    try {
      *value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, key, expected);
    }
    if (!(*value >= 0 && *value <= max)) fail(node, key, expected);
  };
  number("position_radius_m", std::numeric_limits<double>::max(), "a finite number >= 0",
         &set.position_radius_m);
  number("yaw_range_deg", 180.0, "an angle in [0, 180] degrees", &set.yaw_range_deg);
  number("max_angle_deg", 180.0, "an angle in [0, 180] degrees", &set.max_angle_deg);
  return set;
}

std::vector<std::string> GoalOverrides(const GoalSet& set, const model::Model& model, uint64_t seed,
                                       int index) {
  const model::TaskSpec& task = model.task();
  const std::string body =
      task.goal && !task.goal->object.empty() ? task.goal->object : task.objects.front();
  const model::ObjectInfo* object = model.FindObject(body);
  const bool planar = object->kind == model::ObjectKind::kPlanar;
  if (planar == (set.generator == GoalGenerator::kRotation)) {
    throw io::InputError(set.file, "generator",
                         planar ? "planar_pose or planar_yaw for the planar object '" + body + "'"
                                : "rotation for the free object '" + body + "'");
  }
  std::seed_seq sequence{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                         static_cast<uint32_t>(index)};
  std::mt19937_64 rng(sequence);
  const Eigen::VectorXd start = model.q_start().segment(object->q_index, object->nq);
  std::vector<std::string> overrides;
  if (planar) {
    std::vector<double> position = {start[0], start[1]};
    if (set.generator == GoalGenerator::kPlanarPose) {
      const double r = set.position_radius_m * std::sqrt(Uniform(&rng));
      const double angle = 2.0 * kPi * Uniform(&rng);
      position[0] += r * std::cos(angle);
      position[1] += r * std::sin(angle);
    }
    const double yaw = start[2] + (2.0 * Uniform(&rng) - 1.0) * set.yaw_range_deg * kPi / 180.0;
    overrides.push_back("goal.position=" + List(position));
    overrides.push_back("goal.yaw=" + Number(yaw));
    return overrides;
  }
  // Axis uniform on the sphere (z uniform in [−1, 1], azimuth uniform), angle uniform.
  const double z = 2.0 * Uniform(&rng) - 1.0;
  const double azimuth = 2.0 * kPi * Uniform(&rng);
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  const Eigen::Vector3d axis(s * std::cos(azimuth), s * std::sin(azimuth), z);
  const double theta = Uniform(&rng) * set.max_angle_deg * kPi / 180.0;
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(theta, axis));
  const Eigen::Quaterniond quat_start(start[3], start[4], start[5], start[6]);
  const Eigen::Quaterniond goal = (rotation * quat_start).normalized();
  overrides.push_back("goal.position=" + List({start[0], start[1], start[2]}));
  // A task goal given as a yaw gives way to the quaternion (the parser takes a null as absent).
  if (task.goal && task.goal->yaw) overrides.push_back("goal.yaw=null");
  overrides.push_back("goal.quaternion=" + List({goal.w(), goal.x(), goal.y(), goal.z()}));
  return overrides;
}

}  // namespace contactplan::plan
