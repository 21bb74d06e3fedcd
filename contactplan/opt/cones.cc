#include "contactplan/opt/cones.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace contactplan::opt {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Second-order cone residual u₀² − ‖u₁‖², computed as (u₀ − ‖u₁‖)(u₀ + ‖u₁‖).
double SocResidual(const double* u, int k) {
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

// Smallest α > 0 with f(α) = aα² + bα + c = 0 (c > 0), or +∞ if f stays positive.
double FirstPositiveRoot(double a, double b, double c) {
  const double scale = std::max({std::abs(a), std::abs(b), c});
  if (std::abs(a) <= 1e-15 * scale) return b < 0.0 ? -c / b : kInf;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return kInf;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double alpha = kInf;
  const double r1 = q / a;
  const double r2 = q != 0.0 ? c / q : kInf;
  if (r1 > 0.0) alpha = std::min(alpha, r1);
  if (r2 > 0.0) alpha = std::min(alpha, r2);
  return alpha;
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
    scaling.work1.resize(p, p);
    scaling.work2.resize(p, p);
    scaling.work3.resize(p, p);
    scaling.lambda = Eigen::VectorXd::Ones(p);
    psd_scaling_.push_back(std::move(scaling));
  }
  m_ = offset;
  w_ = Eigen::VectorXd::Ones(m_);
  eta_.assign(soc_.size(), 1.0);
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
  for (const Block& b : soc_) result = std::min(result, SocMinEigenvalue(u.data() + b.offset, b.dim));
  for (size_t c = 0; c < psd_.size(); ++c) {
    const Block& b = psd_[c];
    Eigen::MatrixXd X(b.side, b.side);
    Smat(u.data() + b.offset, b.side, &X);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(X, Eigen::EigenvaluesOnly);
    result = std::min(result, eig.eigenvalues()[0]);
  }
  return result;
}

void ConeSet::ShiftToInterior(Eigen::VectorXd* u, double margin) const {
  if (nonnegative_ > 0) {
    auto seg = u->segment(zero_, nonnegative_);
    const double alpha = seg.minCoeff();
    if (alpha < margin) seg.array() += 1.0 - alpha;
  }
  for (const Block& b : soc_) {
    const double alpha = SocMinEigenvalue(u->data() + b.offset, b.dim);
    if (alpha < margin) (*u)[b.offset] += 1.0 - alpha;
  }
  for (const Block& b : psd_) {
    Eigen::MatrixXd X(b.side, b.side);
    Smat(u->data() + b.offset, b.side, &X);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(X, Eigen::EigenvaluesOnly);
    const double alpha = eig.eigenvalues()[0];
    if (alpha < margin) {
      int k = b.offset;
      for (int j = 0; j < b.side; ++j) {
        (*u)[k] += 1.0 - alpha;
        k += b.side - j;
      }
    }
  }
}

bool ConeSet::UpdateScaling(const Eigen::VectorXd& s, const Eigen::VectorXd& z) {
  lambda_.head(zero_).setZero();
  for (int i = zero_; i < zero_ + nonnegative_; ++i) {
    if (!(s[i] > 0.0) || !(z[i] > 0.0)) return false;
    w_[i] = std::sqrt(s[i] / z[i]);
    lambda_[i] = std::sqrt(s[i] * z[i]);
  }
  for (size_t c = 0; c < soc_.size(); ++c) {
    const int o = soc_[c].offset, k = soc_[c].dim;
    const double* sp = s.data() + o;
    const double* zp = z.data() + o;
    const double s_res = SocResidual(sp, k), z_res = SocResidual(zp, k);
    if (!(s_res > 0.0) || !(z_res > 0.0) || sp[0] <= 0.0 || zp[0] <= 0.0) return false;
    const double s_norm = std::sqrt(s_res), z_norm = std::sqrt(z_res);
    double dot = 0.0;
    for (int i = 0; i < k; ++i) dot += sp[i] * zp[i];
    const double gamma = std::sqrt(0.5 * (1.0 + dot / (s_norm * z_norm)));
    double* w = w_.data() + o;
    w[0] = (sp[0] / s_norm + zp[0] / z_norm) / (2.0 * gamma);
    for (int i = 1; i < k; ++i) w[i] = (sp[i] / s_norm - zp[i] / z_norm) / (2.0 * gamma);
    const double eta = std::sqrt(s_norm / z_norm);
    eta_[c] = eta;
    double t = 0.0;
    for (int i = 0; i < k; ++i) t += w[i] * zp[i];
    double* l = lambda_.data() + o;
    l[0] = eta * (2.0 * w[0] * t - zp[0]);
    for (int i = 1; i < k; ++i) l[i] = eta * (2.0 * w[i] * t + zp[i]);
  }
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
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(Lz.transpose() * Ls,
                                          Eigen::ComputeFullU | Eigen::ComputeFullV);
    sc.lambda = svd.singularValues();
    if (!(sc.lambda.minCoeff() > 0.0)) return false;
    const Eigen::VectorXd inv_sqrt = sc.lambda.array().rsqrt();
    sc.R.noalias() = Ls * svd.matrixV();
    sc.R = sc.R * inv_sqrt.asDiagonal();
    sc.Rinv.noalias() = svd.matrixU().transpose() * Lz.transpose();
    sc.Rinv = inv_sqrt.asDiagonal() * sc.Rinv;
    sc.work1.setZero();
    sc.work1.diagonal() = sc.lambda;
    Svec(sc.work1, lambda_.data() + b.offset);
  }
  return true;
}

