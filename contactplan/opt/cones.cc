#include "contactplan/opt/cones.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace contactplan::opt {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The per-cone kernels of the second-order cones take the dimension k as `Dim`: an int, or
// std::integral_constant<int, 3> for the three-dimensional (friction) cones of contact problems,
// whose loops then unroll (ForEachSecondOrder picks it).
using Dim3 = std::integral_constant<int, 3>;

// Calls body(c, o, k) for every second-order cone c (first row o, dimension k).
template <typename Body>
inline void ForEachSecondOrder(const std::vector<ConeSet::Block>& soc, Body body) {
  for (size_t c = 0; c < soc.size(); ++c) {
    if (soc[c].dim == 3) {
      body(c, soc[c].offset, Dim3());
    } else {
      body(c, soc[c].offset, soc[c].dim);
    }
  }
}

// Second-order cone residual u₀² − ‖u₁‖², computed as (u₀ − ‖u₁‖)(u₀ + ‖u₁‖).
template <typename Dim>
inline double SocResidual(const double* u, Dim k) {
  double norm1 = 0.0;
  for (int i = 1; i < k; ++i) norm1 += u[i] * u[i];
  norm1 = std::sqrt(norm1);
  return (u[0] - norm1) * (u[0] + norm1);
}

double SocMinEigenvalue(const double* u, int k) {
  double norm1 = 0.0;
  for (int i = 1; i < k; ++i) norm1 += u[i] * u[i];
  return u[0] - std::sqrt(norm1);
}

// Smallest α > 0 with f(α) = aα² + bα + c = 0 (c > 0), or +∞ if f stays positive. A discriminant
// below zero only by rounding (|b² − 4ac| ≤ 1e-10 b²) counts as the double root −b/(2a): a path
// that grazes the cone's boundary, where two nearby roots may be lost to cancellation.
double FirstPositiveRoot(double a, double b, double c) {
  const double scale = std::max({std::abs(a), std::abs(b), c});
  if (std::abs(a) <= 1e-15 * scale) return b < 0.0 ? -c / b : kInf;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) {
    const double vertex = -b / (2.0 * a);
    return -disc <= 1e-10 * b * b && vertex > 0.0 ? vertex : kInf;
  }
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double alpha = kInf;
  const double r1 = q / a;
  const double r2 = q != 0.0 ? c / q : kInf;
  if (r1 > 0.0) alpha = std::min(alpha, r1);
  if (r2 > 0.0) alpha = std::min(alpha, r2);
  return alpha;
}

// y = W x on one second-order block of the NT scaling, W = η (2 w wᵀ − J), J = diag(1, −I);
// y may alias x.
template <typename Dim>
inline void SocApplyW(const double* w, double eta, Dim k, const double* x, double* y) {
  double t = 0.0;
  for (int i = 0; i < k; ++i) t += w[i] * x[i];
  y[0] = eta * (2.0 * w[0] * t - x[0]);
  for (int i = 1; i < k; ++i) y[i] = eta * (2.0 * w[i] * t + x[i]);
}

// y = W⁻¹ x = η⁻¹ (2 J w wᵀ J − J) x on one second-order block; y may alias x.
template <typename Dim>
inline void SocApplyWinv(const double* w, double inv_eta, Dim k, const double* x, double* y) {
  double t = w[0] * x[0];
  for (int i = 1; i < k; ++i) t -= w[i] * x[i];
  y[0] = inv_eta * (2.0 * w[0] * t - x[0]);
  for (int i = 1; i < k; ++i) y[i] = inv_eta * (-2.0 * w[i] * t + x[i]);
}

}  // namespace

void ConeSet::Smat(const double* v, int p, Eigen::MatrixXd* X) {
  const double inv_sqrt2 = 1.0 / std::sqrt(2.0);
  int k = 0;
  for (int j = 0; j < p; ++j) {
    (*X)(j, j) = v[k++];
    for (int i = j + 1; i < p; ++i) {
      (*X)(i, j) = v[k] * inv_sqrt2;
      (*X)(j, i) = v[k] * inv_sqrt2;
      ++k;
    }
  }
}

void ConeSet::Svec(const Eigen::MatrixXd& X, double* v) {
  const double sqrt2 = std::sqrt(2.0);
  const int p = static_cast<int>(X.rows());
  int k = 0;
  for (int j = 0; j < p; ++j) {
    v[k++] = X(j, j);
    for (int i = j + 1; i < p; ++i) v[k++] = 0.5 * sqrt2 * (X(i, j) + X(j, i));
  }
}

void ConeSet::Init(int zero, int nonnegative, const std::vector<int>& second_order,
                   const std::vector<int>& psd) {
  zero_ = zero;
  nonnegative_ = nonnegative;
  degree_ = nonnegative;
  int offset = zero + nonnegative;
  soc_.clear();
  psd_.clear();
  for (int k : second_order) {
    soc_.push_back({offset, k, 0});
    offset += k;
    degree_ += 1;
  }
  psd_scaling_.clear();
  for (int p : psd) {
    const int dim = p * (p + 1) / 2;
    psd_.push_back({offset, dim, p});
    offset += dim;
    degree_ += p;
    PsdScaling scaling;
    scaling.R = Eigen::MatrixXd::Identity(p, p);
    scaling.Rinv = Eigen::MatrixXd::Identity(p, p);
    scaling.Q = Eigen::MatrixXd::Identity(p, p);
    scaling.T = Eigen::MatrixXd::Identity(p, p);
    scaling.work1.resize(p, p);
    scaling.work2.resize(p, p);
    scaling.work3.resize(p, p);
    scaling.lambda = Eigen::VectorXd::Ones(p);
    psd_scaling_.push_back(std::move(scaling));
  }
  m_ = offset;
  w_ = Eigen::VectorXd::Ones(m_);
  eta_.assign(soc_.size(), 1.0);
  inv_eta_.assign(soc_.size(), 1.0);
  lambda_residual_.assign(soc_.size(), 1.0);
  lambda_ = Eigen::VectorXd::Zero(m_);
}

void ConeSet::Identity(Eigen::VectorXd* e) const {
  e->setZero();
  e->segment(zero_, nonnegative_).setOnes();
  for (const Block& b : soc_) (*e)[b.offset] = 1.0;
  for (const Block& b : psd_) {
    int k = b.offset;
    for (int j = 0; j < b.side; ++j) {
      (*e)[k] = 1.0;
      k += b.side - j;
    }
  }
}

double ConeSet::MinEigenvalue(const Eigen::VectorXd& u) const {
  double result = kInf;
  if (nonnegative_ > 0) result = u.segment(zero_, nonnegative_).minCoeff();
  for (const Block& b : soc_)
    result = std::min(result, SocMinEigenvalue(u.data() + b.offset, b.dim));
  for (size_t c = 0; c < psd_.size(); ++c) {
    const Block& b = psd_[c];
    Eigen::MatrixXd X(b.side, b.side);
    Smat(u.data() + b.offset, b.side, &X);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(X, Eigen::EigenvaluesOnly);
    result = std::min(result, eig.eigenvalues()[0]);
  }
  return result;
}

void ConeSet::ShiftToInterior(Eigen::VectorXd* u, double threshold, double target) const {
  if (nonnegative_ > 0) {
    auto seg = u->segment(zero_, nonnegative_);
    const double alpha = seg.minCoeff();
    if (alpha < threshold) seg.array() += target - alpha;
  }
  for (const Block& b : soc_) {
    const double alpha = SocMinEigenvalue(u->data() + b.offset, b.dim);
    if (alpha < threshold) (*u)[b.offset] += target - alpha;
  }
  for (const Block& b : psd_) {
    Eigen::MatrixXd X(b.side, b.side);
    Smat(u->data() + b.offset, b.side, &X);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(X, Eigen::EigenvaluesOnly);
    const double alpha = eig.eigenvalues()[0];
    if (alpha < threshold) {
      int k = b.offset;
      for (int j = 0; j < b.side; ++j) {
        (*u)[k] += target - alpha;
        k += b.side - j;
      }
    }
  }
}

void ConeSet::ProjectionJacobian(const Eigen::VectorXd& v, Eigen::SparseMatrix<double>* D) const {
  // Pattern: every entry of every cone's diagonal block (scalars for the zero cone and R₊), stored
  // whatever the values, so that a D already holding it only gets new values.
  Eigen::Index stored = zero_ + nonnegative_;
  for (const auto* blocks : {&soc_, &psd_}) {
    for (const Block& b : *blocks) stored += static_cast<Eigen::Index>(b.dim) * b.dim;
  }
  if (!(D->rows() == m_ && D->cols() == m_ && D->isCompressed() && D->nonZeros() == stored)) {
    std::vector<Eigen::Triplet<double>> pattern;
    pattern.reserve(static_cast<size_t>(stored));
    for (int i = 0; i < zero_ + nonnegative_; ++i) pattern.emplace_back(i, i, 0.0);
    for (const auto* blocks : {&soc_, &psd_}) {
      for (const Block& b : *blocks) {
        for (int j = 0; j < b.dim; ++j) {
          for (int i = 0; i < b.dim; ++i) pattern.emplace_back(b.offset + i, b.offset + j, 0.0);
        }
      }
    }
    D->resize(m_, m_);
    D->setFromTriplets(pattern.begin(), pattern.end());
  }
  // Entry (i, j) of a block: the block's columns hold exactly its rows, in order.
  const int* outer = D->outerIndexPtr();
  const int* inner = D->innerIndexPtr();
  double* values = D->valuePtr();
  const auto entry = [&](int i, int j) -> double& {
    return values[outer[j] + (i - inner[outer[j]])];
  };
  for (int i = 0; i < zero_; ++i) entry(i, i) = 1.0;
  for (int i = zero_; i < zero_ + nonnegative_; ++i) entry(i, i) = v[i] > 0.0 ? 1.0 : 0.0;
  for (const Block& b : soc_) {
    const int o = b.offset, k = b.dim;
    const double v0 = v[o];
    const double r = v.segment(o + 1, k - 1).norm();
    const bool inside = r <= v0, opposite = r <= -v0;
    const double ratio = inside || opposite ? 0.0 : v0 / r;
    for (int j = 0; j < k; ++j) {
      for (int i = 0; i < k; ++i) {
        double value;
        if (inside || opposite) {
          value = inside && i == j ? 1.0 : 0.0;
        } else if (i == 0 && j == 0) {
          value = 0.5;
        } else if (i == 0 || j == 0) {
          value = 0.5 * v[o + i + j] / r;
        } else {
          value =
              (i == j ? 0.5 * (1.0 + ratio) : 0.0) - 0.5 * ratio * (v[o + i] / r) * (v[o + j] / r);
        }
        entry(o + i, o + j) = value;
      }
    }
  }
  for (const Block& b : psd_) {
    const int p = b.side;
    Eigen::MatrixXd V(p, p), E(p, p);
    Smat(v.data() + b.offset, p, &V);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(V);
    const Eigen::VectorXd& th = eig.eigenvalues();
    const Eigen::MatrixXd& Q = eig.eigenvectors();
    Eigen::MatrixXd B(p, p);
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < p; ++j) {
        const double pi = std::max(th[i], 0.0), pj = std::max(th[j], 0.0);
        B(i, j) = th[i] != th[j] ? (pi - pj) / (th[i] - th[j]) : (th[i] > 0.0 ? 1.0 : 0.0);
      }
    }
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(b.dim), col(b.dim);
    for (int c = 0; c < b.dim; ++c) {
      unit.setZero();
      unit[c] = 1.0;
      Smat(unit.data(), p, &E);
      const Eigen::MatrixXd T = Q * (B.cwiseProduct(Q.transpose() * E * Q)) * Q.transpose();
      Svec(T, col.data());
      for (int r = 0; r < b.dim; ++r) entry(b.offset + r, b.offset + c) = col[r];
    }
  }
}

template <typename Svd>
bool ConeSet::SetNtScaling(const Svd& svd, const Eigen::MatrixXd& Ls, const Eigen::MatrixXd& Lz,
                           PsdScaling* sc) {
  // L_zᵀ L_s = U Λ Vᵀ:  R = L_s V Λ^{−1/2},  R⁻¹ = Λ^{−1/2} Uᵀ L_zᵀ,  Q = R Rᵀ,  T = R⁻ᵀ R⁻¹.
  sc->lambda = svd.singularValues();
  if (!(sc->lambda.minCoeff() > 0.0)) return false;
  const Eigen::VectorXd inv_sqrt = sc->lambda.array().rsqrt();
  sc->R.noalias() = Ls * svd.matrixV();
  sc->R = sc->R * inv_sqrt.asDiagonal();
  sc->Rinv.noalias() = svd.matrixU().transpose() * Lz.transpose();
  sc->Rinv = inv_sqrt.asDiagonal() * sc->Rinv;
  // Q and T are symmetric: one triangle by a rank update, then mirrored.
  sc->Q.setZero(sc->R.rows(), sc->R.rows());
  sc->Q.selfadjointView<Eigen::Lower>().rankUpdate(sc->R);
  sc->Q.triangularView<Eigen::StrictlyUpper>() = sc->Q.transpose();
  sc->T.setZero(sc->R.rows(), sc->R.rows());
  sc->T.selfadjointView<Eigen::Lower>().rankUpdate(sc->Rinv.transpose());
  sc->T.triangularView<Eigen::StrictlyUpper>() = sc->T.transpose();
  return true;
}

bool ConeSet::UpdateScaling(const Eigen::VectorXd& s, const Eigen::VectorXd& z) {
  lambda_.head(zero_).setZero();
  for (int i = zero_; i < zero_ + nonnegative_; ++i) {
    if (!(s[i] > 0.0) || !(z[i] > 0.0)) return false;
    w_[i] = std::sqrt(s[i] / z[i]);
    lambda_[i] = std::sqrt(s[i] * z[i]);
  }
  bool interior = true;  // Cleared at the first cone where s or z is not interior.
  ForEachSecondOrder(soc_, [&](size_t c, int o, auto k) {
    if (!interior) return;
    const double* sp = s.data() + o;
    const double* zp = z.data() + o;
    const double s_res = SocResidual(sp, k), z_res = SocResidual(zp, k);
    if (!(s_res > 0.0) || !(z_res > 0.0) || sp[0] <= 0.0 || zp[0] <= 0.0) {
      interior = false;
      return;
    }
    const double s_norm = std::sqrt(s_res), z_norm = std::sqrt(z_res);
    double dot = 0.0;
    for (int i = 0; i < k; ++i) dot += sp[i] * zp[i];
    const double gamma = std::sqrt(0.5 * (1.0 + dot / (s_norm * z_norm)));
    // w̄ = (s̄ + J z̄)/(2γ), then v = (w̄ + e)/√(2(w̄₀ + 1)) stored in w_.
    double* w = w_.data() + o;
    const double wbar0 = (sp[0] / s_norm + zp[0] / z_norm) / (2.0 * gamma);
    const double v_scale = 1.0 / std::sqrt(2.0 * (wbar0 + 1.0));
    w[0] = (wbar0 + 1.0) * v_scale;
    for (int i = 1; i < k; ++i) w[i] = (sp[i] / s_norm - zp[i] / z_norm) / (2.0 * gamma) * v_scale;
    const double eta = std::sqrt(s_norm / z_norm);
    eta_[c] = eta;
    inv_eta_[c] = 1.0 / eta;
    double* l = lambda_.data() + o;
    SocApplyW(w, eta, k, zp, l);
    lambda_residual_[c] = SocResidual(l, k);
  });
  if (!interior) return false;
  for (size_t c = 0; c < psd_.size(); ++c) {
    const Block& b = psd_[c];
    PsdScaling& sc = psd_scaling_[c];
    const int p = b.side;
    Smat(s.data() + b.offset, p, &sc.work1);
    Smat(z.data() + b.offset, p, &sc.work2);
    Eigen::LLT<Eigen::MatrixXd> llt_s(sc.work1), llt_z(sc.work2);
    if (llt_s.info() != Eigen::Success || llt_z.info() != Eigen::Success) return false;
    const Eigen::MatrixXd Ls = llt_s.matrixL();
    const Eigen::MatrixXd Lz = llt_z.matrixL();
    // Jacobi SVD for small cones; divide and conquer (much faster for large p) otherwise.
    sc.work3.noalias() = Lz.transpose() * Ls;
    const bool ok = p <= kJacobiSvdMaxSide
                        ? SetNtScaling(Eigen::JacobiSVD<Eigen::MatrixXd>(
                                           sc.work3, Eigen::ComputeFullU | Eigen::ComputeFullV),
                                       Ls, Lz, &sc)
                        : SetNtScaling(Eigen::BDCSVD<Eigen::MatrixXd>(
                                           sc.work3, Eigen::ComputeFullU | Eigen::ComputeFullV),
                                       Ls, Lz, &sc);
    if (!ok) return false;
    sc.work1.setZero();
    sc.work1.diagonal() = sc.lambda;
    Svec(sc.work1, lambda_.data() + b.offset);
  }
  return true;
}

void ConeSet::ApplyScaling(ScalingKind kind, const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  const bool inverse = kind == ScalingKind::kWinv || kind == ScalingKind::kWinvT;
  out->head(zero_).setZero();
  for (int i = zero_; i < zero_ + nonnegative_; ++i) {
    (*out)[i] = inverse ? v[i] / w_[i] : v[i] * w_[i];
  }
  ForEachSecondOrder(soc_, [&](size_t c, int o, auto k) {
    const double* w = w_.data() + o;
    const double* vp = v.data() + o;
    double* op = out->data() + o;
    if (!inverse) {
      SocApplyW(w, eta_[c], k, vp, op);
    } else {
      SocApplyWinv(w, inv_eta_[c], k, vp, op);
    }
  });
  for (size_t c = 0; c < psd_.size(); ++c) {
    const Block& b = psd_[c];
    PsdScaling& sc = psd_scaling_[c];
    Smat(v.data() + b.offset, b.side, &sc.work1);
    // out = Mᵀ X M with M = R, Rᵀ, R⁻¹, R⁻ᵀ for W, Wᵀ, W⁻¹, W⁻ᵀ.
    switch (kind) {
      case ScalingKind::kW:
        sc.work2.noalias() = sc.work1 * sc.R;
        sc.work3.noalias() = sc.R.transpose() * sc.work2;
        break;
      case ScalingKind::kWt:
        sc.work2.noalias() = sc.work1 * sc.R.transpose();
        sc.work3.noalias() = sc.R * sc.work2;
        break;
      case ScalingKind::kWinv:
        sc.work2.noalias() = sc.work1 * sc.Rinv;
        sc.work3.noalias() = sc.Rinv.transpose() * sc.work2;
        break;
      case ScalingKind::kWinvT:
        sc.work2.noalias() = sc.work1 * sc.Rinv.transpose();
        sc.work3.noalias() = sc.Rinv * sc.work2;
        break;
    }
    Svec(sc.work3, out->data() + b.offset);
  }
}

void ConeSet::ApplyW(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  ApplyScaling(ScalingKind::kW, v, out);
}
void ConeSet::ApplyWt(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  ApplyScaling(ScalingKind::kWt, v, out);
}
void ConeSet::ApplyWinv(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  ApplyScaling(ScalingKind::kWinv, v, out);
}
void ConeSet::ApplyWinvT(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  ApplyScaling(ScalingKind::kWinvT, v, out);
}

void ConeSet::ApplyH(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  out->head(zero_).setZero();
  for (int i = zero_; i < zero_ + nonnegative_; ++i) (*out)[i] = v[i] * w_[i] * w_[i];
  ForEachSecondOrder(soc_, [&](size_t c, int o, auto k) {
    // W² x with W = η (2 v vᵀ − J), applied twice.
    const double* w = w_.data() + o;
    double* op = out->data() + o;
    SocApplyW(w, eta_[c], k, v.data() + o, op);
    SocApplyW(w, eta_[c], k, op, op);
  });
  for (size_t c = 0; c < psd_.size(); ++c) {
    // H(X) = Q X Q with Q = R Rᵀ.
    const Block& b = psd_[c];
    PsdScaling& sc = psd_scaling_[c];
    Smat(v.data() + b.offset, b.side, &sc.work1);
    sc.work2.noalias() = sc.Q * sc.work1;
    sc.work3.noalias() = sc.work2 * sc.Q;
    Svec(sc.work3, out->data() + b.offset);
  }
}

void ConeSet::ApplyHinv(const Eigen::VectorXd& v, Eigen::VectorXd* out) const {
  out->head(zero_).setZero();
  for (int i = zero_; i < zero_ + nonnegative_; ++i) (*out)[i] = v[i] / (w_[i] * w_[i]);
  ForEachSecondOrder(soc_, [&](size_t c, int o, auto k) {
    // W⁻² x with W⁻¹ = η⁻¹ (2 J v vᵀ J − J), applied twice.
    const double* w = w_.data() + o;
    double* op = out->data() + o;
    SocApplyWinv(w, inv_eta_[c], k, v.data() + o, op);
    SocApplyWinv(w, inv_eta_[c], k, op, op);
  });
  for (size_t c = 0; c < psd_.size(); ++c) {
    // H⁻¹(X) = T X T with T = R⁻ᵀ R⁻¹.
    const Block& b = psd_[c];
    PsdScaling& sc = psd_scaling_[c];
    Smat(v.data() + b.offset, b.side, &sc.work1);
    sc.work2.noalias() = sc.T * sc.work1;
    sc.work3.noalias() = sc.work2 * sc.T;
    Svec(sc.work3, out->data() + b.offset);
  }
}

void ConeSet::JordanProduct(const Eigen::VectorXd& u, const Eigen::VectorXd& v,
                            Eigen::VectorXd* out) const {
  out->head(zero_).setZero();
  for (int i = zero_; i < zero_ + nonnegative_; ++i) (*out)[i] = u[i] * v[i];
  ForEachSecondOrder(soc_, [&](size_t, int o, auto k) {
    const double* up = u.data() + o;
    const double* vp = v.data() + o;
    double* op = out->data() + o;
    double dot = 0.0;
    for (int i = 0; i < k; ++i) dot += up[i] * vp[i];
    for (int i = 1; i < k; ++i) op[i] = up[0] * vp[i] + vp[0] * up[i];
    op[0] = dot;
  });
  for (size_t c = 0; c < psd_.size(); ++c) {
    const Block& b = psd_[c];
    PsdScaling& sc = psd_scaling_[c];
    Smat(u.data() + b.offset, b.side, &sc.work1);
    Smat(v.data() + b.offset, b.side, &sc.work2);
    sc.work3.noalias() = 0.5 * sc.work1 * sc.work2;
    sc.work3 += sc.work3.transpose().eval();
    Svec(sc.work3, out->data() + b.offset);
  }
}

void ConeSet::LambdaSquared(Eigen::VectorXd* out) const { JordanProduct(lambda_, lambda_, out); }

void ConeSet::LambdaDivide(const Eigen::VectorXd& r, Eigen::VectorXd* out) const {
  out->head(zero_).setZero();
  for (int i = zero_; i < zero_ + nonnegative_; ++i) (*out)[i] = r[i] / lambda_[i];
  ForEachSecondOrder(soc_, [&](size_t c, int o, auto k) {
    // L(λ) x = r with L(λ) = [λ₀ λ₁ᵀ; λ₁ λ₀ I]: x₀ = (λ₀ r₀ − λ₁ᵀ r₁) / ρ, x₁ = (r₁ − x₀ λ₁) / λ₀,
    // ρ = λ₀² − ‖λ₁‖².
    const double* l = lambda_.data() + o;
    const double* rp = r.data() + o;
    double* op = out->data() + o;
    const double rho = lambda_residual_[c];
    double dot = 0.0;
    for (int i = 1; i < k; ++i) dot += l[i] * rp[i];
    const double x0 = (l[0] * rp[0] - dot) / rho;
    for (int i = 1; i < k; ++i) op[i] = (rp[i] - x0 * l[i]) / l[0];
    op[0] = x0;
  });
  for (size_t c = 0; c < psd_.size(); ++c) {
    // (Λ X + X Λ) / 2 = R  ⇔  X_ij = 2 R_ij / (λ_i + λ_j); svec scaling is entrywise.
    const Block& b = psd_[c];
    const Eigen::VectorXd& lam = psd_scaling_[c].lambda;
    int k = b.offset;
    for (int j = 0; j < b.side; ++j) {
      for (int i = j; i < b.side; ++i, ++k) (*out)[k] = 2.0 * r[k] / (lam[i] + lam[j]);
    }
  }
}

double ConeSet::StepLength(const Eigen::VectorXd& d, double alpha_max) const {
  double alpha = alpha_max;
  for (int i = zero_; i < zero_ + nonnegative_; ++i) {
    if (d[i] < 0.0) alpha = std::min(alpha, -lambda_[i] / d[i]);
  }
  ForEachSecondOrder(soc_, [&](size_t c, int o, auto k) {
    const double* l = lambda_.data() + o;
    const double* dp = d.data() + o;
    double b_coef = l[0] * dp[0];
    for (int i = 1; i < k; ++i) b_coef -= l[i] * dp[i];
    alpha =
        std::min(alpha, FirstPositiveRoot(SocResidual(dp, k), 2.0 * b_coef, lambda_residual_[c]));
    // The residual t² − ‖x‖² is positive on −Q too: t must stay positive as well.
    if (dp[0] < 0.0) alpha = std::min(alpha, -l[0] / dp[0]);
  });
  for (size_t c = 0; c < psd_.size(); ++c) {
    // Λ + α D ⪰ 0  ⇔  I + α Λ^{−1/2} D Λ^{−1/2} ⪰ 0.
    const Block& b = psd_[c];
    PsdScaling& sc = psd_scaling_[c];
    Smat(d.data() + b.offset, b.side, &sc.work1);
    const Eigen::VectorXd inv_sqrt = sc.lambda.array().rsqrt();
    sc.work1 = inv_sqrt.asDiagonal() * sc.work1 * inv_sqrt.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sc.work1, Eigen::EigenvaluesOnly);
    const double min_eig = eig.eigenvalues()[0];
    if (min_eig < 0.0) alpha = std::min(alpha, -1.0 / min_eig);
  }
  return alpha;
}

void ConeSet::ScaleRowsWinvT(const Eigen::MatrixXd& A, Eigen::MatrixXd* G) const {
  const int n = static_cast<int>(A.cols());
  const Eigen::Index lda = A.outerStride(), ldg = G->outerStride();
  for (int j = 0; j < n; ++j) {
    const double* a = A.col(j).data();
    double* g = G->col(j).data() - zero_;
    for (int i = zero_; i < zero_ + nonnegative_; ++i) g[i] = a[i] / w_[i];
  }
  // Cone by cone, so that each cone's scaling is loaded once for all columns (W⁻ᵀ = W⁻¹ there).
  ForEachSecondOrder(soc_, [&](size_t c, int o, auto k) {
    const double* w = w_.data() + o;
    const double* a = A.data() + o;
    double* g = G->data() + (o - zero_);
    for (int j = 0; j < n; ++j, a += lda, g += ldg) SocApplyWinv(w, inv_eta_[c], k, a, g);
  });
  for (int j = 0; j < n; ++j) {
    const double* a = A.col(j).data();
    double* g = G->col(j).data() - zero_;
    for (size_t c = 0; c < psd_.size(); ++c) {
      const Block& b = psd_[c];
      PsdScaling& sc = psd_scaling_[c];
      Smat(a + b.offset, b.side, &sc.work1);
      sc.work2.noalias() = sc.work1 * sc.Rinv.transpose();
      sc.work3.noalias() = sc.Rinv * sc.work2;
      Svec(sc.work3, g + b.offset);
    }
  }
}

void ConeSet::SecondOrderHBlock(int c, Eigen::Ref<Eigen::MatrixXd> H) const {
  const Block& block = soc_[c];
  const int k = block.dim;
  const double* w = w_.data() + block.offset;
  double ww = 0.0;
  for (int i = 0; i < k; ++i) ww += w[i] * w[i];
  const double eta2 = eta_[c] * eta_[c];
  const auto jw = [w](int i) { return i == 0 ? w[0] : -w[i]; };
  for (int j = 0; j < k; ++j) {
    for (int i = 0; i < k; ++i) {
      H(i, j) = eta2 * (4.0 * ww * w[i] * w[j] - 2.0 * (w[i] * jw(j) + jw(i) * w[j]) +
                        (i == j ? 1.0 : 0.0));
    }
  }
}

double ConeSet::SecondOrderHinv(int c, double* u) const {
  const Block& block = soc_[c];
  const double* v = w_.data() + block.offset;
  u[0] = 2.0 * v[0] * v[0] - 1.0;
  for (int i = 1; i < block.dim; ++i) u[i] = -2.0 * v[0] * v[i];
  return 1.0 / (eta_[c] * eta_[c]);
}

void ConeSet::PsdHBlock(int c, Eigen::Ref<Eigen::MatrixXd> H) const {
  // H(X) = Q X Q, Q = R Rᵀ: the svec basis element of (i, j) maps to
  // q_i q_iᵀ (i = j) or (q_i q_jᵀ + q_j q_iᵀ) / √2 (i ≠ j).
  const Block& block = psd_[c];
  const PsdScaling& sc = psd_scaling_[c];
  const int p = block.side;
  const Eigen::MatrixXd& Q = sc.Q;
  Eigen::MatrixXd X(p, p);
  int col = 0;
  for (int j = 0; j < p; ++j) {
    for (int i = j; i < p; ++i, ++col) {
      if (i == j) {
        X.noalias() = Q.col(i) * Q.col(i).transpose();
      } else {
        X.noalias() =
            (Q.col(i) * Q.col(j).transpose() + Q.col(j) * Q.col(i).transpose()) / std::sqrt(2.0);
      }
      Svec(X, H.col(col).data());
    }
  }
}

}  // namespace contactplan::opt
