// contactplan/opt/sdpa_format.h
//
// Reader of the SDPA sparse format (`.dat-s`, the format of SDPLIB). An SDPA file describes a
// primal-dual pair of semidefinite programs,
//
//   (P)  minimize  cᵀx  subject to  X = Σ_{i=1..m} F_i x_i − F_0 ⪰ 0,
//   (D)  maximize  F_0 • Y  subject to  F_i • Y = c_i (i = 1..m),  Y ⪰ 0,
//
// with block-diagonal symmetric F_i. It is mapped onto ConicProblem (P = 0) with x = SDPA's x and
// s = svec(X):  column i of A is −svec(F_i) and b = −svec(F_0), so that s = b − A x. Diagonal
// blocks (negative sizes in the file) and blocks of size 1 become nonnegative rows, in block order;
// the other blocks become PSD cones, in block order. ConicProblem's dual variable y is then
// svec(Y): its dual objective −bᵀy equals F_0 • Y and its dual constraint Aᵀy + c = 0 reads
// F_i • Y = c_i. The objective of (P) is cᵀx, with no constant term.
//
// File layout (blank lines may appear anywhere):
//   - optional comment lines before the first number, each starting with `"` or `*`;
//   - m, the number of variables x_i;
//   - nblocks, the number of diagonal blocks;
//   - the nblocks block sizes on one line (negative: a diagonal block of that size);
//   - the m entries of c on one line;
//   - one line per matrix entry: `k b i j v` = entry (i, j) of block b of F_k is v (k in 0..m,
//     b in 1..nblocks, 1 ≤ i, j ≤ |size_b|). Either triangle may be given; (i, j) and (j, i) name
//     the same entry, so giving both is accepted only with equal values. Entries of diagonal blocks
//     must have i = j.
// On the four header lines the characters `{ } ( ) ,` separate numbers like white space, and a word
// starting with `=`, `"` or `*` starts a trailing annotation that is ignored (as in `2 =mDIM`).
// Anything else malformed (a truncated file, a wrong count, an index out of range, a repeated
// entry, an unparsable token, NaN or ±inf) is an io::InputError naming file, field and line.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "contactplan/opt/conic_problem.h"

namespace contactplan::opt {

struct SdpaProblem {
  ConicProblem conic;            // The mapped problem (see the file comment).
  std::vector<int> block_sizes;  // As in the file: negative for a diagonal block.
  std::vector<int> block_rows;   // First row of each block's rows in conic.b / s / y.

  int num_blocks() const { return static_cast<int>(block_sizes.size()); }

  // Unpacks a vector in the row space of `conic` (s or y) into the SDPA block matrices: smat of the
  // block's svec rows (off-diagonal entries divided by √2) for a PSD block, the diagonal matrix of
  // the block's rows for a diagonal or size-1 block. BlockMatrices(s) are the blocks of X (the
  // slack of (P)), BlockMatrices(y) those of Y (the variable of (D)).
  std::vector<Eigen::MatrixXd> BlockMatrices(const Eigen::VectorXd& v) const;
};

// Parses SDPA sparse text; `file` names the source in errors. Throws io::InputError.
SdpaProblem ParseSdpa(const std::string& text, const std::string& file);

// Reads and parses the file at `path`. Throws io::InputError (also when the file cannot be read).
SdpaProblem ReadSdpaFile(const std::string& path);

}  // namespace contactplan::opt
