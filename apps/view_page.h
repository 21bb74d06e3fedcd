// apps/view_page.h — the self-contained playback page of a result (docs/viewer.md): one HTML file
// holding the result JSON and the embedded viewer bundle (apps/viewer_bundle.h), drawn from the
// result alone (the scene is embedded in it, docs/result-format.md), with no network access.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace contactplan::cli {

// The result-format version the page reads.
constexpr int kPageResultVersion = 2;

// Throws io::InputError(file, field, expected) unless `result` is a contactplan result of version
// kPageResultVersion whose scene, frames and contacts the page can draw: every mesh geom names a
// mesh in scene.meshes, every frame has one pose per body of frames.bodies, object.body is one of
// them, and there is one contact list per predicted frame.
void CheckPageResult(const nlohmann::json& result, const std::string& file);

// The page: `result` inlined into a <script type="application/json"> (every '<' written as the
// JSON escape \u003c, so no "</script>" or "<!--" can end or alter the element), then the bundle.
std::string PageHtml(const nlohmann::json& result);

// Checks `result` (CheckPageResult, naming `file`) and writes PageHtml to `path` atomically.
void WritePage(const nlohmann::json& result, const std::string& file, const std::string& path);

}  // namespace contactplan::cli
