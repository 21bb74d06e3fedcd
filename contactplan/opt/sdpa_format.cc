#include "contactplan/opt/sdpa_format.h"

#include <Eigen/SparseCore>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <new>
#include <string_view>
#include <utility>

#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"

namespace contactplan::opt {
namespace {

using io::InputError;

constexpr double kSqrt2 = 1.41421356237309504880;

struct Line {
  int number;  // 1-based.
  std::string_view text;
};

std::vector<Line> SplitLines(std::string_view text) {
  std::vector<Line> lines;
  int number = 1;
  while (!text.empty()) {
    const size_t end = text.find('\n');
    lines.push_back({number++, text.substr(0, end)});
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return lines;
}

bool IsSpace(char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\v' || ch == '\f'; }

bool IsHeaderSeparator(char ch) {
  return IsSpace(ch) || ch == '{' || ch == '}' || ch == '(' || ch == ')' || ch == ',';
}

// Splits `line` into words. On header lines, `{ } ( ) ,` also separate words, and a word
// starting with `=`, `"` or `*` ends the line (a trailing annotation).
std::vector<std::string_view> Words(std::string_view line, bool header) {
  std::vector<std::string_view> words;
  size_t pos = 0;
  while (pos < line.size()) {
    const auto separator = [&](char ch) { return header ? IsHeaderSeparator(ch) : IsSpace(ch); };
    while (pos < line.size() && separator(line[pos])) ++pos;
    if (pos == line.size()) break;
    if (header && (line[pos] == '=' || line[pos] == '"' || line[pos] == '*')) break;
    const size_t begin = pos;
    while (pos < line.size() && !separator(line[pos])) ++pos;
    words.push_back(line.substr(begin, pos - begin));
  }
  return words;
}

bool IsBlank(std::string_view line) {
  for (char ch : line) {
    if (!IsSpace(ch)) return false;
  }
  return true;
}

// Strips one leading '+' (which std::from_chars does not accept) unless a sign follows it.
std::string_view StripPlus(std::string_view word) {
  if (word.size() > 1 && word[0] == '+' && word[1] != '-' && word[1] != '+') word.remove_prefix(1);
  return word;
}

bool ParseInt(std::string_view word, int64_t* value) {
  word = StripPlus(word);
  const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), *value);
  return error == std::errc() && end == word.data() + word.size();
}

bool ParseFiniteDouble(std::string_view word, double* value) {
  word = StripPlus(word);
  const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), *value);
  return error == std::errc() && end == word.data() + word.size() && std::isfinite(*value);
}

std::string Quoted(std::string_view word) { return "'" + std::string(word) + "'"; }

// Shortest text that reads back as `value`.
std::string FormatNumber(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

class SdpaParser {
 public:
  SdpaParser(std::string_view text, std::string file)
      : lines_(SplitLines(text)), file_(std::move(file)) {}

  SdpaProblem Parse() {
    SkipLeadingComments();
    const int m = ParseCount("m", "the number of variables m");
    const int num_blocks = ParseCount("nblocks", "the number of blocks");
    const int block_sizes_line = ParseBlockSizes(num_blocks);
    const Eigen::VectorXd c = ParseObjective(m);
    ParseEntries(m);
    try {
      return Assemble(c);
    } catch (const std::bad_alloc&) {
      Fail("block_sizes",
           "blocks that fit in memory: the " + std::to_string(rows_) +
               " cone rows they need (and A's columns) could not be allocated",
           block_sizes_line);
    }
  }

 private:
  struct Entry {
    int matrix;  // 0..m.
    int block;   // 0-based.
    int row;     // 0-based, row ≥ col after symmetrization.
    int col;
    double value;
    bool swapped;  // The file gave (col, row).
    int line;
  };

  [[noreturn]] void Fail(const std::string& field, const std::string& expected, int line) const {
    throw InputError(file_, field, expected, line);
  }

  int EndOfFileLine() const { return lines_.empty() ? 1 : lines_.back().number; }

  void SkipLeadingComments() {
    while (next_ < lines_.size()) {
      const std::string_view text = lines_[next_].text;
      const size_t first = text.find_first_not_of(" \t\r\v\f");
      if (first != std::string_view::npos && text[first] != '"' && text[first] != '*') break;
      ++next_;
    }
  }

  // Returns the next non-blank line's words, or fails naming `field` at end of file.
  std::vector<std::string_view> NextHeaderLine(const std::string& field, const std::string& what,
                                               int* line_number) {
    while (next_ < lines_.size() && IsBlank(lines_[next_].text)) ++next_;
    if (next_ == lines_.size()) {
      Fail(field, "unexpected end of file: expected " + what, EndOfFileLine());
    }
    const Line& line = lines_[next_++];
    *line_number = line.number;
    return Words(line.text, /*header=*/true);
  }

  // A line holding one positive integer.
  int ParseCount(const std::string& field, const std::string& what) {
    int line = 0;
    const auto words = NextHeaderLine(field, what, &line);
    int64_t value = 0;
    if (words.empty() || !ParseInt(words[0], &value) || value <= 0 ||
        value > std::numeric_limits<int>::max()) {
      Fail(field,
           "expected a positive integer (" + what + "), found " +
               (words.empty() ? std::string("nothing") : Quoted(words[0])),
           line);
    }
    if (words.size() > 1) {
      Fail(field, "expected only " + what + " on this line, found also " + Quoted(words[1]), line);
    }
    return static_cast<int>(value);
  }

  // Returns the line of the block sizes.
  int ParseBlockSizes(int num_blocks) {
    int line = 0;
    const auto words = NextHeaderLine("block_sizes", "the block sizes", &line);
    if (static_cast<int64_t>(words.size()) != num_blocks) {
      Fail("block_sizes",
           "expected nblocks = " + std::to_string(num_blocks) +
               " block sizes on this line, found " + std::to_string(words.size()),
           line);
    }
    int64_t total_rows = 0;
    block_sizes_.reserve(words.size());
    for (size_t k = 0; k < words.size(); ++k) {
      int64_t size = 0;
      const std::string field = "block_sizes[" + std::to_string(k + 1) + "]";
      if (!ParseInt(words[k], &size) || size == 0) {
        Fail(field, "expected a nonzero integer, found " + Quoted(words[k]), line);
      }
      if (size < -int64_t{std::numeric_limits<int>::max()} ||
          size > std::numeric_limits<int>::max()) {
        Fail(field, "block too large: its side must fit in 31 bits, found " + Quoted(words[k]),
             line);
      }
      const int64_t p = size < 0 ? -size : size;
      total_rows += size < 0 ? p : p * (p + 1) / 2;
      if (p > std::numeric_limits<int>::max() / 2 || total_rows > std::numeric_limits<int>::max()) {
        Fail(field, "block too large: the blocks would need more than 2^31 rows", line);
      }
      block_sizes_.push_back(static_cast<int>(size));
    }
    rows_ = total_rows;
    return line;
  }

  Eigen::VectorXd ParseObjective(int m) {
    int line = 0;
    const auto words = NextHeaderLine("c", "the objective vector c", &line);
    if (static_cast<int64_t>(words.size()) != m) {
      Fail("c",
           "expected m = " + std::to_string(m) + " objective coefficients on this line, found " +
               std::to_string(words.size()),
           line);
    }
    Eigen::VectorXd c(m);
    for (int i = 0; i < m; ++i) {
      if (!ParseFiniteDouble(words[i], &c[i])) {
        Fail("c[" + std::to_string(i + 1) + "]",
             "expected a finite number, found " + Quoted(words[i]), line);
      }
    }
    return c;
  }

  int ParseIndex(std::string_view word, const std::string& field, int64_t low, int64_t high,
                 const std::string& range, int line) const {
    int64_t value = 0;
    if (!ParseInt(word, &value)) Fail(field, "expected an integer, found " + Quoted(word), line);
    if (value < low || value > high) {
      Fail(field, "index " + std::string(word) + " out of range: expected " + range, line);
    }
    return static_cast<int>(value);
  }

  void ParseEntries(int m) {
    const int num_blocks = static_cast<int>(block_sizes_.size());
    for (; next_ < lines_.size(); ++next_) {
      const Line& line = lines_[next_];
      const auto words = Words(line.text, /*header=*/false);
      if (words.empty()) continue;
      if (words.size() != 5) {
        Fail("entry",
             "expected 5 fields 'matrix block i j value', found " + std::to_string(words.size()),
             line.number);
      }
      Entry entry{};
      entry.line = line.number;
      entry.matrix =
          ParseIndex(words[0], "entry.matrix", 0, m, "0.." + std::to_string(m), line.number);
      entry.block = ParseIndex(words[1], "entry.block", 1, num_blocks,
                               "1.." + std::to_string(num_blocks), line.number) -
                    1;
      const int size = block_sizes_[entry.block];
      const int side = size < 0 ? -size : size;
      const std::string range = "1.." + std::to_string(side) + " (block " +
                                std::to_string(entry.block + 1) + " has size " +
                                std::to_string(size) + ")";
      const int i = ParseIndex(words[2], "entry.i", 1, side, range, line.number) - 1;
      const int j = ParseIndex(words[3], "entry.j", 1, side, range, line.number) - 1;
      if (!ParseFiniteDouble(words[4], &entry.value)) {
        Fail("entry.value", "expected a finite number, found " + Quoted(words[4]), line.number);
      }
      if (size < 0 && i != j) {
        Fail("entry.j",
             "block " + std::to_string(entry.block + 1) +
                 " is diagonal: expected i = j, found i = " + std::to_string(i + 1) +
                 ", j = " + std::to_string(j + 1),
             line.number);
      }
      entry.row = std::max(i, j);
      entry.col = std::min(i, j);
      entry.swapped = i < j;
      AddEntry(entry);
    }
  }

  // An off-diagonal entry may be given once as (i, j) and once as its mirror (j, i), with equal
  // values; any other repeat is an error.
  void AddEntry(const Entry& entry) {
    const std::array<int, 4> key = {entry.matrix, entry.block, entry.row, entry.col};
    const auto [it, inserted] = index_.emplace(key, Seen{entries_.size(), {-1, -1}});
    Seen& seen = it->second;
    int& line_of_orientation = seen.line[entry.swapped ? 1 : 0];
    if (inserted) {
      line_of_orientation = entry.line;
      entries_.push_back(entry);
      return;
    }
    const Entry& first = entries_[seen.entry];
    const std::string where =
        "F" + std::to_string(entry.matrix) + " block " + std::to_string(entry.block + 1) +
        " entry (" + std::to_string(first.row + 1) + ", " + std::to_string(first.col + 1) + ")";
    if (line_of_orientation >= 0) {
      Fail("entry",
           where + " given twice (first on line " + std::to_string(line_of_orientation) + ")",
           entry.line);
    }
    line_of_orientation = entry.line;
    if (first.value != entry.value) {
      Fail("entry",
           "non-symmetric matrix: " + where + " and its mirror differ (" +
               FormatNumber(first.value) + " on line " + std::to_string(first.line) + ", " +
               FormatNumber(entry.value) + " here)",
           entry.line);
    }
  }

  SdpaProblem Assemble(const Eigen::VectorXd& c) {
    SdpaProblem sdpa;
    sdpa.block_sizes = block_sizes_;
    sdpa.block_rows.resize(block_sizes_.size());
    ConeSpec& cones = sdpa.conic.cones;
    int row = 0;
    for (size_t k = 0; k < block_sizes_.size(); ++k) {
      if (block_sizes_[k] < 0 || block_sizes_[k] == 1) {
        sdpa.block_rows[k] = row;
        row += std::abs(block_sizes_[k]);
      }
    }
    cones.nonnegative = row;
    for (size_t k = 0; k < block_sizes_.size(); ++k) {
      const int p = block_sizes_[k];
      if (p > 1) {
        sdpa.block_rows[k] = row;
        row += static_cast<int>(int64_t{p} * (p + 1) / 2);
        cones.psd.push_back(p);
      }
    }

    const int m = static_cast<int>(c.size());
    sdpa.conic.c = c;
    sdpa.conic.b = Eigen::VectorXd::Zero(row);
    sdpa.conic.P.resize(m, m);
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(entries_.size());
    for (const Entry& e : entries_) {
      if (e.value == 0.0) continue;
      const int p = block_sizes_[e.block];
      int r = sdpa.block_rows[e.block];
      if (p < 0 || p == 1) {
        r += e.row;
      } else {
        r += static_cast<int>(int64_t{e.col} * p - int64_t{e.col} * (e.col - 1) / 2 +
                              (e.row - e.col));
      }
      const double value = -(e.row == e.col ? 1.0 : kSqrt2) * e.value;
      if (e.matrix == 0) {
        sdpa.conic.b[r] = value;
      } else {
        triplets.emplace_back(r, e.matrix - 1, value);
      }
    }
    sdpa.conic.A.resize(row, m);
    sdpa.conic.A.setFromTriplets(triplets.begin(), triplets.end());
    return sdpa;
  }

  std::vector<Line> lines_;
  std::string file_;
  size_t next_ = 0;
  std::vector<int> block_sizes_;
  std::vector<Entry> entries_;
  struct Seen {
    size_t entry;  // Index into entries_ of the first occurrence.
    int line[2];   // Line of the (i, j) and of the mirrored (j, i) occurrence; −1: none yet.
  };
  std::map<std::array<int, 4>, Seen> index_;
  int64_t rows_ = 0;  // Cone rows the blocks need.
};

}  // namespace

std::vector<Eigen::MatrixXd> SdpaProblem::BlockMatrices(const Eigen::VectorXd& v) const {
  std::vector<Eigen::MatrixXd> blocks;
  blocks.reserve(block_sizes.size());
  for (size_t k = 0; k < block_sizes.size(); ++k) {
    const int p = std::abs(block_sizes[k]);
    const int first = block_rows[k];
    Eigen::MatrixXd block = Eigen::MatrixXd::Zero(p, p);
    if (block_sizes[k] < 0 || p == 1) {
      block.diagonal() = v.segment(first, p);
    } else {
      int r = first;
      for (int j = 0; j < p; ++j) {
        block(j, j) = v[r++];
        for (int i = j + 1; i < p; ++i) {
          block(i, j) = block(j, i) = v[r++] / kSqrt2;
        }
      }
    }
    blocks.push_back(std::move(block));
  }
  return blocks;
}

SdpaProblem ParseSdpa(const std::string& text, const std::string& file) {
  return SdpaParser(text, file).Parse();
}

SdpaProblem ReadSdpaFile(const std::string& path) { return ParseSdpa(io::ReadFile(path), path); }

}  // namespace contactplan::opt
