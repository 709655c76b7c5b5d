#include "ceiling_lamp_nav/vision/lens_tables.h"

#include <visp3/core/vpPixelMeterConversion.h>

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

namespace
{
//! Jacobian of the plumb_bob distortion (normalized undistorted -> normalized distorted).
void distortionJacobian(const CameraModel& m, double x, double y, double& j11, double& j12, double& j21,
                        double& j22)
{
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (m.k1 + r2 * (m.k2 + r2 * m.k3));
  const double dradial = m.k1 + r2 * (2.0 * m.k2 + 3.0 * r2 * m.k3);
  j11 = radial + 2.0 * x * x * dradial + 2.0 * m.p1 * y + 6.0 * m.p2 * x;
  j12 = 2.0 * x * y * dradial + 2.0 * m.p1 * x + 2.0 * m.p2 * y;
  j21 = 2.0 * x * y * dradial + 2.0 * m.p1 * x + 2.0 * m.p2 * y;
  j22 = radial + 2.0 * y * y * dradial + 6.0 * m.p1 * y + 2.0 * m.p2 * x;
}

//! Sets kLensNearEdge on the pixels within `mg` px of the raw border or 8-adjacent to an
//! invalid pixel.
void markNearEdge(LensTables& t, int mg)
{
  const int width = t.width, height = t.height;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
    {
      bool near = x < mg || y < mg || x >= width - mg || y >= height - mg;
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dx = -1; dx <= 1 && !near; ++dx)
        {
          const int xx = x + dx, yy = y + dy;
          if (xx >= 0 && yy >= 0 && xx < width && yy < height && !(t.flags[t.index(xx, yy)] & kLensValid))
            near = true;
        }
      if (near)
        t.flags[t.index(x, y)] |= kLensNearEdge;
    }
}

//! The tables derived from the Jacobian: products with the rectified position, and the row
//! prefix sums of the Jacobian moments (LensTables::row_prefix).
void buildRowPrefix(LensTables& t)
{
  const size_t n = static_cast<size_t>(t.width) * static_cast<size_t>(t.height);
  t.jac_rect_u.resize(n);
  t.jac_rect_v.resize(n);
  for (size_t i = 0; i < n; ++i)
  {
    t.jac_rect_u[i] = t.jacobian[i] * t.rect_u[i];
    t.jac_rect_v[i] = t.jacobian[i] * t.rect_v[i];
  }
  const size_t stride = static_cast<size_t>(t.width) + 1;
  t.row_prefix.assign(stride * static_cast<size_t>(t.height), JacobianMoments());
  for (int y = 0; y < t.height; ++y)
  {
    JacobianMoments acc;
    JacobianMoments* out = t.row_prefix.data() + static_cast<size_t>(y) * stride;
    for (int x = 0; x < t.width; ++x)
    {
      const size_t i = t.index(x, y);
      const double j = t.jacobian[i], u = t.rect_u[i], v = t.rect_v[i];
      acc.j += j;
      acc.ju += j * u;
      acc.jv += j * v;
      acc.juu += j * u * u;
      acc.juv += j * u * v;
      acc.jvv += j * v * v;
      out[x + 1] = acc;
    }
  }
}
}  // namespace

void LensTables::build(const CameraModel& m, double border_margin)
{
  width = m.width;
  height = m.height;
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  rect_u.assign(n, 0.0f);
  rect_v.assign(n, 0.0f);
  jacobian.assign(n, 0.0f);
  jac_u_x.assign(n, 0.0f);
  jac_u_y.assign(n, 0.0f);
  jac_v_x.assign(n, 0.0f);
  jac_v_y.assign(n, 0.0f);
  flags.assign(n, 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
    {
      const size_t i = index(x, y);
      const Point2d nrm = m.rawToNormalized({ double(x), double(y) });
      const Point2d back = m.normalizedToRaw(nrm);
      double j11 = 1.0, j12 = 0.0, j21 = 0.0, j22 = 1.0;
      distortionJacobian(m, nrm.x, nrm.y, j11, j12, j21, j22);
      const double det = j11 * j22 - j12 * j21;
      // Valid where Newton converged and the lens is still monotonic (beyond the fold of a
      // strong barrel lens a raw pixel has no unique undistorted point).
      const bool valid = std::isfinite(nrm.x) && std::isfinite(nrm.y) && std::hypot(back.x - x, back.y - y) < 1e-3 &&
                         det > 1e-6;
      const Point2d r = m.normalizedToRectified(nrm);
      rect_u[i] = static_cast<float>(r.x);
      rect_v[i] = static_cast<float>(r.y);
      if (valid)
      {
        // d rect / d raw = diag(pfx, pfy) * inv(Jd) * diag(1/fx, 1/fy)
        const double a = m.pfx * j22 / det / m.fx, b = -m.pfx * j12 / det / m.fy;
        const double c = -m.pfy * j21 / det / m.fx, d = m.pfy * j11 / det / m.fy;
        jac_u_x[i] = static_cast<float>(a);
        jac_u_y[i] = static_cast<float>(b);
        jac_v_x[i] = static_cast<float>(c);
        jac_v_y[i] = static_cast<float>(d);
        jacobian[i] = static_cast<float>(std::abs(a * d - b * c));
        flags[i] = kLensValid;
        if (r.x >= -0.5 && r.x <= m.width - 0.5 && r.y >= -0.5 && r.y <= m.height - 0.5)
          flags[i] |= kLensInRectified;
      }
    }
  markNearEdge(*this, std::max(0, static_cast<int>(std::ceil(border_margin))));
  buildRowPrefix(*this);
}

void LensTables::build(const ErrorMap& map, double border_margin)
{
  width = map.width;
  height = map.height;
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  for (auto* t : { &rect_u, &rect_v, &jacobian, &jac_u_x, &jac_u_y, &jac_v_x, &jac_v_y })
    t->assign(n, 0.0f);
  flags.assign(n, 0);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
    {
      const size_t i = index(x, y);
      rect_u[i] = static_cast<float>(x - map.error_u[i]);
      rect_v[i] = static_cast<float>(y - map.error_v[i]);
    }
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
    {
      // central differences of rect (= raw - E), one-sided on the border
      const int xa = std::max(0, x - 1), xb = std::min(width - 1, x + 1);
      const int ya = std::max(0, y - 1), yb = std::min(height - 1, y + 1);
      const size_t i = index(x, y);
      const double dx = std::max(1, xb - xa), dy = std::max(1, yb - ya);
      const double a = (rect_u[index(xb, y)] - rect_u[index(xa, y)]) / dx;
      const double b = (rect_u[index(x, yb)] - rect_u[index(x, ya)]) / dy;
      const double c = (rect_v[index(xb, y)] - rect_v[index(xa, y)]) / dx;
      const double d = (rect_v[index(x, yb)] - rect_v[index(x, ya)]) / dy;
      const double det = a * d - b * c;
      if (!(det > 1e-6) || !std::isfinite(det))
        continue;  // folded or degenerate E: no unique ideal point
      jac_u_x[i] = static_cast<float>(a);
      jac_u_y[i] = static_cast<float>(b);
      jac_v_x[i] = static_cast<float>(c);
      jac_v_y[i] = static_cast<float>(d);
      jacobian[i] = static_cast<float>(det);
      flags[i] = kLensValid;
      if (rect_u[i] >= -0.5 && rect_u[i] <= width - 0.5 && rect_v[i] >= -0.5 && rect_v[i] <= height - 0.5)
        flags[i] |= kLensInRectified;
    }
  markNearEdge(*this, std::max(0, static_cast<int>(std::ceil(border_margin))));
  buildRowPrefix(*this);
}

Point2d LensTables::rawToRectified(double x, double y) const
{
  if (width < 2 || height < 2)
    return { x, y };
  const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, width - 2);
  const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, height - 2);
  const double fx = x - x0, fy = y - y0;
  const size_t i00 = index(x0, y0), i10 = i00 + 1, i01 = i00 + width, i11 = i01 + 1;
  auto bil = [&](const std::vector<float>& t) {
    return (1 - fy) * ((1 - fx) * t[i00] + fx * t[i10]) + fy * ((1 - fx) * t[i01] + fx * t[i11]);
  };
  return { bil(rect_u), bil(rect_v) };
}

vpCameraParameters rectifiedCameraParameters(const CameraModel& camera)
{
  vpCameraParameters p;
  p.initPersProjWithoutDistortion(camera.pfx, camera.pfy, camera.pcx, camera.pcy);
  return p;
}

Point2d rectifiedPixelToMeter(const vpCameraParameters& rectified, const Point2d& pixel)
{
  double x = 0.0, y = 0.0;
  vpPixelMeterConversion::convertPoint(rectified, pixel.x, pixel.y, x, y);
  return { x, y };
}

}  // namespace ceiling_lamp_nav
