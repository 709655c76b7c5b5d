//! @file fuzz_localizer.cpp
//! @brief libFuzzer target: the localizer's handling of lamp arrays. On the faculty corridor of
//! test/regression/faculty_corridor.yaml (its map, camera and mount), a LampLocalizer gets a
//! sequence the input decides: odometry samples (in order, out of order, NaN), lamp arrays of
//! 0..15 lamps whose every field may be anything a LampArray message can carry (NaN, inf,
//! huge, negative sizes, reliabilities outside 0..1), forced and unforced processing, global
//! localization and re-initialisation with any covariance.

#include "ceiling_lamp_nav/localization/lamp_localizer.h"
#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/sim/scenario.h"
#include "fuzz_input.h"

#include <Eigen/Core>

#include <cstdint>
#include <memory>

using namespace ceiling_lamp_nav;
using ceiling_lamp_nav::fuzz::FuzzInput;

namespace
{

struct World
{
  Scenario scenario;
  std::unique_ptr<MapQueries> queries;
  CameraGeometry camera;
};

const World& world()
{
  static const World w = [] {
    World x;
    x.scenario = loadScenario(CLN_FUZZ_SOURCE_DIR "/test/regression/faculty_corridor.yaml", { CLN_FUZZ_SOURCE_DIR });
    x.queries = std::make_unique<MapQueries>(x.scenario.map);
    x.camera.intrinsics = x.scenario.camera.model;
    x.camera.base_T_camera = x.scenario.camera.base_T_camera;
    return x;
  }();
  return w;
}

LampDetection makeLamp(FuzzInput& in, const CameraModel& c)
{
  LampDetection d;
  d.u = c.cx + in.number(c.width);
  d.v = c.cy + in.number(c.height);
  d.theta = in.number(3.2);
  d.cog_u = d.u + in.number(2.0);
  d.cog_v = d.v + in.number(2.0);
  d.area = in.u16();
  const uint8_t flags = in.byte();
  d.partial = flags & 1;
  d.recovered = flags & 2;
  d.length = 40.0 + in.number(40.0);
  d.width = 10.0 + in.number(10.0);
  d.reliability = 0.5 + in.number(0.6);
  d.sigma_u = in.number(2.0);
  d.sigma_v = in.number(2.0);
  d.sigma_theta = in.number(0.1);
  d.track_id = flags >> 2;
  return d;
}

void step(FuzzInput& in, LampLocalizer& loc, double& t, Pose2d& odom)
{
  const World& w = world();
  switch (in.byte() % 5)
  {
    case 0:
    case 1:
      t += 0.02 + in.number(0.1);
      odom.x += in.number(0.05);
      odom.y += in.number(0.01);
      odom.yaw += in.number(0.05);
      loc.addOdometry(t, odom);
      break;
    case 2:
    {
      LampImage image;
      image.stamp = t + in.number(0.2);
      image.camera = w.camera;
      const int n = in.byte() % 16;
      for (int i = 0; i < n; ++i)
        image.lamps.push_back(makeLamp(in, image.camera.intrinsics));
      LocalizationResult r;
      loc.processImage(image, &r, in.byte() & 1);
      break;
    }
    case 3:
      loc.startGlobalLocalization(t + in.number(0.1));
      break;
    default:
    {
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (int i = 0; i < 3; ++i)
        cov(i, i) = in.number(0.1);
      cov(0, 1) = cov(1, 0) = in.number(0.01);
      const Pose2d p{ w.scenario.start.x + in.number(1.0), w.scenario.start.y + in.number(1.0),
                      w.scenario.start.yaw + in.number(0.5) };
      loc.initialize(t + in.number(0.1), p, cov);
      break;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  const World& w = world();
  LampLocalizer loc(*w.queries, LocalizerParams{});
  double t = 100.0;
  Pose2d odom;
  const Eigen::Matrix3d cov = Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal();
  loc.initialize(t, w.scenario.start, cov);
  loc.addOdometry(t, odom);
  FuzzInput in(data, size);
  for (int i = 0; i < 64 && !in.empty(); ++i)
    step(in, loc, t, odom);
  return 0;
}
