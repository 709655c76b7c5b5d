#include "ceiling_lamp_nav/localization/lamp_geometry.h"

#include "ceiling_lamp_nav/geometry/angles.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ceiling_lamp_nav
{

double maxPositionSigma(const Eigen::Matrix3d& P)
{
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(P.topLeftCorner<2, 2>());
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

std::optional<Eigen::Vector3d> backProjectToPlane(const CameraGeometry& camera, double u, double v, double plane_z)
{
  const CameraModel& k = camera.intrinsics;
  if (!(k.pfx != 0.0 && k.pfy != 0.0) || !std::isfinite(u) || !std::isfinite(v))
    return std::nullopt;
  const Eigen::Vector3d d_cam((u - k.pcx) / k.pfx, (v - k.pcy) / k.pfy, 1.0);
  const Eigen::Vector3d d = camera.base_T_camera.linear() * d_cam;
  const Eigen::Vector3d o = camera.base_T_camera.translation();
  if (std::abs(d.z()) < 1e-9)
    return std::nullopt;
  const double t = (plane_z - o.z()) / d.z();
  if (!(t > 0.0) || !std::isfinite(t))
    return std::nullopt;
  return Eigen::Vector3d(o + t * d);
}

std::optional<Point2d> projectToImage(const CameraGeometry& camera, const Eigen::Vector3d& p_base)
{
  const Eigen::Vector3d p = camera.base_T_camera.inverse() * p_base;
  if (p.z() <= 1e-9)
    return std::nullopt;
  const CameraModel& k = camera.intrinsics;
  return Point2d{ k.pfx * p.x() / p.z() + k.pcx, k.pfy * p.y() / p.z() + k.pcy };
}

double expectedSidePixels(const CameraGeometry& camera, const Eigen::Vector3d& p_base, double side_m)
{
  const Eigen::Vector3d p = camera.base_T_camera.inverse() * p_base;
  if (p.z() <= 1e-9)
    return 0.0;
  const double f = 0.5 * (std::abs(camera.intrinsics.pfx) + std::abs(camera.intrinsics.pfy));
  return side_m * f / p.z();
}

namespace
{
//! Centre (x, y) and axis of a lamp for a given (u, v, theta); false when a ray misses.
bool lampPoint(const CameraGeometry& camera, double u, double v, double theta, double plane_z, Eigen::Vector3d* out,
               Eigen::Vector3d* centre3 = nullptr)
{
  // The axis is the direction, on the plane, between the centre and a point a few pixels along
  // theta: exact for a tilted camera too (a plane-to-plane homography maps lines to lines).
  constexpr double kAxisStepPx = 8.0;
  const auto c = backProjectToPlane(camera, u, v, plane_z);
  const auto a = backProjectToPlane(camera, u + kAxisStepPx * std::cos(theta), v + kAxisStepPx * std::sin(theta),
                                    plane_z);
  if (!c || !a)
    return false;
  *out = Eigen::Vector3d(c->x(), c->y(), wrapAxisAngle(std::atan2(a->y() - c->y(), a->x() - c->x())));
  if (centre3)
    *centre3 = *c;
  return true;
}
}  // namespace

std::optional<LampInBase> measureLamp(const LampDetection& lamp, const CameraGeometry& camera, double plane_z,
                                      const LampNoiseParams& noise, std::string* error)
{
  auto fail = [&](const std::string& why) -> std::optional<LampInBase> {
    if (error)
      *error = why;
    return std::nullopt;
  };
  if (!std::isfinite(lamp.u) || !std::isfinite(lamp.v) || !std::isfinite(lamp.theta))
    return fail("lamp centre or theta is not finite");
  Eigen::Vector3d z0, centre;
  if (!lampPoint(camera, lamp.u, lamp.v, lamp.theta, plane_z, &z0, &centre))
  {
    std::ostringstream s;
    s << "the ray of pixel (" << lamp.u << ", " << lamp.v << ") does not reach the lamp plane z = " << plane_z
      << " m (camera extrinsics pointing away from the ceiling?)";
    return fail(s.str());
  }
  // Numerical Jacobian of (x, y, axis) w.r.t. (u, v, theta): follows slant, range and tilt.
  Eigen::Matrix3d J;
  const double steps[3] = { 0.5, 0.5, 0.01 };
  for (int i = 0; i < 3; ++i)
  {
    double p[3] = { lamp.u, lamp.v, lamp.theta };
    double m[3] = { lamp.u, lamp.v, lamp.theta };
    p[i] += steps[i];
    m[i] -= steps[i];
    Eigen::Vector3d zp, zm;
    if (!lampPoint(camera, p[0], p[1], p[2], plane_z, &zp) || !lampPoint(camera, m[0], m[1], m[2], plane_z, &zm))
      return fail("the lamp is at the horizon of the camera (rays near the plane's edge)");
    Eigen::Vector3d dz = zp - zm;
    dz.z() = wrapAxisAngle(dz.z());
    J.col(i) = dz / (2.0 * steps[i]);
  }
  double su = lamp.sigma_u > 0.0 ? std::max(lamp.sigma_u, noise.min_pixel_sigma) : noise.default_pixel_sigma;
  double sv = lamp.sigma_v > 0.0 ? std::max(lamp.sigma_v, noise.min_pixel_sigma) : noise.default_pixel_sigma;
  double st = lamp.sigma_theta > 0.0 ? std::max(lamp.sigma_theta, noise.min_theta_sigma) : noise.default_theta_sigma;
  double scale = 1.0;
  if (lamp.partial)
    scale = lamp.recovered ? noise.recovered_sigma_scale : noise.partial_sigma_scale;
  su *= scale;
  sv *= scale;
  st *= scale;
  Eigen::Matrix3d R = J * Eigen::Vector3d(su * su, sv * sv, st * st).asDiagonal() * J.transpose();
  const double bu = scale * noise.bias_pixel_sigma, bt = scale * noise.bias_theta_sigma;
  const Eigen::Matrix3d B = J * Eigen::Vector3d(bu * bu, bu * bu, bt * bt).asDiagonal() * J.transpose();

  const Eigen::Vector3d o = camera.base_T_camera.translation();
  const Eigen::Vector3d ray = centre - o;
  const double depth = plane_z - o.z();
  // Height error moves the point along the ray: dp/dh = ray_xy / depth.
  const Eigen::Vector2d dpdh = ray.head<2>() / depth;
  R.topLeftCorner<2, 2>() += noise.height_sigma * noise.height_sigma * dpdh * dpdh.transpose();
  // A mounting-angle error shifts the point by about range * angle in any direction.
  const double range = ray.norm();
  const double tilt_m = range * noise.tilt_sigma;
  R.topLeftCorner<2, 2>() += (tilt_m * tilt_m + noise.lamp_position_sigma * noise.lamp_position_sigma) *
                             Eigen::Matrix2d::Identity();
  R(2, 2) += noise.lamp_yaw_sigma * noise.lamp_yaw_sigma + noise.tilt_sigma * noise.tilt_sigma;
  // Less reliable measurements weigh less (variance / reliability).
  if (lamp.reliability > 0.0)
    R /= std::clamp(lamp.reliability, noise.min_reliability, 1.0);

  LampInBase out;
  out.position = z0.head<2>();
  out.axis = z0.z();
  out.covariance = 0.5 * (R + R.transpose());
  out.bias_covariance = 0.5 * (B + B.transpose());
  out.range = range;
  const double f = 0.5 * (std::abs(camera.intrinsics.pfx) + std::abs(camera.intrinsics.pfy));
  out.metres_per_pixel = range / f;
  return out;
}

}  // namespace ceiling_lamp_nav
