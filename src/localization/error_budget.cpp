#include "ceiling_lamp_nav/localization/error_budget.h"

#include "ceiling_lamp_nav/localization/lamp_bias_states.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

namespace
{
using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;

void removeRowsCols(Eigen::MatrixXd* m, int r, int n)
{
  const int N = static_cast<int>(m->rows());
  const int tail = N - r - n;
  if (tail > 0)
  {
    m->middleRows(r, tail) = m->bottomRows(tail).eval();
    m->middleCols(r, tail) = m->rightCols(tail).eval();
  }
  m->conservativeResize(N - n, N - n);
}

void growZero(Eigen::MatrixXd* m, int n)
{
  const int N = static_cast<int>(m->rows());
  m->conservativeResize(N + n, N + n);
  m->rightCols(n).setZero();
  m->bottomRows(n).setZero();
}

void predictPiece(const Eigen::Matrix<double, 6, 6>& F, Eigen::MatrixXd* M)
{
  M->topLeftCorner<6, 6>() = (F * M->topLeftCorner<6, 6>() * F.transpose()).eval();
  const int nb = static_cast<int>(M->cols()) - 6;
  if (nb > 0)
  {
    M->topRightCorner(6, nb) = (F * M->topRightCorner(6, nb)).eval();
    M->bottomLeftCorner(nb, 6) = M->topRightCorner(6, nb).transpose();
  }
}
}  // namespace

void ErrorBudget::clear()
{
  prior_.resize(0, 0);
  for (Eigen::MatrixXd& m : piece_)
    m.resize(0, 0);
  xx_.setZero();
  xy_.setZero();
  n_ = 0.0;
  theta_.setOnes();
}

void ErrorBudget::reset(const Eigen::MatrixXd& P)
{
  prior_ = P;
  for (Eigen::MatrixXd& m : piece_)
    m.setZero(P.rows(), P.cols());
}

void ErrorBudget::predict(const Eigen::Matrix<double, 6, 6>& F, const Eigen::Matrix<double, 6, 6>& Q_unit)
{
  if (!active())
    return;
  predictPiece(F, &prior_);
  for (Eigen::MatrixXd& m : piece_)
    predictPiece(F, &m);
  piece_[Process].topLeftCorner<6, 6>() += Q_unit;
}

void ErrorBudget::decaySlot(int k, double rho, const Eigen::Matrix3d& B_unit)
{
  if (!active() || 9 + 3 * k > dimension())
    return;  // out of step with the state: the next update restarts it
  const int r = 6 + 3 * k;
  for (Eigen::MatrixXd* m : { &prior_, &piece_[0], &piece_[1], &piece_[2] })
  {
    m->middleRows<3>(r) *= rho;
    m->middleCols<3>(r) *= rho;
  }
  piece_[Bias].block<3, 3>(r, r) += (1.0 - rho * rho) * B_unit;
}

void ErrorBudget::appendSlot(const Eigen::Matrix3d& B_unit)
{
  if (!active())
    return;
  for (Eigen::MatrixXd* m : { &prior_, &piece_[0], &piece_[1], &piece_[2] })
    growZero(m, 3);
  piece_[Bias].bottomRightCorner<3, 3>() = B_unit;
}

void ErrorBudget::removeSlot(int k)
{
  if (!active() || 9 + 3 * k > dimension())
    return;
  for (Eigen::MatrixXd* m : { &prior_, &piece_[0], &piece_[1], &piece_[2] })
    removeRowsCols(m, 6 + 3 * k, 3);
}

void ErrorBudget::addInnovation(const Eigen::Vector3d& nu, const Eigen::Matrix3d& S, int m, const Eigen::Matrix3d& Hi,
                                int c, const Eigen::Matrix3d& R_unit, const Eigen::Matrix3d& B_unit)
{
  if (!active() || c >= dimension())
    return;
  // Whitened by the filter's S = L Lᵀ: w = L⁻¹ nu has E[w wᵀ] = L⁻¹ (S_0 + sum theta_s S_s) L⁻ᵀ.
  // Every entry of w wᵀ (not only its trace, the NIS) is matched: the sources' covariances have
  // different shapes, which is what tells them apart when their traces move together (a filter
  // in steady state has the same traces in every image).
  const Eigen::Matrix3d S0 = lampCovarianceBlock(Hi, prior_, c);
  const Eigen::Matrix3d Sq = lampCovarianceBlock(Hi, piece_[Process], c);
  const Eigen::Matrix3d Sb = lampCovarianceBlock(Hi, piece_[Bias], c) + B_unit;
  const Eigen::Matrix3d Sw = lampCovarianceBlock(Hi, piece_[White], c) + R_unit;
  const Eigen::LLT<Block> llt{ Block(S.topLeftCorner(m, m)) };
  if (llt.info() != Eigen::Success)
    return;
  auto white = [&](const Eigen::Matrix3d& M) {
    const Block A = llt.matrixL().solve(Block(M.topLeftCorner(m, m)));
    return Block(llt.matrixL().solve(Block(A.transpose())));
  };
  const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> w = llt.matrixL().solve(
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>(nu.head(m)));
  const Block Y = w * w.transpose() - white(S0);
  const Block Xq = white(Sq), Xb = white(Sb), Xw = white(Sw);
  if (!Y.allFinite() || !Xq.allFinite() || !Xb.allFinite() || !Xw.allFinite())
    return;
  const double f = 1.0 - 1.0 / std::max(1.0, p_.window);
  xx_ *= f;
  xy_ *= f;
  for (int a = 0; a < m; ++a)
    for (int b = a; b < m; ++b)
    {
      const double k = a == b ? 1.0 : 2.0;  // the Frobenius norm counts an off-diagonal pair twice
      const Eigen::Vector3d x(Xq(a, b), Xb(a, b), Xw(a, b));
      xx_ += k * x * x.transpose();
      xy_ += k * x * Y(a, b);
    }
  n_ = f * n_ + 1.0;
}

void ErrorBudget::update(const Eigen::MatrixXd& X, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Mw,
                         const Eigen::MatrixXd& Mb)
{
  if (!active() || X.rows() != dimension())
    return;
  const int N = dimension();
  // The error after the update: (I - K H) e + K v, K H = X G, K R Kᵀ = X Hᵀ W R W H X.
  const Eigen::MatrixXd L = Eigen::MatrixXd::Identity(N, N) - X * G;
  for (Eigen::MatrixXd* m : { &prior_, &piece_[0], &piece_[1], &piece_[2] })
    *m = (L * *m * L.transpose()).eval();
  piece_[White] += X * Mw * X.transpose();
  piece_[Bias] += X * Mb * X.transpose();
  for (Eigen::MatrixXd* m : { &prior_, &piece_[0], &piece_[1], &piece_[2] })
    *m = (0.5 * (*m + m->transpose())).eval();
  solve();
}

void ErrorBudget::solve()
{
  // Least squares of y = xᵀ theta over the lamps, ridged toward theta = 1 by prior_weight lamps'
  // worth of each source's mean x², theta kept in [min_scale, max_scale] (a bound reached fixes
  // that size and the others are fitted again). A source without evidence keeps 1.
  Eigen::Vector3d theta = Eigen::Vector3d::Ones();
  bool fixed[kSources] = { false, false, false };
  const double n = std::max(1.0, n_);
  Eigen::Matrix3d M = xx_;
  Eigen::Vector3d v = xy_;
  for (int s = 0; s < kSources; ++s)
  {
    const double ridge = p_.prior_weight * xx_(s, s) / n;
    M(s, s) += ridge;
    v(s) += ridge;
    fixed[s] = !(xx_(s, s) > 0.0);
  }
  for (int pass = 0; pass < kSources; ++pass)
  {
    int free_n = 0;
    int idx[kSources];
    for (int s = 0; s < kSources; ++s)
      if (!fixed[s])
        idx[free_n++] = s;
    if (free_n == 0)
      break;
    Eigen::MatrixXd Mf(free_n, free_n);
    Eigen::VectorXd vf(free_n);
    for (int i = 0; i < free_n; ++i)
    {
      vf(i) = v(idx[i]);
      for (int s = 0; s < kSources; ++s)
        if (fixed[s])
          vf(i) -= M(idx[i], s) * theta(s);
      for (int j = 0; j < free_n; ++j)
        Mf(i, j) = M(idx[i], idx[j]);
    }
    const Eigen::VectorXd sol = Mf.ldlt().solve(vf);
    bool clamped = false;
    for (int i = 0; i < free_n; ++i)
    {
      const double t = std::isfinite(sol(i)) ? sol(i) : 1.0;
      theta(idx[i]) = std::clamp(t, p_.min_scale, p_.max_scale);
      if (theta(idx[i]) != t)
      {
        fixed[idx[i]] = true;
        clamped = true;
      }
    }
    if (!clamped)
      break;
  }
  theta_ = theta;
}

Eigen::MatrixXd ErrorBudget::covariance() const
{
  Eigen::MatrixXd C = prior_;
  for (int s = 0; s < kSources; ++s)
    C += theta_(s) * piece_[s];
  return C;
}

Eigen::Matrix3d ErrorBudget::predictedPoseCovariance(const Eigen::Matrix<double, 6, 6>& F,
                                                     const Eigen::Matrix<double, 6, 6>& Q_unit) const
{
  const Eigen::Matrix<double, 6, 6> C = covariance().topLeftCorner<6, 6>();
  const Eigen::Matrix<double, 6, 6> Cp = F * C * F.transpose() + theta_(Process) * Q_unit;
  return Cp.topLeftCorner<3, 3>();
}

}  // namespace ceiling_lamp_nav
