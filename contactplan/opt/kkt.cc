#include "contactplan/opt/kkt.h"

#include <cholmod.h>

#include <cmath>
#include <stdexcept>

namespace contactplan::opt {

void DenseKkt::Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                       const ConeSet& cones) {
  n_ = static_cast<int>(A.cols());
  m_ = static_cast<int>(A.rows());
  m0_ = cones.zero_rows();
  G_.setZero(m_ - m0_, n_);
  L_.setZero(n_ + m0_, n_ + m0_);
  d_.setZero(n_ + m0_);
  t_.setZero(m_);
  u_.setZero(m_);
  rhs_.setZero(n_ + m0_);
}

bool DenseKkt::Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                      const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
                      const KktRegularization& reg) {
  const int N = n_ + m0_;
  const int mi = m_ - m0_;
  auto L11 = L_.topLeftCorner(n_, n_);
  L11.triangularView<Eigen::Lower>() = Pd;
  L11.diagonal().array() += reg.static_delta;
  if (mi > 0) {
    cones.ScaleRowsWinvT(Ad, &G_);
    L11.selfadjointView<Eigen::Lower>().rankUpdate(G_.transpose());
  }
  if (m0_ > 0) {
    L_.bottomLeftCorner(m0_, n_) = Ad.topRows(m0_);
    L_.bottomRightCorner(m0_, m0_).triangularView<Eigen::Lower>().setZero();
    L_.bottomRightCorner(m0_, m0_).diagonal().setConstant(-reg.static_delta);
  }
  // Right-looking LDLᵀ without pivoting on the lower triangle.
  for (int j = 0; j < N; ++j) {
    const double sign = j < n_ ? 1.0 : -1.0;
    double dj = L_(j, j);
    if (!std::isfinite(dj)) return false;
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

struct SparseKkt::Cholmod {
  cholmod_common common;
  cholmod_sparse* K = nullptr;
  cholmod_factor* L = nullptr;
  cholmod_dense* B = nullptr;
  cholmod_dense* X = nullptr;
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;
};

SparseKkt::SparseKkt() : cm_(new Cholmod) {
  cholmod_start(&cm_->common);
  cm_->common.print = 0;
  cm_->common.nmethods = 1;
  cm_->common.method[0].ordering = CHOLMOD_AMD;
  cm_->common.postorder = 1;
  cm_->common.supernodal = CHOLMOD_SIMPLICIAL;
  cm_->common.final_ll = 0;
}

SparseKkt::~SparseKkt() {
  cholmod_common* c = &cm_->common;
  if (cm_->K) cholmod_free_sparse(&cm_->K, c);
  if (cm_->L) cholmod_free_factor(&cm_->L, c);
  if (cm_->B) cholmod_free_dense(&cm_->B, c);
  if (cm_->X) cholmod_free_dense(&cm_->X, c);
  if (cm_->Y) cholmod_free_dense(&cm_->Y, c);
  if (cm_->E) cholmod_free_dense(&cm_->E, c);
  cholmod_finish(c);
  delete cm_;
}

void SparseKkt::Analyze(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                        const ConeSet& cones) {
  n_ = static_cast<int>(A.cols());
  m_ = static_cast<int>(A.rows());
  const int N = n_ + m_;
  // Row-wise view of A's pattern: for row i, (column j, value index k), j increasing.
  std::vector<std::vector<std::pair<int, int>>> a_rows(m_);
  for (int j = 0; j < n_; ++j) {
    for (int k = A.outerIndexPtr()[j]; k < A.outerIndexPtr()[j + 1]; ++k) {
      a_rows[A.innerIndexPtr()[k]].push_back({j, k});
    }
  }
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
    for (const auto& [j, k] : a_rows[i]) {
      a_pos_[k] = static_cast<int>(row_idx.size());
      row_idx.push_back(j);
    }
    const int o = block_offset[i] >= 0 ? block_offset[i] : i;
    block_pos_[i] = static_cast<int>(row_idx.size());
    for (int r = o; r <= i; ++r) row_idx.push_back(n_ + r);
    diag_pos_[n_ + i] = static_cast<int>(row_idx.size()) - 1;
    col_ptr[n_ + i + 1] = static_cast<int>(row_idx.size());
  }
  cholmod_common* c = &cm_->common;
  if (cm_->K) cholmod_free_sparse(&cm_->K, c);
  if (cm_->L) cholmod_free_factor(&cm_->L, c);
  if (cm_->B) cholmod_free_dense(&cm_->B, c);
  cm_->K = cholmod_allocate_sparse(N, N, row_idx.size(), 1, 1, 1, CHOLMOD_REAL, c);
  if (!cm_->K) throw std::runtime_error("CHOLMOD: out of memory allocating the KKT matrix");
  int* Kp = static_cast<int*>(cm_->K->p);
  int* Ki = static_cast<int*>(cm_->K->i);
  for (int j = 0; j <= N; ++j) Kp[j] = col_ptr[j];
  for (size_t k = 0; k < row_idx.size(); ++k) Ki[k] = row_idx[k];
  double* Kx = static_cast<double*>(cm_->K->x);
  for (size_t k = 0; k < row_idx.size(); ++k) Kx[k] = 0.0;
  for (int j = 0; j < N; ++j) Kx[diag_pos_[j]] = j < n_ ? 1.0 : -1.0;
  cm_->L = cholmod_analyze(cm_->K, c);
  if (!cm_->L) throw std::runtime_error("CHOLMOD: symbolic analysis of the KKT matrix failed");
  cm_->B = cholmod_allocate_dense(N, 1, N, CHOLMOD_REAL, c);
}

bool SparseKkt::Factor(const Eigen::SparseMatrix<double>& P, const Eigen::SparseMatrix<double>& A,
                       const Eigen::MatrixXd& Pd, const Eigen::MatrixXd& Ad, const ConeSet& cones,
                       const KktRegularization& reg) {
  cholmod_common* c = &cm_->common;
  double* Kx = static_cast<double*>(cm_->K->x);
  const size_t nnz = static_cast<int*>(cm_->K->p)[n_ + m_];
  for (size_t k = 0; k < nnz; ++k) Kx[k] = 0.0;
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
    cones.SecondOrderHBlock(static_cast<int>(k), &H_block_);
    fill_block(soc[k]);
  }
  const auto& psd = cones.psd_blocks();
  for (size_t k = 0; k < psd.size(); ++k) {
    cones.PsdHBlock(static_cast<int>(k), &H_block_);
    fill_block(psd[k]);
  }
  c->dbound = reg.dynamic_eps;
  if (!cholmod_factorize(cm_->K, cm_->L, c) || c->status < CHOLMOD_OK ||
      c->status == CHOLMOD_NOT_POSDEF) {
    return false;
  }
  // Quasi-definite inertia: the pivot of an x row must be positive, of a z row negative.
  const int* Lp = static_cast<const int*>(cm_->L->p);
  const int* perm = static_cast<const int*>(cm_->L->Perm);
  const double* Lx = static_cast<const double*>(cm_->L->x);
  for (int j = 0; j < n_ + m_; ++j) {
    const double d = Lx[Lp[j]];
    if (!std::isfinite(d) || (perm[j] < n_) != (d > 0.0)) return false;
  }
  return true;
}

void SparseKkt::Solve(const ConeSet& cones, const Eigen::VectorXd& r_x, const Eigen::VectorXd& r_z,
                      Eigen::VectorXd* dx, Eigen::VectorXd* dz) {
  double* b = static_cast<double*>(cm_->B->x);
  for (int i = 0; i < n_; ++i) b[i] = r_x[i];
  for (int i = 0; i < m_; ++i) b[n_ + i] = r_z[i];
  cholmod_solve2(CHOLMOD_A, cm_->L, cm_->B, nullptr, &cm_->X, nullptr, &cm_->Y, &cm_->E,
                 &cm_->common);
  const double* x = static_cast<const double*>(cm_->X->x);
  for (int i = 0; i < n_; ++i) (*dx)[i] = x[i];
  for (int i = 0; i < m_; ++i) (*dz)[i] = x[n_ + i];
}

}  // namespace contactplan::opt
