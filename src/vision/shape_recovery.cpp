#include "ceiling_lamp_nav/vision/shape_recovery.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

namespace
{
using Vector5d = Eigen::Matrix<double, 5, 1>;
using Matrix5d = Eigen::Matrix<double, 5, 5>;

//! A row (column) crossing measures a side only when the side's |sin| (|cos|) to +u is at least
//! this (sideResidual): sides within 40 deg of the crossing's direction are left to the other kind.
const double kSideCond = std::sin(40.0 * M_PI / 180.0);

//! The rectangle of one iteration: centre (px), cos and sin of its axis, half sides (px), and
//! which sides each kind of point measures well (see sideResidual), decided once per iteration.
struct SideFrame
{
  double u, v, c, s, hl, hw;
  bool usable[2][2];  //!< [kind][on_long]: a row (0) or column (1) crossing on an end (0) or a long side (1)
  SideFrame(double u_, double v_, double theta, double hl_, double hw_, double cond)
    : u(u_), v(v_), c(std::cos(theta)), s(std::sin(theta)), hl(hl_), hw(hw_)
  {
    // the |sin| of a side's angle to +u is |s| for the long sides, |c| for the ends
    usable[0][1] = usable[1][0] = !(std::abs(s) < cond);
    usable[0][0] = usable[1][1] = !(std::abs(c) < cond);
  }
};

//! Distance r (px) of p outside the nearest side of the rectangle, and the non-zero entries of
//! its Jacobian over (u, v, theta, length, width): j[0..2] for (u, v, theta) and j[3] for the one
//! size it depends on (length for an end, width for a long side); on_long tells which side.
//! False when p is not used: a row crossing (kind 0) measures a side well only when the side's
//! |sin| to +u is at least `cond`, a column crossing (kind 1) when its |cos| is.
bool sideResidual(const EdgePoint& p, const SideFrame& f, double& r, double j[4], bool& on_long)
{
  const double c = f.c, s = f.s;
  const double du = p.u - f.u, dv = p.v - f.v;
  const double a = c * du + s * dv;   // along the long axis
  const double b = -s * du + c * dv;  // across
  const double d_long = std::abs(std::abs(b) - f.hw);
  const double d_end = std::abs(std::abs(a) - f.hl);
  on_long = d_long <= d_end;
  if (p.kind <= 1 && !f.usable[p.kind][on_long ? 1 : 0])
    return false;
  if (on_long)
  {
    const double sb = b >= 0 ? 1.0 : -1.0;
    r = sb * b - f.hw;
    j[0] = sb * s;
    j[1] = -sb * c;
    j[2] = -sb * a;
  }
  else
  {
    const double sa = a >= 0 ? 1.0 : -1.0;
    r = sa * a - f.hl;
    j[0] = -sa * c;
    j[1] = -sa * s;
    j[2] = sa * b;
  }
  j[3] = -0.5;
  return true;
}

//! Normal equations of one iteration: g = sum J r and the upper triangle of H = sum J J^T over
//! (u, v, theta, length, width), each entry a named double (registers, not an indexed array:
//! this runs for every outline point) seeing the same additions in the same order as a dense
//! 5x5 update would. H(3, 4) stays 0: no point depends on both sizes.
struct NormalEquations
{
  double g0 = 0, g1 = 0, g2 = 0, g3 = 0, g4 = 0;
  double h00 = 0, h01 = 0, h02 = 0, h03 = 0, h04 = 0, h11 = 0, h12 = 0, h13 = 0, h14 = 0, h22 = 0, h23 = 0,
         h24 = 0, h33 = 0, h44 = 0;
  //! Adds one point of an inset fit: j[0..2] for (u, v, theta); the inset (slot 3) moves every
  //! side inward by the same distance, so its derivative is +1 for every point.
  void addInset(const double j[4], double r)
  {
    add(j, false, r, true);
    h03 += j[0];
    h13 += j[1];
    h23 += j[2];
    g3 += r;
    h33 += 1.0;
  }
  //! Adds one point: j[0..2] for (u, v, theta), j[3] for length (an end) or width (a long side).
  void add(const double j[4], bool on_long, double r, bool fix_size)
  {
    const double j0 = j[0], j1 = j[1], j2 = j[2], js = j[3];
    g0 += j0 * r;
    h00 += j0 * j0;
    h01 += j0 * j1;
    h02 += j0 * j2;
    g1 += j1 * r;
    h11 += j1 * j1;
    h12 += j1 * j2;
    g2 += j2 * r;
    h22 += j2 * j2;
    if (fix_size)
      return;  // only the (u, v, theta) block is solved
    if (on_long)
    {
      h04 += j0 * js;
      h14 += j1 * js;
      h24 += j2 * js;
      g4 += js * r;
      h44 += js * js;
    }
    else
    {
      h03 += j0 * js;
      h13 += j1 * js;
      h23 += j2 * js;
      g3 += js * r;
      h33 += js * js;
    }
  }
  void toEigen(Matrix5d& H, Vector5d& g) const
  {
    g << g0, g1, g2, g3, g4;
    H << h00, h01, h02, h03, h04,  //
        0, h11, h12, h13, h14,     //
        0, 0, h22, h23, h24,       //
        0, 0, 0, h33, 0,           //
        0, 0, 0, 0, h44;
  }
};

//! Gauss-Newton step delta = -Hi g from the upper triangle of H (mirrored here), with Hi the
//! inverse of H, or of its (u, v, theta) block when the size is fixed. Fixed-size algebra
//! only: the per-frame path must not allocate.
void gaussNewtonStep(Matrix5d& H, const Vector5d& g, bool fix_size, Matrix5d& Hi, Vector5d& delta)
{
  for (int p = 0; p < 5; ++p)
    for (int q = 0; q < p; ++q)
      H(p, q) = H(q, p);
  delta = Vector5d::Zero();
  Hi = Matrix5d::Zero();
  if (fix_size)
  {
    Eigen::Matrix3d Hs = H.topLeftCorner<3, 3>();
    Hs.diagonal().array() += 1e-9;
    Hi.topLeftCorner<3, 3>() = Hs.inverse();
  }
  else
  {
    Matrix5d Hs = H;
    Hs.diagonal().array() += 1e-9;
    Hi = Hs.inverse();
  }
  delta = -Hi * g;
}
}  // namespace

RectangleEstimate fitRectangle(const EdgePoint* points, size_t count, const RectangleEstimate& init, bool fix_size,
                               double outlier_px, int iterations)
{
  RectangleEstimate est = init;
  est.ok = false;
  const int np = fix_size ? 3 : 5;
  // a row crossing measures a side well when the side is within ~50 deg of vertical
  for (int it = 0; it < iterations; ++it)
  {
    const SideFrame frame(est.u, est.v, est.theta, 0.5 * est.length, 0.5 * est.width, kSideCond);
    NormalEquations ne;
    double sum_r2 = 0.0;
    int n = 0, n_long = 0, n_end = 0;
    const bool reject = it >= std::min(3, iterations - 1);
    for (size_t i = 0; i < count; ++i)
    {
      double j[4];
      double r;
      bool on_long;
      if (!sideResidual(points[i], frame, r, j, on_long))
        continue;
      if (reject && std::abs(r) > outlier_px)
        continue;
      ne.add(j, on_long, r, fix_size);
      sum_r2 += r * r;
      ++n;
      (on_long ? n_long : n_end)++;
    }
    if (n < 8 || n_long < 3)
      return est;
    Matrix5d H;
    Vector5d g;
    ne.toEigen(H, g);
    Vector5d delta;
    Matrix5d Hi;
    gaussNewtonStep(H, g, fix_size, Hi, delta);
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

namespace
{
//! Weight of the inset's prior (toward 0), in points: it only keeps the normal equations
//! invertible when the visible sides leave the inset free, and then the centre's variance is
//! sigma^2 / kInsetPriorWeight, far above any acceptance bound.
constexpr double kInsetPriorWeight = 1e-3;

//! One Gauss-Newton step of the inset fit from `est` (inset `inset` of `init`'s size); false
//! when too few points are usable. Updates est's centre, axis, size, rms, inliers and cov.
bool insetStep(const EdgePoint* points, size_t count, double outlier_px, bool reject, RectangleEstimate& est,
               double& inset, Eigen::Vector4d& step)
{
  const SideFrame frame(est.u, est.v, est.theta, 0.5 * est.length, 0.5 * est.width, kSideCond);
  NormalEquations ne;
  double sum_r2 = 0.0;
  int n = 0, n_long = 0;
  for (size_t i = 0; i < count; ++i)
  {
    double j[4];
    double r;
    bool on_long;
    if (!sideResidual(points[i], frame, r, j, on_long) || (reject && std::abs(r) > outlier_px))
      continue;
    ne.addInset(j, r);
    sum_r2 += r * r;
    ++n;
    n_long += on_long ? 1 : 0;
  }
  if (n < 8 || n_long < 3)
    return false;
  Matrix5d H;
  Vector5d g;
  ne.toEigen(H, g);
  for (int p = 0; p < 4; ++p)
    for (int q = 0; q < p; ++q)
      H(p, q) = H(q, p);
  Eigen::Matrix4d Hs = H.topLeftCorner<4, 4>();
  Hs.diagonal().array() += 1e-9;
  Hs(3, 3) += kInsetPriorWeight;
  Eigen::Vector4d gs = g.head<4>();
  gs(3) += kInsetPriorWeight * inset;
  const Eigen::Matrix4d Hi = Hs.inverse();
  step = -Hi * gs;
  if (!step.allFinite())
    return false;
  est.u += step(0);
  est.v += step(1);
  est.theta += step(2);
  inset += step(3);
  est.length -= 2.0 * step(3);
  est.width -= 2.0 * step(3);
  est.inliers = n;
  est.rms = std::sqrt(sum_r2 / n);
  const double sigma2 = std::max(sum_r2 / std::max(1, n - 4), 0.01);
  for (int r = 0; r < 3; ++r)
    for (int q = 0; q < 3; ++q)
      est.cov[r][q] = Hi(r, q) * sigma2;
  return true;
}
}  // namespace

RectangleEstimate fitInsetRectangle(const EdgePoint* points, size_t count, const RectangleEstimate& init,
                                    double max_inset, double outlier_px, int iterations)
{
  RectangleEstimate est = init;
  est.ok = false;
  double inset = 0.0;
  for (int it = 0; it < iterations; ++it)
  {
    Eigen::Vector4d step;
    if (!insetStep(points, count, outlier_px, it >= std::min(3, iterations - 1), est, inset, step))
      return est;
    if (!(std::abs(inset) <= max_inset) || !(est.width > 1.0))
      return est;  // the sides are not this shape's, moved in or out alike
    est.ok = true;
    if (it >= std::min(3, iterations - 1) && step.norm() < 1e-4)
      break;
  }
  est.theta = wrapAxisAngle(est.theta);
  return est;
}

}  // namespace ceiling_lamp_nav
