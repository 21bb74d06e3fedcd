// contactplan/opt/conic_json.h
//
// The JSON file format for ConicProblem (docs/conic-format.md):
//
//   minimize ½ xᵀPx + cᵀx  subject to  Ax + s = b,  s ∈ K,
//
//   {
//     "P": {"rows": [...], "cols": [...], "values": [...]},   upper triangle (row ≤ col); optional
//     "c": [...],                                             n numbers
//     "A": {"rows": [...], "cols": [...], "values": [...]},   m×n, 0-based triplets
//     "b": [...],                                             m numbers
//     "cones": {"zero": z, "nonnegative": l, "second_order": [...], "rotated": [...], "psd": [...]}
//   }
//
// Rows of A and b are ordered cone by cone as in ConeSpec (PSD cones in svec order, see
// conic_problem.h); the cones' rows must add up to m. Each (row, col) pair may appear once. Numbers
// must be finite, indices integers in range, and unknown or repeated keys are errors. Each error is
// an io::InputError naming the file, the line and the field as a path (`A.rows[3]`).
#pragma once

#include <string>

#include "contactplan/opt/conic_problem.h"

namespace contactplan::opt {

// Parses JSON text; `file` names the source in errors. Throws io::InputError.
ConicProblem ParseConicJson(const std::string& text, const std::string& file);

// Reads and parses the file at `path`. Throws io::InputError (also when the file cannot be read).
ConicProblem ReadConicJsonFile(const std::string& path);

// Formats `problem` in this format, one top-level field per line, numbers in shortest round-trip
// form (so ParseConicJson(FormatConicJson(p)) reproduces p exactly, explicit zeros included).
// Throws std::invalid_argument when `problem` is inconsistent: sizes of P, c, A, b and the cones
// disagree, P has an entry below the diagonal, or a number is not finite.
std::string FormatConicJson(const ConicProblem& problem);

}  // namespace contactplan::opt
