#include "ceiling_lamp_nav/vision/shape_recovery.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

RectangleEstimate fitRectangle(const EdgePoint* points, size_t count, const RectangleEstimate& init, bool fix_size,
                               double outlier_px, int iterations)
{
  RectangleEstimate est = init;
  est.ok = false;
  const int np = fix_size ? 3 : 5;
  // a row crossing measures a side well when the side is within ~50 deg of vertical
  const double kCond = std::sin(40.0 * M_PI / 180.0);
  for (int it = 0; it < iterations; ++it)
  {
    const double c = std::cos(est.theta), s = std::sin(est.theta);
    const double hl = 0.5 * est.length, hw = 0.5 * est.width;
    Eigen::Matrix<double, 5, 5> H = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> g = Eigen::Matrix<double, 5, 1>::Zero();
    double sum_r2 = 0.0;
    int n = 0, n_long = 0, n_end = 0;
    const bool reject = it >= std::min(3, iterations - 1);
    for (size_t i = 0; i < count; ++i)
    {
      const double du = points[i].u - est.u, dv = points[i].v - est.v;
      const double a = c * du + s * dv;   // along the long axis
      const double b = -s * du + c * dv;  // across
      const double d_long = std::abs(std::abs(b) - hw);
      const double d_end = std::abs(std::abs(a) - hl);
      const bool on_long = d_long <= d_end;
      // direction of the side in the image: long sides along theta, ends across
      const double side_sin = on_long ? std::abs(s) : std::abs(c);  // |sin| of the side's angle to +u
      const double side_cos = on_long ? std::abs(c) : std::abs(s);
      if (points[i].kind == 0 && side_sin < kCond)
        continue;
      if (points[i].kind == 1 && side_cos < kCond)
        continue;
      Eigen::Matrix<double, 5, 1> J = Eigen::Matrix<double, 5, 1>::Zero();
      double r;
      if (on_long)
      {
        const double sb = b >= 0 ? 1.0 : -1.0;
        r = sb * b - hw;
        J(0) = sb * s;
        J(1) = -sb * c;
        J(2) = -sb * a;
        J(4) = -0.5;
      }
      else
      {
        const double sa = a >= 0 ? 1.0 : -1.0;
        r = sa * a - hl;
        J(0) = -sa * c;
        J(1) = -sa * s;
        J(2) = sa * b;
        J(3) = -0.5;
      }
      if (reject && std::abs(r) > outlier_px)
        continue;
      // J has one zero among the size entries: accumulate the upper triangle by hand
      for (int p = 0; p < 5; ++p)
      {
        if (J(p) == 0.0)
          continue;
        g(p) += J(p) * r;
        for (int q = p; q < 5; ++q)
          H(p, q) += J(p) * J(q);
      }
      sum_r2 += r * r;
      ++n;
      (on_long ? n_long : n_end)++;
    }
    if (n < 8 || n_long < 3)
      return est;
    for (int p = 0; p < 5; ++p)
      for (int q = 0; q < p; ++q)
        H(p, q) = H(q, p);
    // fixed-size algebra only: the per-frame path must not allocate
    Eigen::Matrix<double, 5, 1> delta = Eigen::Matrix<double, 5, 1>::Zero();
    Eigen::Matrix<double, 5, 5> Hi = Eigen::Matrix<double, 5, 5>::Zero();
    if (fix_size)
    {
      Eigen::Matrix3d Hs = H.topLeftCorner<3, 3>();
      Hs.diagonal().array() += 1e-9;
      Hi.topLeftCorner<3, 3>() = Hs.inverse();
    }
    else
    {
      Eigen::Matrix<double, 5, 5> Hs = H;
      Hs.diagonal().array() += 1e-9;
      Hi = Hs.inverse();
    }
    delta = -Hi * g;
    if (!delta.allFinite())
      return est;
    est.u += delta(0);
    est.v += delta(1);
    est.theta += delta(2);
    if (!fix_size)
    {
      est.length = std::max(1.0, est.length + delta(3));
      est.width = std::max(1.0, est.width + delta(4));
    }
    est.inliers = n;
    est.rms = std::sqrt(sum_r2 / n);
    const double sigma2 = std::max(sum_r2 / std::max(1, n - np), 0.01);
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q)
        est.cov[r][q] = Hi(r, q) * sigma2;
    est.ok = n_end + n_long >= 8;
    if (it >= std::min(3, iterations - 1) && delta.head(3).norm() < 1e-4)
      break;
  }
  if (est.width > est.length)
  {
    std::swap(est.width, est.length);
    est.theta += M_PI / 2;
  }
  est.theta = wrapAxisAngle(est.theta);
  return est;
}

}  // namespace ceiling_lamp_nav
