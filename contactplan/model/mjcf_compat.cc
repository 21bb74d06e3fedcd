#include "contactplan/model/mjcf_compat.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"
#include "contactplan/io/temporary_directory.h"

namespace contactplan::model {
namespace {

namespace fs = std::filesystem;
using io::InputError;

int LineOf(const std::string& text, size_t offset) {
  int line = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

// Returns `text` with every character of each <!-- … --> comment (an unterminated one runs to the
// end) replaced by a space, except newlines: offsets and line numbers stay those of `text`.
std::string BlankComments(std::string text) {
  for (size_t begin = text.find("<!--"); begin != std::string::npos;
       begin = text.find("<!--", begin)) {
    const size_t close = text.find("-->", begin + 4);
    const size_t end = close == std::string::npos ? text.size() : close + 3;
    for (size_t i = begin; i < end; ++i) text[i] = text[i] == '\n' ? '\n' : ' ';
    begin = end;
  }
  return text;
}

// mjuu_isabspath of MuJoCo 2.2.2.
bool IsAbsPath(const std::string& path) {
  return !path.empty() &&
         (path[0] == '/' || path[0] == '\\' || path.find(":/") != std::string::npos ||
          path.find(":\\") != std::string::npos);
}

// mjuu_getfiledir of MuJoCo 2.2.2: the directory of `file` with its trailing separator, or "".
std::string FileDir(const std::string& file) {
  const size_t last = file.find_last_of("/\\");
  return last == std::string::npos ? "" : file.substr(0, last + 1);
}

// Decodes the five predefined XML entities of an attribute value.
std::string XmlUnescape(const std::string& value) {
  static const std::pair<const char*, char> kEntities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (size_t i = 0; i < value.size();) {
    bool decoded = false;
    for (const auto& [entity, c] : kEntities) {
      if (value.compare(i, std::char_traits<char>::length(entity), entity) == 0) {
        out += c;
        i += std::char_traits<char>::length(entity);
        decoded = true;
        break;
      }
    }
    if (!decoded) out += value[i++];
  }
  return out;
}

std::string XmlEscape(const std::string& value) {
  std::string out;
  for (const char c : value) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The value of one attribute in a file's text: its offset, length and (still escaped) text.
struct Attribute {
  size_t offset;
  size_t length;
  std::string value;
};

// Returns the `name` attributes of the elements `tag` in `text` (comments blanked), in order.
std::vector<Attribute> FindAttributes(const std::string& text, const std::string& tag,
                                      const std::string& name) {
  const std::regex element("<" + tag + R"(\b[^>]*>)");
  const std::regex attribute(R"((^|\s))" + name + R"re(\s*=\s*("([^"]*)"|'([^']*)'))re");
  std::vector<Attribute> found;
  for (auto e = std::sregex_iterator(text.begin(), text.end(), element);
       e != std::sregex_iterator(); ++e) {
    const std::string tag_text = e->str();
    std::smatch a;
    if (!std::regex_search(tag_text, a, attribute)) continue;
    const int group = a[3].matched ? 3 : 4;
    found.push_back({static_cast<size_t>(e->position(0) + a.position(group)),
                     static_cast<size_t>(a.length(group)), a[group].str()});
  }
  return found;
}

// One MJCF file the model reaches: the main file or an <include>, in the order first reached.
struct Source {
  fs::path path;                                       // as MuJoCo opens it
  std::string text;                                    // comments blanked
  std::vector<Attribute> implicitfast;                 // <option integrator="implicitfast">
  std::vector<std::pair<Attribute, size_t>> includes;  // with the index of the included Source
};

// The main file and every file it includes, with the checks that reject unsupported constructs.
class SourceTree {
 public:
  SourceTree(const std::string& main_path, const std::string& field)
      : field_(field), include_dir_(FileDir(main_path)) {
    Add(main_path);
  }

  const std::vector<Source>& sources() const { return sources_; }

  // The directory MuJoCo resolves includes and relative meshdir/texturedir against, absolute and
  // with a trailing separator.
  std::string AbsoluteModelDir() const {
    if (IsAbsPath(include_dir_)) return include_dir_;
    std::string dir = (fs::current_path() / include_dir_).string();
    if (dir.back() != '/') dir += '/';
    return dir;
  }

 private:
  // Checks `path` and, recursively, its includes; returns its index in sources_. As in MuJoCo
  // 2.2.2, every <include file> (nested ones too) is the main file's directory string + `file`.
  size_t Add(const fs::path& path) {
    const fs::path key = fs::weakly_canonical(path);
    if (const auto it = index_.find(key); it != index_.end()) return it->second;
    const size_t index = sources_.size();
    index_.emplace(key, index);
    sources_.push_back({path, BlankComments(io::ReadFile(path.string())), {}, {}});
    const std::string text = sources_[index].text;
    for (const Attribute& a : FindAttributes(text, "option", "integrator"))
      if (a.value == "implicitfast") sources_[index].implicitfast.push_back(a);

    static const std::regex kDampratio(R"(\bdampratio\s*=)");
    static const std::regex kSizeMemory(R"(<size\b[^>]*\bmemory\s*=)");
    std::smatch match;
    if (std::regex_search(text, match, kDampratio)) {
      throw InputError(path.string(), field_,
                       "attribute 'dampratio' (actuator) is not supported by MuJoCo 2.2.2; use "
                       "<general biastype=\"affine\" gainprm=\"kp\" biasprm=\"0 -kp -kv\"/> with "
                       "kv = 2*dampratio*sqrt(kp*m), m the joint's inertia",
                       LineOf(text, match.position(0)));
    }
    if (std::regex_search(text, match, kSizeMemory)) {
      throw InputError(path.string(), field_,
                       "attribute 'memory' of <size> is not supported by MuJoCo 2.2.2; use nstack",
                       LineOf(text, match.position(0)));
    }
    for (const Attribute& file : FindAttributes(text, "include", "file")) {
      const fs::path included = include_dir_ + XmlUnescape(file.value);
      if (!fs::is_regular_file(included)) {
        throw InputError(path.string(), field_,
                         "<include file=\"" + file.value + "\"> not found: MuJoCo 2.2.2 reads '" +
                             included.string() + "' (includes are relative to the main file)",
                         LineOf(text, file.offset));
      }
      const size_t child = Add(included);
      sources_[index].includes.emplace_back(file, child);
    }
    return index;
  }

  std::string field_;
  std::string include_dir_;
  std::vector<Source> sources_;
  std::map<fs::path, size_t> index_;
};

// The name of the mapped copy of sources[index] inside the temporary directory.
std::string CopyName(const std::vector<Source>& sources, size_t index) {
  return std::to_string(index) + "_" + sources[index].path.filename().string();
}

// Returns the mapped copy of sources[index], to be loaded from the temporary directory holding
// every copy: implicitfast becomes implicit, each <include file> names the included file's copy,
// a relative compiler meshdir/texturedir is made absolute against `model_dir`, and the main file
// (index 0) starts with <compiler meshdir texturedir = model_dir>, so asset files resolve as from
// the original model file.
std::string MappedCopy(const std::vector<Source>& sources, size_t index,
                       const std::string& model_dir, const std::string& field) {
  const Source& source = sources[index];
  std::vector<std::pair<Attribute, std::string>> edits;  // attribute → replacement value
  for (const Attribute& a : source.implicitfast) edits.emplace_back(a, "implicit");
  for (const auto& [file, child] : source.includes)
    edits.emplace_back(file, XmlEscape(CopyName(sources, child)));
  for (const char* dir : {"meshdir", "texturedir"}) {
    for (const Attribute& a : FindAttributes(source.text, "compiler", dir))
      if (!IsAbsPath(a.value)) edits.emplace_back(a, XmlEscape(model_dir) + a.value);
  }
  if (index == 0) {
    static const std::regex kRoot(R"(<mujoco\b[^>]*>)");
    std::smatch root;
    if (!std::regex_search(source.text, root, kRoot) || root.str()[root.length() - 2] == '/') {
      throw InputError(source.path.string(), field,
                       "integrator=\"implicitfast\" cannot be mapped: the main file has no "
                       "<mujoco> element to hold the mapped <compiler>");
    }
    const size_t end = root.position(0) + root.length(0);
    const std::string value = XmlEscape(model_dir);
    edits.push_back(
        {{end, 0, ""}, "<compiler meshdir=\"" + value + "\" texturedir=\"" + value + "\"/>"});
  }
  std::sort(edits.begin(), edits.end(),
            [](const auto& a, const auto& b) { return a.first.offset > b.first.offset; });
  std::string text = source.text;
  for (const auto& [a, replacement] : edits) text.replace(a.offset, a.length, replacement);
  return text;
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

}  // namespace

mjModel* LoadMujocoModel(const std::string& path, const std::string& field) {
  if (!fs::is_regular_file(path)) throw InputError(path, field, "model file not found");
  const SourceTree tree(path, field);
  const std::vector<Source>& sources = tree.sources();
  const bool mapped = std::any_of(sources.begin(), sources.end(),
                                  [](const Source& s) { return !s.implicitfast.empty(); });
  if (!mapped) return LoadChecked(path, path, field);
  const std::string model_dir = tree.AbsoluteModelDir();
  const io::TemporaryDirectory temp("contactplan_mjcf_");
  for (size_t i = 0; i < sources.size(); ++i) {
    io::WriteFileAtomically((temp.path() / CopyName(sources, i)).string(),
                            MappedCopy(sources, i, model_dir, field));
  }
  return LoadChecked((temp.path() / CopyName(sources, 0)).string(), path, field);
}

}  // namespace contactplan::model
