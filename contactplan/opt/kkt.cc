#include "contactplan/opt/kkt.h"

#include <cholmod.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace contactplan::opt {
namespace {

// Rows [first, last) of A by row: row first + r holds (col[k], A's value index val[k]) for
// ptr[r] ≤ k < ptr[r + 1], columns increasing.
void RowsOf(const Eigen::SparseMatrix<double>& A, int first, int last, std::vector<int>* ptr,
            std::vector<int>* col, std::vector<int>* val) {
  ptr->assign(last - first + 1, 0);
  for (int k = 0; k < A.nonZeros(); ++k) {
    const int i = A.innerIndexPtr()[k];
    if (i >= first && i < last) ++(*ptr)[i - first + 1];
  }
  for (size_t i = 1; i < ptr->size(); ++i) (*ptr)[i] += (*ptr)[i - 1];
  col->assign(ptr->back(), 0);
  val->assign(ptr->back(), 0);
  std::vector<int> fill(ptr->begin(), ptr->end() - 1);
  for (int j = 0; j < A.cols(); ++j) {
    for (int k = A.outerIndexPtr()[j]; k < A.outerIndexPtr()[j + 1]; ++k) {
      const int i = A.innerIndexPtr()[k];
      if (i < first || i >= last) continue;
      (*col)[fill[i - first]] = j;
      (*val)[fill[i - first]++] = k;
    }
  }
}

}  // namespace

void DenseKkt::Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                       const ConeSet& cones) {
  n_ = static_cast<int>(A.cols());
  m_ = static_cast<int>(A.rows());
  m0_ = cones.zero_rows();
  G_.setZero(m_ - m0_, n_);
  L_.setZero(n_ + m0_, n_ + m0_);
  d_.setZero(n_ + m0_);
  diag_.setZero(n_);
  t_.setZero(m_);
  u_.setZero(m_);
  rhs_.setZero(n_ + m0_);
}

void DenseKkt::Assemble(const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
                        double delta) {
  const int mi = m_ - m0_;
  auto L11 = L_.topLeftCorner(n_, n_);
  L11.triangularView<Eigen::Lower>() = Pd;
  L11.diagonal().array() += delta;
  if (mi > 0) {
    cones.ScaleRowsWinvT(Ad, &G_);
    // (GᵀG)(j:n, j) = G(:, j:n)ᵀ G(:, j), one matrix-vector product per column. Against a rank
    // update on this machine: 25% faster at n = 22, m = 60 (CQDC steps), up to 4× at n = m = 200,
    // 20% slower only with m ≪ n (n = 390, m = 10).
    for (int j = 0; j < n_; ++j) {
      L11.col(j).tail(n_ - j).noalias() += G_.rightCols(n_ - j).transpose() * G_.col(j);
    }
  }
  if (m0_ > 0) {
    L_.bottomLeftCorner(m0_, n_) = Ad.topRows(m0_);
    L_.bottomRightCorner(m0_, m0_).triangularView<Eigen::Lower>().setZero();
    L_.bottomRightCorner(m0_, m0_).diagonal().setConstant(-delta);
  }
}

bool DenseKkt::Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                      const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
                      const KktRegularization& reg) {
  if (m0_ == 0) {
    // K_0 = P + GᵀG is positive semidefinite: try it without δ, keeping each pivot's diagonal.
    Assemble(Pd, Ad, cones, 0.0);
    diag_ = L_.diagonal();
    if (Ldlt(reg, true)) return true;
  }
  Assemble(Pd, Ad, cones, reg.static_delta);
  return Ldlt(reg, false);
}

bool DenseKkt::Ldlt(const KktRegularization& reg, bool unregularized) {
  // Right-looking LDLᵀ without pivoting on the lower triangle.
  const int N = n_ + m0_;
  for (int j = 0; j < N; ++j) {
    const double sign = j < n_ ? 1.0 : -1.0;
    double dj = L_(j, j);
    if (!std::isfinite(dj)) return false;
    if (unregularized && !(dj > kRelativePivot * diag_[j])) return false;
    if (sign * dj < reg.dynamic_eps) dj = sign * reg.dynamic_delta;
    d_[j] = dj;
    const int below = N - j - 1;
    if (below == 0) continue;
    auto v = L_.col(j).tail(below);
    for (int k = j + 1; k < N; ++k) {
      const double f = v[k - j - 1] / dj;
      L_.col(k).tail(N - k) -= f * L_.col(j).tail(N - k);
    }
    v /= dj;
  }
  return true;
}

void DenseKkt::Solve(const ConeSet& cones, const Eigen::VectorXd& r_x, const Eigen::VectorXd& r_z,
                     Eigen::VectorXd* dx, Eigen::VectorXd* dz) {
  const int mi = m_ - m0_;
  cones.ApplyWinvT(r_z, &t_);
  rhs_.head(n_) = r_x;
  if (mi > 0) rhs_.head(n_).noalias() += G_.transpose() * t_.tail(mi);
  rhs_.tail(m0_) = r_z.head(m0_);
  L_.triangularView<Eigen::UnitLower>().solveInPlace(rhs_);
  rhs_.array() /= d_.array();
  L_.triangularView<Eigen::UnitLower>().transpose().solveInPlace(rhs_);
  *dx = rhs_.head(n_);
  u_.head(m0_).setZero();
  if (mi > 0) {
    u_.tail(mi).noalias() = G_ * (*dx);
    u_.tail(mi) -= t_.tail(mi);
  }
  cones.ApplyWinv(u_, dz);
  dz->head(m0_) = rhs_.tail(m0_);
}

void NormalKkt::Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                        const ConeSet& cones) {
  n_ = static_cast<int>(A.cols());
  m_ = static_cast<int>(A.rows());
  m0_ = cones.zero_rows();
  // Rows of the nonnegative and second-order cones (they precede the PSD rows), by row.
  int rows_end = m0_ + cones.nonnegative_rows();
  for (const ConeSet::Block& b : cones.second_order_blocks()) rows_end = b.offset + b.dim;
  RowsOf(A, m0_, rows_end, &row_ptr_, &row_col_, &row_val_);
  // PSD cones: the entries of every column, grouped by cone, columns by decreasing size.
  psd_.clear();
  psd_entries_.clear();
  psd_rows_.clear();
  int max_side = 0, max_soc = 0;
  for (const ConeSet::Block& b : cones.second_order_blocks()) max_soc = std::max(max_soc, b.dim);
  for (const ConeSet::Block& b : cones.psd_blocks()) {
    const int p = b.side;
    max_side = std::max(max_side, p);
    std::vector<int> svec_row(b.dim), svec_col(b.dim);
    for (int j = 0, k = 0; j < p; ++j) {
      for (int i = j; i < p; ++i, ++k) {
        svec_row[k] = i;
        svec_col[k] = j;
      }
    }
    std::vector<std::vector<Entry>> by_column;
    std::vector<int> cols;
    for (int j = 0; j < n_; ++j) {
      std::vector<Entry> entries;
      for (int k = A.outerIndexPtr()[j]; k < A.outerIndexPtr()[j + 1]; ++k) {
        const int r = A.innerIndexPtr()[k] - b.offset;
        if (r >= 0 && r < b.dim) entries.push_back({svec_row[r], svec_col[r], k});
      }
      if (entries.empty()) continue;
      by_column.push_back(std::move(entries));
      cols.push_back(j);
    }
    std::vector<int> order(cols.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
    std::stable_sort(order.begin(), order.end(), [&by_column](int x, int y) {
      return by_column[x].size() > by_column[y].size();
    });
    PsdCone cone;
    cone.side = p;
    // Operation counts: F1 ≈ 2 nnz_j p + p² |J| + S_k, F3 ≈ 4 nnz_j S_k, with S_k the entries of
    // the columns from position k on.
    std::vector<double> suffix(order.size() + 1, 0.0);
    for (size_t k = order.size(); k-- > 0;) {
      suffix[k] = suffix[k + 1] + static_cast<double>(by_column[order[k]].size());
    }
    std::vector<char> seen(p, 0);
    for (size_t k = 0; k < order.size(); ++k) {
      const std::vector<Entry>& entries = by_column[order[k]];
      Column column;
      column.col = cols[order[k]];
      column.begin = static_cast<int>(psd_entries_.size());
      psd_entries_.insert(psd_entries_.end(), entries.begin(), entries.end());
      column.end = static_cast<int>(psd_entries_.size());
      column.rows_begin = static_cast<int>(psd_rows_.size());
      for (const Entry& e : entries) {
        for (int r : {e.a, e.b}) {
          if (!seen[r]) {
            seen[r] = 1;
            psd_rows_.push_back(r);
          }
        }
      }
      column.rows_end = static_cast<int>(psd_rows_.size());
      for (int t = column.rows_begin; t < column.rows_end; ++t) seen[psd_rows_[t]] = 0;
      const double nnz = static_cast<double>(entries.size());
      const double rows = column.rows_end - column.rows_begin;
      const double f1 = 2.0 * nnz * p + static_cast<double>(p) * p * rows + suffix[k];
      const double f3 = 4.0 * nnz * suffix[k];
      column.dense = f1 < f3;
      cone.columns.push_back(column);
    }
    psd_.push_back(std::move(cone));
  }
  scaled_.setZero(static_cast<Eigen::Index>(psd_entries_.size()));
  const int N = n_ + m0_;
  L_.setZero(N, N);
  d_.setZero(N);
  d_schur_.setZero(N);
  diag_.setZero(n_);
  Tj_.setZero(max_side, max_side);
  Y_.setZero(max_side, max_side);
  G_.setZero(max_side, max_side);
  panel_.setZero(N, kLdltBlock);
  pos_.assign(max_side, 0);
  g_.setZero(n_);
  u_.setZero(max_soc);
  t_.setZero(m_);
  w_.setZero(m_);
  rhs_.setZero(N);
  touched_.assign(n_, 0);
  touched_list_.assign(n_, 0);
}

void NormalKkt::AddPsdCone(int c, const PsdCone& cone, const double* values, const ConeSet& cones) {
  const int p = cone.side;
  const Eigen::MatrixXd& T = cones.PsdHinvFactor(c);
  const double sqrt2 = std::sqrt(2.0), inv_sqrt2 = 1.0 / sqrt2;
  // Entry values times κ (1/√2 on the diagonal, 1 off it).
  for (const Column& col : cone.columns) {
    for (int k = col.begin; k < col.end; ++k) {
      const Entry& e = psd_entries_[k];
      scaled_[k] = e.a == e.b ? values[e.value] * inv_sqrt2 : values[e.value];
    }
  }
  const int count = static_cast<int>(cone.columns.size());
  for (int q = 0; q < count; ++q) {
    const Column& cj = cone.columns[q];
    const int j = cj.col;
    if (cj.dense) {
      // G_j = T F_j T = T_J (F_j T)_J over the rows J of F_j.
      const int rows = cj.rows_end - cj.rows_begin;
      for (int t = 0; t < rows; ++t) {
        const int r = psd_rows_[cj.rows_begin + t];
        pos_[r] = t;
        Tj_.col(t).head(p) = T.col(r);
      }
      auto Y = Y_.topLeftCorner(rows, p);
      Y.setZero();
      for (int k = cj.begin; k < cj.end; ++k) {
        const Entry& e = psd_entries_[k];
        const double v = values[e.value];
        if (e.a == e.b) {
          Y.row(pos_[e.a]) += v * T.col(e.a).transpose();
        } else {
          Y.row(pos_[e.a]) += (v * inv_sqrt2) * T.col(e.b).transpose();
          Y.row(pos_[e.b]) += (v * inv_sqrt2) * T.col(e.a).transpose();
        }
      }
      auto G = G_.topLeftCorner(p, p);
      G.noalias() = Tj_.topLeftCorner(p, rows) * Y;
      for (int r = q; r < count; ++r) {
        const Column& ci = cone.columns[r];
        double sum = 0.0;
        for (int k = ci.begin; k < ci.end; ++k) {
          const Entry& e = psd_entries_[k];
          sum += scaled_[k] * G(e.a, e.b);
        }
        L_(std::max(ci.col, j), std::min(ci.col, j)) += sqrt2 * sum;
      }
    } else {
      for (int r = q; r < count; ++r) {
        const Column& ci = cone.columns[r];
        double sum = 0.0;
        for (int k = ci.begin; k < ci.end; ++k) {
          const Entry& e = psd_entries_[k];
          double inner = 0.0;
          for (int l = cj.begin; l < cj.end; ++l) {
            const Entry& f = psd_entries_[l];
            inner += scaled_[l] * (T(e.a, f.a) * T(e.b, f.b) + T(e.a, f.b) * T(e.b, f.a));
          }
          sum += scaled_[k] * inner;
        }
        L_(std::max(ci.col, j), std::min(ci.col, j)) += sum;
      }
    }
  }
}

bool NormalKkt::Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                       const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
                       const KktRegularization& reg) {
  A_ = &A;
  const double* values = A.valuePtr();
  L_.triangularView<Eigen::Lower>().setZero();
  for (int j = 0; j < n_; ++j) {
    for (int k = P.outerIndexPtr()[j]; k < P.outerIndexPtr()[j + 1]; ++k) {
      L_(j, P.innerIndexPtr()[k]) += P.valuePtr()[k];
    }
  }
  // R₊ rows: a_iᵀ a_i / h_i (row entries by increasing column, so col[k1] ≥ col[k2]).
  const int nonnegative_end = m0_ + cones.nonnegative_rows();
  for (int i = m0_; i < nonnegative_end; ++i) {
    const double inv_h = 1.0 / cones.NonnegativeH(i);
    for (int k1 = row_ptr_[i - m0_]; k1 < row_ptr_[i - m0_ + 1]; ++k1) {
      const double v1 = inv_h * values[row_val_[k1]];
      for (int k2 = row_ptr_[i - m0_]; k2 <= k1; ++k2) {
        L_(row_col_[k1], row_col_[k2]) += v1 * values[row_val_[k2]];
      }
    }
  }
  // Q cones: η⁻² (2 g gᵀ − A_kᵀ J A_k), g = A_kᵀ u.
  const auto& soc = cones.second_order_blocks();
  for (size_t c = 0; c < soc.size(); ++c) {
    const ConeSet::Block& b = soc[c];
    const double scale = cones.SecondOrderHinv(static_cast<int>(c), u_.data());
    int touched = 0;
    for (int i = b.offset; i < b.offset + b.dim; ++i) {
      const double sign = i == b.offset ? -scale : scale;
      for (int k1 = row_ptr_[i - m0_]; k1 < row_ptr_[i - m0_ + 1]; ++k1) {
        const int col = row_col_[k1];
        const double v1 = values[row_val_[k1]];
        if (!touched_[col]) {
          touched_[col] = 1;
          touched_list_[touched++] = col;
          g_[col] = 0.0;
        }
        g_[col] += u_[i - b.offset] * v1;
        for (int k2 = row_ptr_[i - m0_]; k2 <= k1; ++k2) {
          L_(col, row_col_[k2]) += sign * v1 * values[row_val_[k2]];
        }
      }
    }
    for (int t1 = 0; t1 < touched; ++t1) {
      const int c1 = touched_list_[t1];
      const double v1 = 2.0 * scale * g_[c1];
      for (int t2 = 0; t2 < touched; ++t2) {
        const int c2 = touched_list_[t2];
        if (c2 <= c1) L_(c1, c2) += v1 * g_[c2];
      }
    }
    for (int t = 0; t < touched; ++t) touched_[touched_list_[t]] = 0;
  }
  const auto& psd = cones.psd_blocks();
  for (size_t c = 0; c < psd.size(); ++c) AddPsdCone(static_cast<int>(c), psd_[c], values, cones);
  L_.diagonal().head(n_).array() += reg.static_delta;
  if (m0_ > 0) {
    L_.bottomRightCorner(m0_, m0_).diagonal().setConstant(-reg.static_delta);
    for (int j = 0; j < n_; ++j) {
      for (int k = A.outerIndexPtr()[j]; k < A.outerIndexPtr()[j + 1]; ++k) {
        const int i = A.innerIndexPtr()[k];
        if (i < m0_) L_(n_ + i, j) = values[k];
      }
    }
  }
  return FactorLdlt(reg);
}

bool NormalKkt::FactorLdlt(const KktRegularization& reg) {
  // Right-looking blocked LDLᵀ of the lower triangle: each panel of kLdltBlock columns is factored
  // column by column, then the trailing matrix is updated, A₂₂ ← A₂₂ − L₂₁ D₁ L₂₁ᵀ.
  const int N = n_ + m0_;
  diag_ = L_.diagonal().head(n_);
  for (int k0 = 0; k0 < N; k0 += kLdltBlock) {
    const int kb = std::min(kLdltBlock, N - k0);
    for (int j = k0; j < k0 + kb; ++j) {
      double dj = L_(j, j);
      if (!std::isfinite(dj)) return false;
      if (j < n_) {
        if (!(dj > std::max(reg.dynamic_eps, kRelativePivot * diag_[j]))) {
          dj = kHugePivot;
          d_schur_[j] = diag_[j] > 0.0 ? diag_[j] : 1.0;
        } else {
          d_schur_[j] = dj;
        }
      } else {
        if (-dj < reg.dynamic_eps) dj = -reg.dynamic_delta;
        d_schur_[j] = dj;
      }
      d_[j] = dj;
      for (int k = j + 1; k < k0 + kb; ++k) {
        const double f = L_(k, j) / dj;
        L_.col(k).tail(N - k) -= f * L_.col(j).tail(N - k);
      }
      L_.col(j).tail(N - j - 1) /= dj;
    }
    const int rest = N - k0 - kb;
    if (rest == 0) continue;
    auto L21 = L_.block(k0 + kb, k0, rest, kb);
    auto W = panel_.topLeftCorner(rest, kb);
    W.noalias() = L21 * d_.segment(k0, kb).asDiagonal();
    L_.bottomRightCorner(rest, rest).triangularView<Eigen::Lower>() -= W * L21.transpose();
  }
  return true;
}

void NormalKkt::Solve(const ConeSet& cones, const Eigen::VectorXd& r_x, const Eigen::VectorXd& r_z,
                      Eigen::VectorXd* dx, Eigen::VectorXd* dz) {
  // [M A_0ᵀ; A_0 −δI] [Δx; Δz_0] = [r_x + A_Iᵀ H⁻¹ r_z,I; r_z,0], Δz_I = H⁻¹ (A_I Δx − r_z,I).
  cones.ApplyHinv(r_z, &w_);
  rhs_.head(n_) = r_x;
  rhs_.head(n_).noalias() += A_->transpose() * w_;
  rhs_.tail(m0_) = r_z.head(m0_);
  L_.triangularView<Eigen::UnitLower>().solveInPlace(rhs_);
  rhs_.array() /= d_.array();
  L_.triangularView<Eigen::UnitLower>().transpose().solveInPlace(rhs_);
  *dx = rhs_.head(n_);
  t_.noalias() = (*A_) * (*dx);
  t_ -= r_z;
  cones.ApplyHinv(t_, dz);
  dz->head(m0_) = rhs_.tail(m0_);
}

void NormalKkt::SolveSchur(const Eigen::VectorXd& r, Eigen::VectorXd* out) const {
  *out = r;
  L_.triangularView<Eigen::UnitLower>().solveInPlace(*out);
  out->array() /= d_schur_.array();
  L_.triangularView<Eigen::UnitLower>().transpose().solveInPlace(*out);
}

struct CholmodLdlt::Cholmod {
  cholmod_common common;
  cholmod_sparse* K = nullptr;
  cholmod_factor* L = nullptr;
  cholmod_dense* B = nullptr;  // Right-hand side, solution and cholmod_solve2 workspace.
  cholmod_dense* X = nullptr;
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;
};

CholmodLdlt::CholmodLdlt() : cm_(new Cholmod) {
  cholmod_start(&cm_->common);
  cm_->common.print = 0;
  cm_->common.nmethods = 1;
  cm_->common.supernodal = CHOLMOD_SIMPLICIAL;
  cm_->common.final_ll = 0;
}

CholmodLdlt::~CholmodLdlt() {
  cholmod_common* c = &cm_->common;
  if (cm_->K) cholmod_free_sparse(&cm_->K, c);
  if (cm_->L) cholmod_free_factor(&cm_->L, c);
  for (cholmod_dense** d : {&cm_->B, &cm_->X, &cm_->Y, &cm_->E}) {
    if (*d) cholmod_free_dense(d, c);
  }
  cholmod_finish(c);
  delete cm_;
}

void CholmodLdlt::Analyze(const std::vector<int>& col_ptr, const std::vector<int>& row_idx,
                          int num_positive) {
  num_positive_ = num_positive;
  const int N = static_cast<int>(col_ptr.size()) - 1;
  const size_t nnz = row_idx.size();
  cholmod_common* c = &cm_->common;
  if (cm_->K) cholmod_free_sparse(&cm_->K, c);
  if (cm_->L) cholmod_free_factor(&cm_->L, c);
  cholmod_sparse pattern{};
  pattern.nrow = pattern.ncol = N;
  pattern.nzmax = nnz;
  pattern.p = const_cast<int*>(col_ptr.data());
  pattern.i = const_cast<int*>(row_idx.data());
  pattern.stype = 1;
  pattern.itype = CHOLMOD_INT;
  pattern.xtype = CHOLMOD_PATTERN;
  pattern.dtype = CHOLMOD_DOUBLE;
  pattern.sorted = 0;
  pattern.packed = 1;
  c->method[0].ordering = CHOLMOD_AMD;
  c->postorder = 1;
  cholmod_factor* ordering = cholmod_analyze(&pattern, c);
  if (!ordering) throw std::runtime_error("CHOLMOD: ordering of the KKT matrix failed");
  const int* p = static_cast<const int*>(ordering->Perm);
  perm_.assign(p, p + N);
  cholmod_free_factor(&ordering, c);
  std::vector<int> perm_inv(N);
  for (int k = 0; k < N; ++k) perm_inv[perm_[k]] = k;
  struct Entry {
    int row, col, pos;  // In K(p, p) (row ≤ col); entry of the pattern.
  };
  std::vector<Entry> by_row(nnz), entries(nnz);
  for (int j = 0; j < N; ++j) {
    for (int k = col_ptr[j]; k < col_ptr[j + 1]; ++k) {
      const int r = perm_inv[row_idx[k]], q = perm_inv[j];
      entries[k] = {std::min(r, q), std::max(r, q), k};
    }
  }
  // Counting sort by row, then a stable one by column: entries ordered by (column, row).
  const auto counting_sort = [N](const std::vector<Entry>& in, int Entry::*key,
                                 std::vector<Entry>* out) {
    std::vector<int> start(N + 1, 0);
    for (const Entry& e : in) ++start[e.*key + 1];
    for (int j = 0; j < N; ++j) start[j + 1] += start[j];
    for (const Entry& e : in) (*out)[start[e.*key]++] = e;
  };
  counting_sort(entries, &Entry::row, &by_row);
  counting_sort(by_row, &Entry::col, &entries);
  cm_->K = cholmod_allocate_sparse(N, N, nnz, 1, 1, 1, CHOLMOD_REAL, c);
  if (!cm_->K) throw std::runtime_error("CHOLMOD: out of memory allocating the KKT matrix");
  int* Kp = static_cast<int*>(cm_->K->p);
  int* Ki = static_cast<int*>(cm_->K->i);
  double* Kx = static_cast<double*>(cm_->K->x);
  k_pos_.resize(nnz);
  std::fill(Kp, Kp + N + 1, 0);
  for (size_t k = 0; k < nnz; ++k) {
    const Entry& e = entries[k];
    ++Kp[e.col + 1];
    Ki[k] = e.row;
    k_pos_[e.pos] = static_cast<int>(k);
    Kx[k] = e.row == e.col ? (perm_[e.row] < num_positive_ ? 1.0 : -1.0) : 0.0;
  }
  for (int j = 0; j < N; ++j) Kp[j + 1] += Kp[j];
  c->method[0].ordering = CHOLMOD_NATURAL;
  c->postorder = 0;
  cm_->L = cholmod_analyze(cm_->K, c);
  if (!cm_->L) throw std::runtime_error("CHOLMOD: symbolic analysis of the KKT matrix failed");
  if (cm_->B) cholmod_free_dense(&cm_->B, c);
  cm_->B = cholmod_allocate_dense(N, 1, N, CHOLMOD_REAL, c);
}

bool CholmodLdlt::Factor(const std::vector<double>& values, double dbound) {
  cholmod_common* c = &cm_->common;
  double* Kpx = static_cast<double*>(cm_->K->x);
  for (size_t k = 0; k < values.size(); ++k) Kpx[k_pos_[k]] = values[k];
  c->dbound = dbound;
  if (!cholmod_factorize(cm_->K, cm_->L, c) || c->status < CHOLMOD_OK ||
      c->status == CHOLMOD_NOT_POSDEF) {
    return false;
  }
  // Quasi-definite inertia.
  const int* Lp = static_cast<const int*>(cm_->L->p);
  const double* Lx = static_cast<const double*>(cm_->L->x);
  for (size_t j = 0; j < perm_.size(); ++j) {
    const double d = Lx[Lp[j]];
    if (!std::isfinite(d) || (perm_[j] < num_positive_) != (d > 0.0)) return false;
  }
  return true;
}

void CholmodLdlt::Solve(const Eigen::VectorXd& b, Eigen::VectorXd* x) {
  double* bp = static_cast<double*>(cm_->B->x);
  const int N = static_cast<int>(perm_.size());
  for (int k = 0; k < N; ++k) bp[k] = b[perm_[k]];
  cholmod_solve2(CHOLMOD_A, cm_->L, cm_->B, nullptr, &cm_->X, nullptr, &cm_->Y, &cm_->E,
                 &cm_->common);
  const double* xp = static_cast<const double*>(cm_->X->x);
  for (int k = 0; k < N; ++k) (*x)[perm_[k]] = xp[k];
}

void SparseKkt::Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                        const ConeSet& cones) {
  n_ = static_cast<int>(A.cols());
  m_ = static_cast<int>(A.rows());
  const int N = n_ + m_;
  std::vector<int> row_ptr, row_col, row_val;
  RowsOf(A, 0, m_, &row_ptr, &row_col, &row_val);
  std::vector<int> block_offset(m_, -1);
  for (const auto* blocks : {&cones.second_order_blocks(), &cones.psd_blocks()}) {
    for (const ConeSet::Block& b : *blocks) {
      for (int i = b.offset; i < b.offset + b.dim; ++i) block_offset[i] = b.offset;
    }
  }
  std::vector<int> col_ptr(N + 1, 0), row_idx;
  p_pos_.assign(P.nonZeros(), -1);
  a_pos_.assign(A.nonZeros(), -1);
  diag_pos_.assign(N, -1);
  block_pos_.assign(m_, -1);
  for (int j = 0; j < n_; ++j) {
    for (int k = P.outerIndexPtr()[j]; k < P.outerIndexPtr()[j + 1]; ++k) {
      const int i = P.innerIndexPtr()[k];
      p_pos_[k] = static_cast<int>(row_idx.size());
      if (i == j) diag_pos_[j] = p_pos_[k];
      row_idx.push_back(i);
    }
    if (diag_pos_[j] < 0) {
      diag_pos_[j] = static_cast<int>(row_idx.size());
      row_idx.push_back(j);
    }
    col_ptr[j + 1] = static_cast<int>(row_idx.size());
  }
  for (int i = 0; i < m_; ++i) {
    for (int e = row_ptr[i]; e < row_ptr[i + 1]; ++e) {
      a_pos_[row_val[e]] = static_cast<int>(row_idx.size());
      row_idx.push_back(row_col[e]);
    }
    const int o = block_offset[i] >= 0 ? block_offset[i] : i;
    block_pos_[i] = static_cast<int>(row_idx.size());
    for (int r = o; r <= i; ++r) row_idx.push_back(n_ + r);
    diag_pos_[n_ + i] = static_cast<int>(row_idx.size()) - 1;
    col_ptr[n_ + i + 1] = static_cast<int>(row_idx.size());
  }
  ldlt_.Analyze(col_ptr, row_idx, n_);
  kx_.assign(row_idx.size(), 0.0);
  rhs_.setZero(N);
  sol_.setZero(N);
  int max_block = 0;
  for (const auto* blocks : {&cones.second_order_blocks(), &cones.psd_blocks()}) {
    for (const ConeSet::Block& b : *blocks) max_block = std::max(max_block, b.dim);
  }
  H_block_.setZero(max_block, max_block);
}

bool SparseKkt::Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                       const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
                       const KktRegularization& reg) {
  double* Kx = kx_.data();
  std::fill(kx_.begin(), kx_.end(), 0.0);
  for (size_t k = 0; k < p_pos_.size(); ++k) Kx[p_pos_[k]] += P.valuePtr()[k];
  for (size_t k = 0; k < a_pos_.size(); ++k) Kx[a_pos_[k]] = A.valuePtr()[k];
  for (int j = 0; j < n_; ++j) Kx[diag_pos_[j]] += reg.static_delta;
  const int z = cones.zero_rows();
  for (int i = 0; i < z; ++i) Kx[diag_pos_[n_ + i]] = -reg.static_delta;
  for (int i = z; i < z + cones.nonnegative_rows(); ++i) {
    Kx[diag_pos_[n_ + i]] = -(cones.NonnegativeH(i) + reg.static_delta);
  }
  const auto fill_block = [&](const ConeSet::Block& b) {
    for (int cc = 0; cc < b.dim; ++cc) {
      double* col = Kx + block_pos_[b.offset + cc];
      for (int rr = 0; rr <= cc; ++rr) col[rr] = -H_block_(rr, cc);
      col[cc] -= reg.static_delta;
    }
  };
  const auto& soc = cones.second_order_blocks();
  for (size_t k = 0; k < soc.size(); ++k) {
    cones.SecondOrderHBlock(static_cast<int>(k), H_block_.topLeftCorner(soc[k].dim, soc[k].dim));
    fill_block(soc[k]);
  }
  const auto& psd = cones.psd_blocks();
  for (size_t k = 0; k < psd.size(); ++k) {
    cones.PsdHBlock(static_cast<int>(k), H_block_.topLeftCorner(psd[k].dim, psd[k].dim));
    fill_block(psd[k]);
  }
  return ldlt_.Factor(kx_, reg.dynamic_eps);
}

void SparseKkt::Solve(const ConeSet& cones, const Eigen::VectorXd& r_x, const Eigen::VectorXd& r_z,
                      Eigen::VectorXd* dx, Eigen::VectorXd* dz) {
  rhs_.head(n_) = r_x;
  rhs_.tail(m_) = r_z;
  ldlt_.Solve(rhs_, &sol_);
  *dx = sol_.head(n_);
  *dz = sol_.tail(m_);
}

void ReducedPattern::BuildCliques(const Eigen::SparseMatrix<double>& A, const ConeSet& cones) {
  const int n = static_cast<int>(A.cols()), m = static_cast<int>(A.rows());
  const int m0 = cones.zero_rows();
  std::vector<int> row_ptr, row_col, row_val;
  RowsOf(A, m0, m, &row_ptr, &row_col, &row_val);
  cliques.clear();
  cols.clear();
  gather.clear();
  col_ptr.clear();
  row_idx.clear();
  max_rows = max_cols = 0;
  std::vector<int> local(n, -1);  // Column of A → its column in the current clique.
  const auto add_clique = [&](Kind kind, int cone, int first_row, int rows) {
    Clique q{kind, cone, rows, static_cast<int>(cols.size()), 0, static_cast<int>(gather.size()),
             0,    0};
    for (int i = first_row; i < first_row + rows; ++i) {
      for (int k = row_ptr[i - m0]; k < row_ptr[i - m0 + 1]; ++k) {
        if (local[row_col[k]] < 0) {
          local[row_col[k]] = 0;
          cols.push_back(row_col[k]);
        }
      }
    }
    q.cols = static_cast<int>(cols.size()) - q.cols_begin;
    std::sort(cols.begin() + q.cols_begin, cols.end());
    for (int c = 0; c < q.cols; ++c) local[cols[q.cols_begin + c]] = c;
    for (int i = first_row; i < first_row + rows; ++i) {
      for (int k = row_ptr[i - m0]; k < row_ptr[i - m0 + 1]; ++k) {
        gather.push_back({i - first_row, local[row_col[k]], row_val[k]});
      }
    }
    q.gather_end = static_cast<int>(gather.size());
    for (int c = 0; c < q.cols; ++c) local[cols[q.cols_begin + c]] = -1;
    max_rows = std::max(max_rows, rows);
    max_cols = std::max(max_cols, q.cols);
    cliques.push_back(q);
  };
  for (int i = m0; i < m0 + cones.nonnegative_rows(); ++i) add_clique(Kind::kNonnegative, i, i, 1);
  const auto& soc = cones.second_order_blocks();
  for (size_t c = 0; c < soc.size(); ++c) {
    add_clique(Kind::kSecondOrder, static_cast<int>(c), soc[c].offset, soc[c].dim);
  }
  const auto& psd = cones.psd_blocks();
  for (size_t c = 0; c < psd.size(); ++c) {
    add_clique(Kind::kPsd, static_cast<int>(c), psd[c].offset, psd[c].dim);
  }
}

int64_t ReducedPattern::Contributions(const Eigen::SparseMatrix<double>& P,
                                      const Eigen::SparseMatrix<double>& A,
                                      const ConeSet& cones) const {
  const int m0 = cones.zero_rows();
  int64_t count = P.nonZeros() + A.cols() + m0;
  for (int k = 0; k < A.nonZeros(); ++k) count += A.innerIndexPtr()[k] < m0 ? 1 : 0;
  for (const Clique& q : cliques) count += int64_t{q.cols} * (q.cols + 1) / 2;
  return count;
}

void ReducedPattern::BuildEntries(const Eigen::SparseMatrix<double>& P,
                                  const Eigen::SparseMatrix<double>& A, const ConeSet& cones) {
  const int n = static_cast<int>(A.cols());
  const int m0 = cones.zero_rows(), N = n + m0;
  if (Contributions(P, A, cones) > std::numeric_limits<int>::max()) {
    throw std::length_error(
        "the reduced KKT matrix has too many entries for 32-bit indices (a cone on too many "
        "columns): use KktMethod::kSparse");
  }
  // Every contribution as an upper-triangle entry (row ≤ col), duplicates included; then the
  // distinct entries column by column (a counting sort by column and a marker per row), so that
  // each contribution knows its entry.
  std::vector<int> src_row, src_col;
  const auto add = [&](int r, int c) {
    src_row.push_back(std::min(r, c));
    src_col.push_back(std::max(r, c));
  };
  for (int j = 0; j < n; ++j) {
    for (int k = P.outerIndexPtr()[j]; k < P.outerIndexPtr()[j + 1]; ++k) {
      add(P.innerIndexPtr()[k], j);
    }
  }
  const int diag_begin = static_cast<int>(src_row.size());
  for (int j = 0; j < N; ++j) add(j, j);
  const int clique_begin = static_cast<int>(src_row.size());
  for (Clique& q : cliques) {
    q.pos_begin = static_cast<int>(src_row.size()) - clique_begin;
    const int* c = cols.data() + q.cols_begin;
    for (int b = 0; b < q.cols; ++b) {
      for (int a = b; a < q.cols; ++a) add(c[b], c[a]);
    }
  }
  const int a0_begin = static_cast<int>(src_row.size());
  std::vector<int> a0_source(A.nonZeros(), -1);
  for (int j = 0; j < n; ++j) {
    for (int k = A.outerIndexPtr()[j]; k < A.outerIndexPtr()[j + 1]; ++k) {
      const int i = A.innerIndexPtr()[k];
      if (i >= m0) continue;
      a0_source[k] = static_cast<int>(src_row.size()) - a0_begin;
      add(j, n + i);
    }
  }
  const int sources = static_cast<int>(src_row.size());
  std::vector<int> start(N + 1, 0), order(sources);
  for (int s = 0; s < sources; ++s) ++start[src_col[s] + 1];
  for (int j = 0; j < N; ++j) start[j + 1] += start[j];
  std::vector<int> next(start.begin(), start.end() - 1);
  for (int s = 0; s < sources; ++s) order[next[src_col[s]]++] = s;
  std::vector<int> entry_of(sources), marker(N, -1), entry_at(N, 0);
  col_ptr.assign(N + 1, 0);
  row_idx.clear();
  for (int j = 0; j < N; ++j) {
    for (int t = start[j]; t < start[j + 1]; ++t) {
      const int s = order[t], r = src_row[s];
      if (marker[r] != j) {
        marker[r] = j;
        entry_at[r] = static_cast<int>(row_idx.size());
        row_idx.push_back(r);
      }
      entry_of[s] = entry_at[r];
    }
    col_ptr[j + 1] = static_cast<int>(row_idx.size());
  }
  p_pos.assign(entry_of.begin(), entry_of.begin() + diag_begin);
  diag_pos.assign(entry_of.begin() + diag_begin, entry_of.begin() + clique_begin);
  clique_pos.assign(entry_of.begin() + clique_begin, entry_of.begin() + a0_begin);
  a0_pos.assign(A.nonZeros(), -1);
  for (int k = 0; k < A.nonZeros(); ++k) {
    if (a0_source[k] >= 0) a0_pos[k] = entry_of[a0_begin + a0_source[k]];
  }
}

void SparseNormalKkt::Analyze(const Eigen::SparseMatrix<double>& P,
                              const Eigen::SparseMatrix<double>& A, const ConeSet& cones) {
  ReducedPattern pattern;
  pattern.BuildCliques(A, cones);
  Analyze(P, A, cones, std::move(pattern));
}

void SparseNormalKkt::Analyze(const Eigen::SparseMatrix<double>& P,
                              const Eigen::SparseMatrix<double>& A, const ConeSet& cones,
                              ReducedPattern pattern) {
  n_ = static_cast<int>(A.cols());
  m_ = static_cast<int>(A.rows());
  m0_ = cones.zero_rows();
  pattern_ = std::move(pattern);
  if (pattern_.col_ptr.empty()) pattern_.BuildEntries(P, A, cones);
  ldlt_.Analyze(pattern_.col_ptr, pattern_.row_idx, n_);
  kx_.assign(pattern_.row_idx.size(), 0.0);
  Ak_.setZero(pattern_.max_rows, pattern_.max_cols);
  At_.setZero(pattern_.max_rows, pattern_.max_cols);
  Ck_.setZero(pattern_.max_cols, pattern_.max_cols);
  psd_work_.clear();
  for (const ConeSet::Block& b : cones.psd_blocks()) {
    const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(b.side, b.side);
    psd_work_.push_back({zero, zero, zero});
  }
  u_.setZero(pattern_.max_rows);
  g_.setZero(pattern_.max_cols);
  w_.setZero(m_);
  t_.setZero(m_);
  rhs_.setZero(n_ + m0_);
  sol_.setZero(n_ + m0_);
}

bool SparseNormalKkt::Factor(const Eigen::SparseMatrix<double>& P,
                             const Eigen::SparseMatrix<double>& A, const Eigen::MatrixXd& Pd,
                             const Eigen::MatrixXd& Ad, const ConeSet& cones,
                             const KktRegularization& reg) {
  A_ = &A;
  const ReducedPattern& pt = pattern_;
  const double* values = A.valuePtr();
  double* Kx = kx_.data();
  std::fill(kx_.begin(), kx_.end(), 0.0);
  for (size_t k = 0; k < pt.p_pos.size(); ++k) Kx[pt.p_pos[k]] += P.valuePtr()[k];
  for (int j = 0; j < n_; ++j) Kx[pt.diag_pos[j]] += reg.static_delta;
  for (int i = 0; i < m0_; ++i) Kx[pt.diag_pos[n_ + i]] = -reg.static_delta;
  for (size_t k = 0; k < pt.a0_pos.size(); ++k) {
    if (pt.a0_pos[k] >= 0) Kx[pt.a0_pos[k]] = values[k];
  }
  for (const ReducedPattern::Clique& q : pt.cliques) {
    const int* pos = pt.clique_pos.data() + q.pos_begin;
    if (q.kind == ReducedPattern::Kind::kNonnegative) {
      // a aᵀ / h: the row's gathers are one per column, by increasing column (A compressed), so
      // gather b is clique column b.
      const double inv_h = 1.0 / cones.NonnegativeH(q.cone);
      const ReducedPattern::Gather* e = pt.gather.data() + q.gather_begin;
      for (int b = 0, p = 0; b < q.cols; ++b) {
        const double vb = inv_h * values[e[b].value];
        for (int a = b; a < q.cols; ++a) Kx[pos[p++]] += vb * values[e[a].value];
      }
      continue;
    }
    auto Ak = Ak_.topLeftCorner(q.rows, q.cols);
    auto Ck = Ck_.topLeftCorner(q.cols, q.cols);
    Ak.setZero();
    for (int t = q.gather_begin; t < q.gather_end; ++t) {
      const ReducedPattern::Gather& e = pt.gather[t];
      Ak(e.row, e.col) = values[e.value];
    }
    auto At = At_.topLeftCorner(q.rows, q.cols);
    if (q.kind == ReducedPattern::Kind::kSecondOrder) {
      const double scale = cones.SecondOrderHinv(q.cone, u_.data());
      auto g = g_.head(q.cols);
      g.noalias() = Ak.transpose() * u_.head(q.rows);
      At = Ak;
      At.row(0) *= -1.0;
      Ck.noalias() = At.transpose() * Ak;
      Ck.noalias() += 2.0 * g * g.transpose();
      Ck *= scale;
    } else {
      const int p = cones.psd_blocks()[q.cone].side;
      const Eigen::MatrixXd& T = cones.PsdHinvFactor(q.cone);
      PsdWork& w = psd_work_[q.cone];
      for (int c = 0; c < q.cols; ++c) {
        ConeSet::Smat(Ak.col(c).data(), p, &w.X);
        w.TX.noalias() = T * w.X;
        w.TXT.noalias() = w.TX * T;
        ConeSet::Svec(w.TXT, At.col(c).data());
      }
      Ck.noalias() = Ak.transpose() * At;
    }
    for (int b = 0, p = 0; b < q.cols; ++b) {
      for (int a = b; a < q.cols; ++a) Kx[pos[p++]] += Ck(a, b);
    }
  }
  return ldlt_.Factor(kx_, reg.dynamic_eps);
}

void SparseNormalKkt::Solve(const ConeSet& cones, const Eigen::VectorXd& r_x,
                            const Eigen::VectorXd& r_z, Eigen::VectorXd* dx, Eigen::VectorXd* dz) {
  // K [Δx; Δz_0] = [r_x + A_Iᵀ H⁻¹ r_z,I; r_z,0], Δz_I = H⁻¹ (A_I Δx − r_z,I) (NormalKkt).
  cones.ApplyHinv(r_z, &w_);
  rhs_.head(n_) = r_x;
  rhs_.head(n_).noalias() += A_->transpose() * w_;
  rhs_.tail(m0_) = r_z.head(m0_);
  ldlt_.Solve(rhs_, &sol_);
  *dx = sol_.head(n_);
  t_.noalias() = (*A_) * (*dx);
  t_ -= r_z;
  cones.ApplyHinv(t_, dz);
  dz->head(m0_) = sol_.tail(m0_);
}

int64_t FullKktNonzeros(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                        const ConeSet& cones) {
  const int n = static_cast<int>(A.cols());
  int64_t count = P.nonZeros() + A.nonZeros() + A.rows();
  std::vector<char> diagonal(n, 0);
  for (int j = 0; j < n; ++j) {
    for (int k = P.outerIndexPtr()[j]; k < P.outerIndexPtr()[j + 1]; ++k) {
      if (P.innerIndexPtr()[k] == j) diagonal[j] = 1;
    }
  }
  for (int j = 0; j < n; ++j) count += diagonal[j] ? 0 : 1;
  for (const auto* blocks : {&cones.second_order_blocks(), &cones.psd_blocks()}) {
    for (const ConeSet::Block& b : *blocks) count += int64_t{b.dim} * (b.dim - 1) / 2;
  }
  return count;
}

bool ReducedKktIsSmaller(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                         const ConeSet& cones, ReducedPattern* pattern) {
  const int64_t full = FullKktNonzeros(P, A, cones);
  pattern->BuildCliques(A, cones);
  for (const ReducedPattern::Clique& q : pattern->cliques) {
    if (int64_t{q.cols} * (q.cols + 1) / 2 > full) return false;  // Its entries are distinct.
  }
  if (pattern->Contributions(P, A, cones) <= full) return true;
  pattern->BuildEntries(P, A, cones);
  return static_cast<int64_t>(pattern->row_idx.size()) <= full;
}

}  // namespace contactplan::opt
