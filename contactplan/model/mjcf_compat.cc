#include "contactplan/model/mjcf_compat.h"

#include <unistd.h>

#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>

#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"

namespace contactplan::model {
namespace {

namespace fs = std::filesystem;
using io::InputError;

int LineOf(const std::string& text, size_t offset) {
  int line = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

// Checks `file` (and, recursively, its includes) and fills `rewritten` with mapped texts keyed by
// path relative to `root_dir`.
void ScanFile(const fs::path& root_dir, const fs::path& file, const std::string& field,
              std::set<fs::path>* visited, std::map<fs::path, std::string>* rewritten) {
  const fs::path canonical = fs::weakly_canonical(file);
  if (!visited->insert(canonical).second) return;
  std::string text = io::ReadFile(file.string());

  static const std::regex kDampratio(R"(\bdampratio\s*=)");
  static const std::regex kSizeMemory(R"(<size\b[^>]*\bmemory\s*=)");
  static const std::regex kImplicitFast(R"(integrator\s*=\s*["']implicitfast["'])");
  static const std::regex kInclude(R"(<include\s+[^>]*file\s*=\s*["']([^"']+)["'])");
  std::smatch match;
  if (std::regex_search(text, match, kDampratio)) {
    throw InputError(file.string(), field,
                     "attribute 'dampratio' (actuator) is not supported by MuJoCo 2.2.2; give kv",
                     LineOf(text, match.position(0)));
  }
  if (std::regex_search(text, match, kSizeMemory)) {
    throw InputError(file.string(), field,
                     "attribute 'memory' of <size> is not supported by MuJoCo 2.2.2; use nstack",
                     LineOf(text, match.position(0)));
  }
  if (std::regex_search(text, kImplicitFast)) {
    const std::string mapped = std::regex_replace(text, kImplicitFast, "integrator=\"implicit\"");
    (*rewritten)[fs::relative(canonical, fs::weakly_canonical(root_dir))] = mapped;
  }
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kInclude);
       it != std::sregex_iterator(); ++it) {
    const fs::path included = root_dir / (*it)[1].str();
    if (!fs::exists(included)) {
      throw InputError(file.string(), field, "<include file=\"" + (*it)[1].str() + "\"> not found",
                       LineOf(text, it->position(0)));
    }
    ScanFile(root_dir, included, field, visited, rewritten);
  }
}

mjModel* LoadChecked(const std::string& path, const std::string& reported_path,
                     const std::string& field) {
  char error[1024] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (m == nullptr) {
    std::string message = error;
    while (!message.empty() && (message.back() == '\n' || message.back() == ' '))
      message.pop_back();
    for (char& c : message) c = c == '\n' ? ' ' : c;
    throw InputError(reported_path, field, "MuJoCo could not load the model: " + message);
  }
  return m;
}

// A temporary directory mirroring `source_dir` by symbolic links, with some files replaced.
class MirrorDir {
 public:
  MirrorDir(const fs::path& source_dir, const std::map<fs::path, std::string>& replaced) {
    std::string pattern = (fs::temp_directory_path() / "contactplan_mjcf_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr)
      throw std::runtime_error("cannot create a temporary directory");
    dir_ = pattern;
    std::set<fs::path> top_level_replaced;
    for (const auto& [rel, text] : replaced) top_level_replaced.insert(*rel.begin());
    for (const auto& entry : fs::directory_iterator(source_dir)) {
      const fs::path name = entry.path().filename();
      if (top_level_replaced.count(name) && fs::is_directory(entry.path())) {
        throw std::runtime_error("included files in subdirectories cannot be mapped: " +
                                 name.string());
      }
      if (!top_level_replaced.count(name))
        fs::create_symlink(fs::absolute(entry.path()), dir_ / name);
    }
    for (const auto& [rel, text] : replaced) io::WriteFileAtomically((dir_ / rel).string(), text);
  }
  ~MirrorDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

}  // namespace

mjModel* LoadMujocoModel(const std::string& path, const std::string& field) {
  const fs::path file(path);
  if (!fs::is_regular_file(file)) throw InputError(path, field, "model file not found");
  const fs::path root_dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::set<fs::path> visited;
  std::map<fs::path, std::string> rewritten;
  ScanFile(root_dir, file, field, &visited, &rewritten);
  if (rewritten.empty()) return LoadChecked(path, path, field);
  const MirrorDir mirror(root_dir, rewritten);
  return LoadChecked((mirror.dir() / file.filename()).string(), path, field);
}

}  // namespace contactplan::model
