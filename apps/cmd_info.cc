#include "apps/cmd_info.h"

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/cli_common.h"
#include "contactplan/contact/contact_query.h"
#include "contactplan/io/json_eigen.h"

namespace contactplan::cli {
namespace {

nlohmann::json DescribeModel(const std::shared_ptr<const model::Model>& model_ptr) {
  const model::Model& model = *model_ptr;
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
  j["q_start"] = io::ToJson(model.q_start());

  const contact::ContactQuery query(model_ptr);
  model::Data data(model_ptr);
  contact::ContactSet contacts;
  query.Compute(&data, &contacts, false);
  j["detection_distance"] = query.detection_distance();
  j["candidate_pairs"] = query.candidate_pairs().size();
  j["contacts"] = nlohmann::json::array();
  for (const contact::Contact& c : contacts) {
    const char* a = mj_id2name(m, mjOBJ_GEOM, c.geom_a);
    const char* b = mj_id2name(m, mjOBJ_GEOM, c.geom_b);
    j["contacts"].push_back({{"geom_a", a ? a : "#" + std::to_string(c.geom_a)},
                             {"geom_b", b ? b : "#" + std::to_string(c.geom_b)},
                             {"category", contact::PairCategoryName(c.category)},
                             {"phi", c.phi},
                             {"mu", c.mu}});
  }
  return j;
}

void PrintText(const nlohmann::json& j) {
  std::cout << "task      " << j["task"].get<std::string>() << "\n"
            << "model     " << j["model_file"].get<std::string>() << "\n"
            << "dofs      nq " << j["nq"] << " nv " << j["nv"] << " (objects nq " << j["nq_o"]
            << " nv " << j["nv_o"] << ", robot " << j["nq_r"] << ")\n";
  for (const auto& o : j["objects"]) {
    std::cout << "object    " << o["body"].get<std::string>() << " ("
              << o["kind"].get<std::string>() << ", mass " << o["mass"] << " kg)\n";
  }
  for (const auto& r : j["robot_joints"]) {
    std::cout << "joint     " << r["name"].get<std::string>() << " K " << r["stiffness"];
    if (r["limited"].get<bool>()) std::cout << " range " << r["range"];
    std::cout << "\n";
  }
  std::cout << "bodies    " << j["bodies"].size() << "\n"
            << "q_start   " << j["q_start"] << "\n"
            << "contacts  " << j["contacts"].size() << " within delta " << j["detection_distance"]
            << " m (" << j["candidate_pairs"] << " candidate pairs)\n";
  for (const auto& c : j["contacts"]) {
    std::cout << "  " << c["geom_a"].get<std::string>() << " - " << c["geom_b"].get<std::string>()
              << "  phi " << c["phi"] << "  mu " << c["mu"] << "  ("
              << c["category"].get<std::string>() << ")\n";
  }
}

}  // namespace

void RegisterInfoCommand(CLI::App* app, int* exit_code) {
  auto* command =
      app->add_subcommand("info", "Print degrees of freedom, bodies and start contacts");
  auto args = std::make_shared<TaskArgs>();
  auto json = std::make_shared<bool>(false);
  AddTaskOptions(command, args.get());
  command->add_flag("--json", *json, "Print one JSON object");
  command->callback([args, json, exit_code]() {
    *exit_code = RunCommand([&]() {
      const auto model = LoadTaskModel(*args);
      const nlohmann::json j = DescribeModel(model);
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
