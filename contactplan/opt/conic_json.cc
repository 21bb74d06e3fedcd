#include "contactplan/opt/conic_json.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"

namespace contactplan::opt {
namespace {

using nlohmann::json;

// One step of a field path: an object key, or an array element when index ≥ 0.
struct PathToken {
  std::string key;
  int64_t index = -1;

  bool operator==(const PathToken& other) const {
    return index == other.index && (index >= 0 || key == other.key);
  }
};
using Path = std::vector<PathToken>;

Path Child(Path path, std::string key) {
  path.push_back({std::move(key), -1});
  return path;
}

Path Element(Path path, int64_t index) {
  path.push_back({"", index});
  return path;
}

// "A.rows[3]".
std::string Display(const Path& path) {
  std::string text;
  for (const PathToken& token : path) {
    if (token.index >= 0) {
      text += "[" + std::to_string(token.index) + "]";
    } else {
      if (!text.empty()) text += ".";
      text += token.key;
    }
  }
  return text;
}

// A semantic error found after parsing; the line is looked up afterwards from the path.
struct FieldError {
  Path path;
  std::string expected;
};

// Line (1-based) of the last character before byte `offset` that is not white space.
int LineBefore(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  while (offset > 0 &&
         std::string_view(" \t\r\n").find(text[offset - 1]) != std::string_view::npos) {
    --offset;
  }
  if (offset > 0) --offset;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + offset, '\n'));
}

// An input iterator over the text that publishes how far the parser has read, so that SAX events
// can be placed on a line.
class CountingIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  CountingIterator(const char* position, const char** cursor)
      : position_(position), cursor_(cursor) {}

  reference operator*() const { return *position_; }
  CountingIterator& operator++() {
    *cursor_ = ++position_;
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator copy = *this;
    ++*this;
    return copy;
  }
  bool operator==(const CountingIterator& other) const { return position_ == other.position_; }
  bool operator!=(const CountingIterator& other) const { return position_ != other.position_; }

 private:
  const char* position_;
  const char** cursor_;
};

// SAX handler tracking the path of every event. With `root`, it builds the document and rejects
// repeated keys and syntax errors (as io::InputError with the line); with `target`, it stops at the
// first event on that path and records its line.
class TrackingSax : public nlohmann::json_sax<json> {
 public:
  TrackingSax(std::string_view text, const std::string& file, const char* const* cursor, json* root,
              const Path* target)
      : text_(text), file_(file), cursor_(cursor), root_(root), target_(target) {}

  int target_line() const { return target_line_; }

  bool null() override { return Scalar(nullptr); }
  bool boolean(bool value) override { return Scalar(value); }
  bool number_integer(number_integer_t value) override { return Scalar(value); }
  bool number_unsigned(number_unsigned_t value) override { return Scalar(value); }
  bool number_float(number_float_t value, const string_t&) override { return Scalar(value); }
  bool string(string_t& value) override { return Scalar(value); }
  bool binary(binary_t& value) override { return Scalar(json::binary(value)); }

  bool start_object(std::size_t) override { return Open(json::object(), /*array=*/false); }
  bool start_array(std::size_t) override { return Open(json::array(), /*array=*/true); }
  bool end_object() override { return Close(); }
  bool end_array() override { return Close(); }

  bool key(string_t& key) override {
    Frame& frame = frames_.back();
    frame.token.key = key;
    if (AtTarget()) return false;
    if (root_ != nullptr && !frame.keys.insert(key).second) {
      throw io::InputError(file_, Display(CurrentPath()), "expected each key once: repeated key",
                           CurrentLine());
    }
    return true;
  }

  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& error) override {
    std::string detail = error.what();
    const size_t tag_end = detail.find("] ");
    if (tag_end != std::string::npos) detail.erase(0, tag_end + 2);
    const size_t location_end = detail.find(": ");
    if (detail.rfind("parse error at line", 0) == 0 && location_end != std::string::npos) {
      detail.erase(0, location_end + 2);
    }
    const size_t offset = position > 0 ? position - 1 : 0;
    const int line = 1 + static_cast<int>(std::count(
                             text_.begin(), text_.begin() + std::min(offset, text_.size()), '\n'));
    throw io::InputError(file_, "", "expected valid JSON: " + detail, line);
  }

 private:
  struct Frame {
    bool array;
    PathToken token;             // The child being read.
    std::set<std::string> keys;  // Keys seen so far (objects, when building).
    json* container;             // The container being built (when building).
  };

  Path CurrentPath() const {
    Path path;
    path.reserve(frames_.size());
    for (const Frame& frame : frames_) path.push_back(frame.token);
    return path;
  }

  int CurrentLine() const {
    return LineBefore(text_, static_cast<size_t>(*cursor_ - text_.data()));
  }

  bool AtTarget() {
    if (target_ == nullptr || target_->size() != frames_.size()) return false;
    for (size_t k = 0; k < frames_.size(); ++k) {
      if (!(frames_[k].token == (*target_)[k])) return false;
    }
    target_line_ = CurrentLine();
    return true;
  }

  // Inserts `value` at the current position of the document and returns it.
  json* Insert(json value) {
    if (frames_.empty()) {
      *root_ = std::move(value);
      return root_;
    }
    Frame& frame = frames_.back();
    if (frame.array) {
      frame.container->push_back(std::move(value));
      return &frame.container->back();
    }
    json& slot = (*frame.container)[frame.token.key];
    slot = std::move(value);
    return &slot;
  }

  void Advance() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().token.index;
  }

  bool Scalar(json value) {
    if (AtTarget()) return false;
    if (root_ != nullptr) Insert(std::move(value));
    Advance();
    return true;
  }

  bool Open(json empty, bool array) {
    if (AtTarget()) return false;
    json* container = root_ != nullptr ? Insert(std::move(empty)) : nullptr;
    frames_.push_back({array, array ? PathToken{"", 0} : PathToken{}, {}, container});
    return true;
  }

  bool Close() {
    frames_.pop_back();
    Advance();
    return true;
  }

  std::string_view text_;
  const std::string& file_;
  const char* const* cursor_;
  json* root_;
  const Path* target_;
  std::vector<Frame> frames_;
  int target_line_ = -1;
};

json ParseDocument(const std::string& text, const std::string& file) {
  json root;
  const char* cursor = text.data();
  TrackingSax sax(text, file, &cursor, &root, nullptr);
  json::sax_parse(CountingIterator(text.data(), &cursor),
                  CountingIterator(text.data() + text.size(), &cursor), &sax);
  return root;
}

// Line of the key or value at `path` in valid JSON `text`; for a missing key, that of the closest
// enclosing value that exists; for the whole document (the empty path, which the first event
// matches), the line where its value starts.
int LocateLine(const std::string& text, const std::string& file, Path path) {
  for (;; path.pop_back()) {
    const char* cursor = text.data();
    TrackingSax sax(text, file, &cursor, nullptr, &path);
    json::sax_parse(CountingIterator(text.data(), &cursor),
                    CountingIterator(text.data() + text.size(), &cursor), &sax);
    if (sax.target_line() >= 0 || path.empty()) return sax.target_line();
  }
}

std::string Describe(const json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

void CheckKeys(const json& object, const Path& path, std::initializer_list<std::string_view> keys) {
  for (const auto& item : object.items()) {
    if (std::find(keys.begin(), keys.end(), item.key()) == keys.end()) {
      std::string list;
      for (std::string_view key : keys) list += (list.empty() ? "" : ", ") + std::string(key);
      throw FieldError{Child(path, item.key()), "unknown key: expected one of " + list};
    }
  }
}

const json& Required(const json& object, const Path& path, const std::string& key,
                     const std::string& what) {
  const auto it = object.find(key);
  if (it == object.end()) throw FieldError{Child(path, key), "missing (" + what + ")"};
  return *it;
}

const json& Array(const json& value, const Path& path) {
  if (!value.is_array()) throw FieldError{path, "expected an array, found " + Describe(value)};
  return value;
}

const json& Object(const json& value, const Path& path) {
  if (!value.is_object()) throw FieldError{path, "expected an object, found " + Describe(value)};
  return value;
}

double FiniteNumber(const json& value, const Path& path) {
  if (!value.is_number()) throw FieldError{path, "expected a number, found " + Describe(value)};
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw FieldError{path, "expected a finite number"};
  return x;
}

// An integer in [low, high]; `what` describes the range for the message.
int64_t Integer(const json& value, const Path& path, int64_t low, int64_t high,
                const std::string& what) {
  bool in_range = false;
  if (value.is_number_unsigned()) {
    const uint64_t u = value.get<uint64_t>();
    in_range = u <= static_cast<uint64_t>(high) && static_cast<int64_t>(u) >= low;
  } else if (value.is_number_integer()) {
    const int64_t i = value.get<int64_t>();
    in_range = i >= low && i <= high;
  }
  if (!in_range) throw FieldError{path, "expected " + what + ", found " + Describe(value)};
  return value.get<int64_t>();
}

Eigen::VectorXd Vector(const json& value, const Path& path) {
  Array(value, path);
  Eigen::VectorXd v(static_cast<Eigen::Index>(value.size()));
  for (size_t k = 0; k < value.size(); ++k) {
    v[static_cast<Eigen::Index>(k)] = FiniteNumber(value[k], Element(path, k));
  }
  return v;
}

constexpr int64_t kMaxDimension = std::numeric_limits<int>::max();

std::vector<int> Dimensions(const json& value, const Path& path, int64_t low) {
  Array(value, path);
  std::vector<int> dims;
  for (size_t k = 0; k < value.size(); ++k) {
    dims.push_back(static_cast<int>(Integer(value[k], Element(path, k), low, kMaxDimension,
                                            "an integer ≥ " + std::to_string(low))));
  }
  return dims;
}

ConeSpec Cones(const json& value, const Path& path, Eigen::Index m) {
  Object(value, path);
  CheckKeys(value, path, {"zero", "nonnegative", "second_order", "rotated", "psd"});
  ConeSpec cones;
  const auto count = [&](const char* key) {
    const auto it = value.find(key);
    if (it == value.end()) return 0;
    return static_cast<int>(
        Integer(*it, Child(path, key), 0, kMaxDimension, "a nonnegative integer"));
  };
  const auto dims = [&](const char* key, int64_t low) {
    const auto it = value.find(key);
    return it == value.end() ? std::vector<int>{} : Dimensions(*it, Child(path, key), low);
  };
  cones.zero = count("zero");
  cones.nonnegative = count("nonnegative");
  cones.second_order = dims("second_order", 1);
  cones.rotated = dims("rotated", 2);
  cones.psd = dims("psd", 1);
  int64_t rows = int64_t{cones.zero} + cones.nonnegative;
  for (int k : cones.second_order) rows += k;
  for (int k : cones.rotated) rows += k;
  for (int p : cones.psd) rows += int64_t{p} * (p + 1) / 2;
  if (rows != m) {
    throw FieldError{path, "expected cones with m = " + std::to_string(m) +
                               " rows in total (the length of b), found " + std::to_string(rows)};
  }
  return cones;
}

// Triplets {"rows", "cols", "values"} of a rows×cols matrix; `upper` requires row ≤ col.
Eigen::SparseMatrix<double> Triplets(const json& value, const Path& path, Eigen::Index rows,
                                     Eigen::Index cols, bool upper) {
  Object(value, path);
  CheckKeys(value, path, {"rows", "cols", "values"});
  const json& row_list = Array(Required(value, path, "rows", "row indices"), Child(path, "rows"));
  const json& col_list =
      Array(Required(value, path, "cols", "column indices"), Child(path, "cols"));
  const json& value_list = Array(Required(value, path, "values", "entries"), Child(path, "values"));
  if (col_list.size() != row_list.size() || value_list.size() != row_list.size()) {
    throw FieldError{path, "expected rows, cols and values of equal length, found " +
                               std::to_string(row_list.size()) + ", " +
                               std::to_string(col_list.size()) + " and " +
                               std::to_string(value_list.size())};
  }
  const size_t nnz = row_list.size();
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(nnz);
  std::vector<std::pair<std::pair<int, int>, size_t>> order;
  order.reserve(nnz);
  for (size_t k = 0; k < nnz; ++k) {
    const Path row_path = Element(Child(path, "rows"), k);
    const int row =
        static_cast<int>(Integer(row_list[k], row_path, 0, rows - 1,
                                 "an integer row index in [0, " + std::to_string(rows) + ")"));
    const int col =
        static_cast<int>(Integer(col_list[k], Element(Child(path, "cols"), k), 0, cols - 1,
                                 "an integer column index in [0, " + std::to_string(cols) + ")"));
    const double x = FiniteNumber(value_list[k], Element(Child(path, "values"), k));
    if (upper && row > col) {
      throw FieldError{row_path, "expected row ≤ col (the upper triangle), found row " +
                                     std::to_string(row) + " > col " + std::to_string(col)};
    }
    triplets.emplace_back(row, col, x);
    order.push_back({{row, col}, k});
  }
  std::sort(order.begin(), order.end());
  for (size_t k = 1; k < order.size(); ++k) {
    if (order[k].first == order[k - 1].first) {
      throw FieldError{Element(Child(path, "rows"), static_cast<int64_t>(order[k].second)),
                       "expected each (row, col) once: (" + std::to_string(order[k].first.first) +
                           ", " + std::to_string(order[k].first.second) +
                           ") is also given at index " + std::to_string(order[k - 1].second)};
    }
  }
  Eigen::SparseMatrix<double> matrix(rows, cols);
  matrix.setFromTriplets(triplets.begin(), triplets.end());
  return matrix;
}

ConicProblem FromDocument(const json& root) {
  const Path top;
  Object(root, top);
  CheckKeys(root, top, {"P", "c", "A", "b", "cones"});
  ConicProblem problem;
  problem.c = Vector(Required(root, top, "c", "the linear cost, n numbers"), {{"c"}});
  problem.b = Vector(Required(root, top, "b", "the right-hand side, m numbers"), {{"b"}});
  const Eigen::Index n = problem.c.size();
  const Eigen::Index m = problem.b.size();
  problem.cones = Cones(Required(root, top, "cones", "the cone sizes"), {{"cones"}}, m);
  problem.A = Triplets(Required(root, top, "A", "the constraint matrix"), {{"A"}}, m, n, false);
  const auto p = root.find("P");
  problem.P = p == root.end() ? Eigen::SparseMatrix<double>(n, n)
                              : Triplets(*p, {{"P"}}, n, n, /*upper=*/true);
  return problem;
}

json TripletsToJson(const Eigen::SparseMatrix<double>& matrix, bool upper, const char* name) {
  json rows = json::array(), cols = json::array(), values = json::array();
  for (Eigen::Index j = 0; j < matrix.outerSize(); ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(matrix, j); it; ++it) {
      if (upper && it.row() > it.col()) {
        throw std::invalid_argument(std::string(name) + " has an entry below the diagonal");
      }
      if (!std::isfinite(it.value())) {
        throw std::invalid_argument(std::string(name) + " has a non-finite entry");
      }
      rows.push_back(it.row());
      cols.push_back(it.col());
      values.push_back(it.value());
    }
  }
  return {{"rows", rows}, {"cols", cols}, {"values", values}};
}

json VectorToJson(const Eigen::VectorXd& v, const char* name) {
  if (!v.allFinite()) throw std::invalid_argument(std::string(name) + " has a non-finite entry");
  return json(std::vector<double>(v.data(), v.data() + v.size()));
}

}  // namespace

ConicProblem ParseConicJson(const std::string& text, const std::string& file) {
  const json root = ParseDocument(text, file);
  try {
    return FromDocument(root);
  } catch (const FieldError& error) {
    throw io::InputError(file, Display(error.path), error.expected,
                         LocateLine(text, file, error.path));
  }
}

ConicProblem ReadConicJsonFile(const std::string& path) {
  return ParseConicJson(io::ReadFile(path), path);
}

std::string FormatConicJson(const ConicProblem& problem) {
  const Eigen::Index n = problem.c.size();
  const Eigen::Index m = problem.b.size();
  if (problem.A.rows() != m || problem.A.cols() != n) {
    throw std::invalid_argument("A is " + std::to_string(problem.A.rows()) + "x" +
                                std::to_string(problem.A.cols()) + ", expected " +
                                std::to_string(m) + "x" + std::to_string(n));
  }
  if (problem.cones.rows() != m) {
    throw std::invalid_argument("the cones have " + std::to_string(problem.cones.rows()) +
                                " rows, b has " + std::to_string(m));
  }
  const bool has_p = problem.P.nonZeros() > 0;
  if (has_p && (problem.P.rows() != n || problem.P.cols() != n)) {
    throw std::invalid_argument("P is " + std::to_string(problem.P.rows()) + "x" +
                                std::to_string(problem.P.cols()) + ", expected " +
                                std::to_string(n) + "x" + std::to_string(n));
  }
  const ConeSpec& k = problem.cones;
  const json cones = {{"zero", k.zero},
                      {"nonnegative", k.nonnegative},
                      {"second_order", k.second_order},
                      {"rotated", k.rotated},
                      {"psd", k.psd}};
  const Eigen::SparseMatrix<double> empty(n, n);
  std::string text = "{\n";
  text += "  \"P\": " + TripletsToJson(has_p ? problem.P : empty, true, "P").dump() + ",\n";
  text += "  \"c\": " + VectorToJson(problem.c, "c").dump() + ",\n";
  text += "  \"A\": " + TripletsToJson(problem.A, false, "A").dump() + ",\n";
  text += "  \"b\": " + VectorToJson(problem.b, "b").dump() + ",\n";
  text += "  \"cones\": " + cones.dump() + "\n}\n";
  return text;
}

}  // namespace contactplan::opt
