#include "apps/cmd_info.h"

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/cli_common.h"

namespace contactplan::cli {
namespace {

nlohmann::json DescribeModel(const model::Model& model) {
  const mjModel* m = model.mj();
  nlohmann::json j;
  j["task"] = model.task().name;
  j["model_file"] = model.task().model_file;
  j["nq"] = model.nq();
  j["nv"] = model.nv();
  j["nq_o"] = model.nq_o();
  j["nv_o"] = model.nv_o();
  j["nq_r"] = model.nq_r();
  j["h"] = model.task().sim.h;
  j["gravity"] = {model.gravity().x(), model.gravity().y(), model.gravity().z()};
  j["objects"] = nlohmann::json::array();
  for (const model::ObjectInfo& o : model.objects()) {
    j["objects"].push_back({{"body", o.body},
                            {"kind", o.kind == model::ObjectKind::kFree ? "free" : "planar"},
                            {"nq", o.nq},
                            {"nv", o.nv},
                            {"mass", o.mass}});
  }
  j["robot_joints"] = nlohmann::json::array();
  for (const model::RobotJointInfo& r : model.robot_joints()) {
    nlohmann::json joint = {{"name", r.name}, {"stiffness", r.stiffness}, {"limited", r.limited}};
    if (r.limited) joint["range"] = {r.lower, r.upper};
    j["robot_joints"].push_back(joint);
  }
  j["bodies"] = nlohmann::json::array();
  for (int b = 0; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    j["bodies"].push_back(name ? name : "#" + std::to_string(b));
  }
  j["q_start"] = std::vector<double>(model.q_start().data(), model.q_start().data() + model.nq());
  return j;
}

void PrintText(const nlohmann::json& j) {
  std::cout << "task      " << j["task"].get<std::string>() << "\n"
            << "model     " << j["model_file"].get<std::string>() << "\n"
            << "dofs      nq " << j["nq"] << " nv " << j["nv"] << " (objects nq " << j["nq_o"]
            << " nv " << j["nv_o"] << ", robot " << j["nq_r"] << ")\n";
  for (const auto& o : j["objects"]) {
    std::cout << "object    " << o["body"].get<std::string>() << " (" << o["kind"].get<std::string>()
              << ", mass " << o["mass"] << " kg)\n";
  }
  for (const auto& r : j["robot_joints"]) {
    std::cout << "joint     " << r["name"].get<std::string>() << " K " << r["stiffness"];
    if (r["limited"].get<bool>()) std::cout << " range " << r["range"];
    std::cout << "\n";
  }
  std::cout << "bodies    " << j["bodies"].size() << "\n"
            << "q_start   " << j["q_start"] << "\n";
}

}  // namespace

void RegisterInfoCommand(CLI::App* app, int* exit_code) {
  auto* command = app->add_subcommand("info", "Print degrees of freedom, bodies and start contacts");
  auto args = std::make_shared<TaskArgs>();
  auto json = std::make_shared<bool>(false);
  AddTaskOptions(command, args.get());
  command->add_flag("--json", *json, "Print one JSON object");
  command->callback([args, json, exit_code]() {
    *exit_code = RunCommand([&]() {
      const auto model = LoadTaskModel(*args);
      const nlohmann::json j = DescribeModel(*model);
      if (*json) {
        std::cout << j.dump(2) << "\n";
      } else {
        PrintText(j);
      }
      return kExitSuccess;
    });
  });
}

}  // namespace contactplan::cli
