#include "apps/view_page.h"

#include <algorithm>
#include <string_view>

#include "apps/viewer_bundle.h"
#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"

namespace contactplan::cli {
namespace {

using io::InputError;
using nlohmann::json;

const json& Field(const json& parent, const std::string& key, json::value_t type,
                  const std::string& path, const std::string& file) {
  const auto it = parent.find(key);
  if (it == parent.end()) throw InputError(file, path + key, "present");
  const bool number = type == json::value_t::number_float;
  if (number ? !it->is_number() : it->type() != type) {
    throw InputError(file, path + key, std::string("a JSON ") + json(type).type_name());
  }
  return *it;
}

void CheckPoses(const json& frames, const std::string& list, size_t num_bodies,
                const std::string& file) {
  const json& entries = Field(frames, list, json::value_t::array, "frames.", file);
  for (size_t k = 0; k < entries.size(); ++k) {
    const std::string path = "frames." + list + "[" + std::to_string(k) + "].";
    Field(entries[k], "t", json::value_t::number_float, path, file);
    const json& poses = Field(entries[k], "poses", json::value_t::array, path, file);
    if (poses.size() != num_bodies) {
      throw InputError(file, path + "poses",
                       std::to_string(num_bodies) + " poses (one per frames.bodies entry), got " +
                           std::to_string(poses.size()));
    }
    for (const json& pose : poses) {
      if (!pose.is_array() || pose.size() != 7) {
        throw InputError(file, path + "poses", "[x, y, z, qw, qx, qy, qz] per body");
      }
    }
  }
}

}  // namespace

void CheckPageResult(const json& result, const std::string& file) {
  if (!result.is_object()) throw InputError(file, "", "a JSON object (a contactplan result)");
  const auto format = result.find("format");
  if (format == result.end() || !format->is_string() || *format != "contactplan.result") {
    throw InputError(file, "format", "\"contactplan.result\"");
  }
  if (result.contains("task") && !result.at("task").is_string()) {
    throw InputError(file, "task", "a string (the task's name)");
  }
  const json& version = Field(result, "version", json::value_t::number_float, "", file);
  if (version != kPageResultVersion) {
    throw InputError(file, "version",
                     "result format version " + std::to_string(kPageResultVersion) + ", got " +
                         version.dump() + " (re-run `contactplan plan` to write this version)");
  }
  const json& scene = Field(result, "scene", json::value_t::object, "", file);
  const json& geoms = Field(scene, "geoms", json::value_t::array, "scene.", file);
  const json& meshes = Field(scene, "meshes", json::value_t::array, "scene.", file);
  for (size_t g = 0; g < geoms.size(); ++g) {
    const std::string path = "scene.geoms[" + std::to_string(g) + "].";
    if (Field(geoms[g], "type", json::value_t::string, path, file) != "mesh") continue;
    const json& mesh = Field(geoms[g], "mesh", json::value_t::number_float, path, file);
    if (!mesh.is_number_integer() || mesh.get<long long>() < 0 ||
        mesh.get<long long>() >= static_cast<long long>(meshes.size())) {
      throw InputError(file, path + "mesh",
                       "the index of a mesh in scene.meshes (" + std::to_string(meshes.size()) +
                           " meshes), got " + mesh.dump());
    }
  }
  const json& frames = Field(result, "frames", json::value_t::object, "", file);
  const json& bodies = Field(frames, "bodies", json::value_t::array, "frames.", file);
  CheckPoses(frames, "predicted", bodies.size(), file);
  CheckPoses(frames, "executed", bodies.size(), file);
  const size_t num_frames = frames["predicted"].size();
  if (num_frames == 0) throw InputError(file, "frames.predicted", "at least one frame");
  const json& object = Field(result, "object", json::value_t::object, "", file);
  const json& body = Field(object, "body", json::value_t::string, "object.", file);
  if (std::find(bodies.begin(), bodies.end(), body) == bodies.end()) {
    throw InputError(file, "object.body", "one of frames.bodies, got " + body.dump());
  }
  const json& contacts = Field(result, "contacts", json::value_t::array, "", file);
  if (contacts.size() != num_frames) {
    throw InputError(file, "contacts",
                     std::to_string(num_frames) + " entries (one per predicted frame), got " +
                         std::to_string(contacts.size()));
  }
}

std::string PageHtml(const json& result) {
  const std::string data = result.dump();
  std::string escaped;
  escaped.reserve(data.size());
  for (const char c : data) {
    if (c == '<') {
      escaped += "\\u003c";  // '<' occurs only inside JSON strings, where \u003c is the same text.
    } else {
      escaped += c;
    }
  }
  const std::string task = result.value("task", "plan");
  std::string title;
  for (const char c : task) title += (c == '<' || c == '&') ? '_' : c;
  const std::string_view style = ViewerStyle();
  const std::string_view script = ViewerScript();
  std::string html;
  html.reserve(escaped.size() + style.size() + script.size() + 512);
  html += "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>contactplan: " + title + "</title>\n<style>\n";
  html += style;
  html += "</style>\n</head>\n<body>\n<div id=\"app\"></div>\n";
  html += "<script type=\"application/json\" id=\"contactplan-result\">";
  html += escaped;
  html += "</script>\n<script>\n";
  html += script;
  html += "</script>\n</body>\n</html>\n";
  return html;
}

void WritePage(const json& result, const std::string& file, const std::string& path) {
  CheckPageResult(result, file);
  io::WriteFileAtomically(path, PageHtml(result));
}

}  // namespace contactplan::cli
