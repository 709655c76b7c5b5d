#pragma once
// Test doubles for the localization gtests: an L corridor map built in code, a camera looking up
// at the ceiling, a unicycle truth with drifting wheel odometry, and lamp observations generated
// from the truth by projecting the map lamps (with pixel noise), as the vision nodelet would
// report them. No ROS, no files.

#include "ceiling_lamp_nav/localization/lamp_localizer.h"
#include "ceiling_lamp_nav/map/map_queries.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{
namespace test
{

//! L corridor: home at (0,0) facing +x, lamps across the corridor every 2.4 m to the corner at
//! (24, 0), then lamps along +y to the lab at (24, 12).
inline TopologicalMap makeLCorridor(double ceiling = 2.9)
{
  TopologicalMap m;
  m.source = "test_l_corridor";
  m.ceiling_height = ceiling;
  m.lamp_length = 1.2;
  m.lamp_width = 0.3;
  std::vector<std::string> leg1, leg2;
  int k = 1;
  for (double x = 1.2; x < 24.0; x += 2.4, ++k)
  {
    MapLamp l;
    l.id = "L" + std::to_string(k);
    l.x = x;
    l.y = 0.0;
    l.z = ceiling;
    l.yaw = M_PI / 2;
    l.length = 1.2;
    l.width = 0.3;
    m.lamps.push_back(l);
    leg1.push_back(l.id);
  }
  for (double y = 1.2; y < 12.0; y += 2.4, ++k)
  {
    MapLamp l;
    l.id = "L" + std::to_string(k);
    l.x = 24.0;
    l.y = y;
    l.z = ceiling;
    l.yaw = 0.0;
    l.length = 1.2;
    l.width = 0.3;
    m.lamps.push_back(l);
    leg2.push_back(l.id);
  }
  MapNode home{ "home", NodeType::EndCorridor, 0.0, 0.0, 0.0, {} };
  MapNode corner{ "corner", NodeType::Corner, 24.0, 0.0, M_PI / 2, {} };
  MapNode lab{ "lab", NodeType::Door, 24.0, 12.0, M_PI / 2, {} };
  m.nodes = { home, corner, lab };
  MapEdge e1;
  e1.from = "home";
  e1.to = "corner";
  e1.lamps = leg1;
  MapEdge e2;
  e2.from = "corner";
  e2.to = "lab";
  e2.lamps = leg2;
  m.edges = { e1, e2 };
  computeDerived(m);
  return m;
}

//! Optical frame looking up: z = up, x = robot left, y = robot backward (as the simulator's
//! upwardCameraPose), at (cx, 0, cz) in base_link, tilted by `tilt` (rad) about the robot's x axis.
inline CameraGeometry makeCamera(int width = 352, int height = 288, double f = 312.0, double tilt = 0.0,
                                 double cx = 0.10, double cz = 0.40)
{
  CameraGeometry g;
  CameraModel& k = g.intrinsics;
  k.width = width;
  k.height = height;
  k.fx = k.pfx = f;
  k.fy = k.pfy = f;
  k.cx = k.pcx = (width - 1) / 2.0;
  k.cy = k.pcy = (height - 1) / 2.0;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 1, 0);
  R.col(1) = Eigen::Vector3d(-1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, 0, 1);
  g.base_T_camera.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix() * R;
  g.base_T_camera.translation() = Eigen::Vector3d(cx, 0.0, cz);
  return g;
}

//! A bright rectangle on the ceiling (map lamp or not).
struct CeilingThing
{
  double x, y, z, yaw, length, width;
  std::string id;  // empty for things not in the map
};

//! Projects a ceiling rectangle seen from `robot` into a detection (nullopt when out of view).
//! Sets partial when a corner leaves the image.
inline std::optional<LampDetection> observe(const CameraGeometry& cam, const Pose2d& robot, const CeilingThing& t,
                                            double pixel_sigma, std::mt19937& rng)
{
  const double c = std::cos(robot.yaw), s = std::sin(robot.yaw);
  auto toBase = [&](double wx, double wy, double wz) {
    const double dx = wx - robot.x, dy = wy - robot.y;
    return Eigen::Vector3d(c * dx + s * dy, -s * dx + c * dy, wz);
  };
  const auto ctr = projectToImage(cam, toBase(t.x, t.y, t.z));
  if (!ctr)
    return std::nullopt;
  const double w = cam.intrinsics.width, h = cam.intrinsics.height;
  if (ctr->x < 0 || ctr->x > w - 1 || ctr->y < 0 || ctr->y > h - 1)
    return std::nullopt;
  const double ax = std::cos(t.yaw), ay = std::sin(t.yaw);
  const double hl = t.length / 2, hw = t.width / 2;
  bool partial = false;
  for (int sl : { -1, 1 })
    for (int sw : { -1, 1 })
    {
      const auto p = projectToImage(cam, toBase(t.x + sl * hl * ax - sw * hw * ay, t.y + sl * hl * ay + sw * hw * ax, t.z));
      if (!p || p->x < 0 || p->x > w - 1 || p->y < 0 || p->y > h - 1)
        partial = true;
    }
  const auto tip = projectToImage(cam, toBase(t.x + 0.3 * ax, t.y + 0.3 * ay, t.z));
  std::normal_distribution<double> n(0.0, 1.0);
  LampDetection d;
  d.u = ctr->x + pixel_sigma * n(rng);
  d.v = ctr->y + pixel_sigma * n(rng);
  const double sig_theta = pixel_sigma * 2.0 / std::max(1.0, expectedSidePixels(cam, toBase(t.x, t.y, t.z), t.length));
  d.theta = wrapAxisAngle(std::atan2(tip->y - ctr->y, tip->x - ctr->x) + sig_theta * n(rng));
  d.length = expectedSidePixels(cam, toBase(t.x, t.y, t.z), t.length);
  d.width = expectedSidePixels(cam, toBase(t.x, t.y, t.z), t.width);
  d.partial = partial;
  d.recovered = false;
  d.reliability = partial ? 0.3 : 0.9;
  d.sigma_u = d.sigma_v = pixel_sigma;
  d.sigma_theta = sig_theta;
  return d;
}

//! Truth + odometry + images for a scripted drive. Odometry drifts in heading (deg per metre)
//! and scale; images are generated at `fps` and arrive `delay` s late.
struct DriveSim
{
  struct Segment
  {
    double v, w, duration;  // m/s, rad/s, s
  };
  struct Image
  {
    double stamp, arrival;
    Pose2d truth;
    std::vector<LampDetection> lamps;
    std::vector<std::string> truth_ids;  // per lamp: id of what was really seen ("" for a non-map thing)
  };
  struct OdomSample
  {
    double t;
    Pose2d odom, truth;
  };

  //! The robot carried: at time `t` the truth jumps to `to`; the wheels do not turn.
  struct Kidnap
  {
    double t;
    Pose2d to;
  };

  Pose2d start;
  std::vector<Segment> segments;
  std::vector<Kidnap> kidnaps;
  double fps = 10.0;
  double odom_rate = 50.0;
  double delay_min = 0.3, delay_max = 0.5;
  double drift_deg_per_m = 1.0;
  double scale_error = 0.01;
  double rot_scale_error = 0.01;
  double yaw_noise = 0.0005;  // rad/sqrt(s) random heading noise of the odometry
  double pixel_sigma = 0.3;
  std::set<std::string> dark;           // map lamps out of order
  std::vector<CeilingThing> extras;     // bright things not in the map
  CameraGeometry camera = makeCamera();

  std::vector<OdomSample> odom;
  std::vector<Image> images;

  void run(const TopologicalMap& map, std::mt19937& rng)
  {
    std::vector<CeilingThing> things;
    for (const auto& l : map.lamps)
      if (!dark.count(l.id))
        things.push_back({ l.x, l.y, l.z, l.yaw, l.length, l.width, l.id });
    for (const auto& e : extras)
      things.push_back(e);
    const double dt = 0.002;
    Pose2d truth = start, od{ 0, 0, 0 };
    double t = 0.0, next_odom = 0.0, next_img = 0.5 / fps;
    std::uniform_real_distribution<double> delay(delay_min, delay_max);
    std::normal_distribution<double> n(0.0, 1.0);
    odom.push_back({ 0.0, od, truth });
    std::size_t next_kidnap = 0;
    for (const auto& seg : segments)
    {
      const double t_end = t + seg.duration;
      while (t < t_end - 1e-12)
      {
        const double ds = seg.v * dt, dth = seg.w * dt;
        truth.x += ds * std::cos(truth.yaw + dth / 2);
        truth.y += ds * std::sin(truth.yaw + dth / 2);
        truth.yaw = wrapAngle(truth.yaw + dth);
        if (next_kidnap < kidnaps.size() && t >= kidnaps[next_kidnap].t)
          truth = kidnaps[next_kidnap++].to;
        const double ods = ds * (1.0 + scale_error);
        const double odth = dth * (1.0 + rot_scale_error) + drift_deg_per_m * M_PI / 180.0 * ds +
                            yaw_noise * std::sqrt(dt) * n(rng);
        od.x += ods * std::cos(od.yaw + odth / 2);
        od.y += ods * std::sin(od.yaw + odth / 2);
        od.yaw = wrapAngle(od.yaw + odth);
        t += dt;
        if (t >= next_odom - 1e-9)
        {
          odom.push_back({ t, od, truth });
          next_odom += 1.0 / odom_rate;
        }
        if (t >= next_img - 1e-9)
        {
          Image im;
          im.stamp = t;
          im.arrival = t + delay(rng);
          im.truth = truth;
          for (const auto& th : things)
            if (auto d = observe(camera, truth, th, pixel_sigma, rng))
            {
              im.lamps.push_back(*d);
              im.truth_ids.push_back(th.id);
            }
          images.push_back(im);
          next_img += 1.0 / fps;
        }
      }
    }
  }
};

//! Localizer parameters that describe the simulation above honestly (its noise, no map or
//! mounting errors), as a tuned configuration would describe a real robot.
inline LocalizerParams honestParams()
{
  LocalizerParams p;
  p.noise.height_sigma = 0.0;
  p.noise.tilt_sigma = 0.0;
  p.noise.lamp_position_sigma = 0.0;
  p.noise.lamp_yaw_sigma = 0.0;
  p.odom_sigma_along_per_sqrt_m = 0.002;
  p.odom_sigma_cross_per_sqrt_m = 0.002;
  p.odom_sigma_yaw_per_sqrt_m = 0.001;
  p.odom_sigma_yaw_per_sqrt_rad = 0.001;
  p.bias_yaw_per_m_walk = 0.0005;
  p.bias_scale_walk = 0.0005;
  p.bias_rot_scale_walk = 0.0005;
  return p;
}

//! Errors of one run.
struct RunScore
{
  double rmse = 0, max_err = 0, yaw_max = 0, nees_sum = 0;
  int n = 0, wrong = 0, labelled = 0, non_map_labelled = 0;
  double final_dr_error = 0;  // dead reckoning alone, m
  std::vector<LocalizationResult> results;
  std::vector<double> errors;
};

//! Feeds the simulation to a localizer in arrival order (odometry as it comes, images late).
inline RunScore replay(LampLocalizer& loc, const DriveSim& sim, const Eigen::Matrix3d& P0, std::size_t skip_score = 0)
{
  RunScore sc;
  loc.initialize(0.0, sim.start, P0);
  std::size_t io = 0;
  double sq = 0.0;
  for (std::size_t ii = 0; ii < sim.images.size(); ++ii)
  {
    const auto& im = sim.images[ii];
    while (io < sim.odom.size() && sim.odom[io].t <= im.arrival)
    {
      loc.addOdometry(sim.odom[io].t, sim.odom[io].odom);
      ++io;
    }
    LampImage in;
    in.stamp = im.stamp;
    in.camera = sim.camera;
    in.lamps = im.lamps;
    LocalizationResult r;
    if (!loc.processImage(in, &r, true))
      continue;
    for (std::size_t k = 0; k < r.labels.size(); ++k)
      if (!r.labels[k].id.empty())
      {
        ++sc.labelled;
        if (im.truth_ids[k].empty())
          ++sc.non_map_labelled;
        if (r.labels[k].id != im.truth_ids[k])
          ++sc.wrong;
      }
    if (ii >= skip_score)
    {
      const Eigen::Vector3d e(r.pose.x - im.truth.x, r.pose.y - im.truth.y, wrapAngle(r.pose.yaw - im.truth.yaw));
      const double pe = std::hypot(e(0), e(1));
      sc.errors.push_back(pe);
      sq += pe * pe;
      sc.max_err = std::max(sc.max_err, pe);
      sc.yaw_max = std::max(sc.yaw_max, std::abs(e(2)));
      sc.nees_sum += e.dot(r.covariance.ldlt().solve(e));
      if (std::getenv("CLN_LOC_TRACE"))
        std::printf("t %.2f true %.3f %.3f %.2f err %.1f mm yaw %.2f deg sig %.1f mm %.2f deg used %d exp %d n %zu %s %s\n",
                    im.stamp, im.truth.x, im.truth.y, im.truth.yaw * 180 / M_PI, pe * 1000, e(2) * 180 / M_PI,
                    1000 * std::sqrt(r.covariance(0, 0) + r.covariance(1, 1)), 180 / M_PI * std::sqrt(r.covariance(2, 2)),
                    r.used, r.expected_in_view, r.labels.size(), toString(r.state), r.reason.c_str());
      ++sc.n;
    }
    sc.results.push_back(r);
  }
  sc.rmse = sc.n ? std::sqrt(sq / sc.n) : 0.0;
  // dead reckoning: odometry alone from the start pose
  const auto& last = sim.odom.back();
  const Pose2d dr = composePose(sim.start, last.odom);
  sc.final_dr_error = std::hypot(dr.x - last.truth.x, dr.y - last.truth.y);
  return sc;
}

}  // namespace test
}  // namespace ceiling_lamp_nav
