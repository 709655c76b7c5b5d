#include "ceiling_lamp_nav/sim/camera_sim.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{

namespace
{

//! Base pose `T` s after `start` for a base moving at `v` (m/s) and `w` (rad/s) (midpoint heading).
Pose2d poseAfter(const Pose2d& start, double v, double w, double T)
{
  Pose2d end = start;
  end.yaw += w * T;
  end.x += v * T * std::cos(start.yaw + 0.5 * w * T);
  end.y += v * T * std::sin(start.yaw + 0.5 * w * T);
  return end;
}

//! Image displacement (px, pinhole `cam.fx`, `cam.fy`) of the ceiling point (plane z = `ceiling_z`,
//! m) on the optical axis of `start_T_camera` when seen from `end_T_camera`; zero when that point is
//! not in front of both.
Eigen::Vector2d axisPointShiftPx(const CameraModel& cam, const Eigen::Isometry3d& start_T_camera,
                                 const Eigen::Isometry3d& end_T_camera, double ceiling_z)
{
  const Eigen::Isometry3d& c0 = start_T_camera;
  const Eigen::Vector3d axis = c0.linear().col(2);
  const double dz = ceiling_z - c0.translation().z();
  if (axis.z() > 1e-3 && dz > 0.0)
  {
    const Eigen::Vector3d p = c0.translation() + axis * (dz / axis.z());
    const Eigen::Vector3d q = end_T_camera.inverse() * p;
    if (q.z() > 1e-6)
      return Eigen::Vector2d(cam.fx * q.x() / q.z(), cam.fy * q.y() / q.z());
  }
  return Eigen::Vector2d(0.0, 0.0);
}

//! Writes the `width` x `height` grey image `gray` (rows `gray_step` apart) into `out` (rows
//! `out_step` apart) as `encoding`: 4:2:2 with neutral chroma, or grey in all colour channels.
void encodeGrey(const uint8_t* gray, size_t gray_step, int width, int height, PixelFormat encoding, uint8_t* out,
                size_t out_step)
{
  for (int r = 0; r < height; ++r)
  {
    const uint8_t* g = gray + static_cast<size_t>(r) * gray_step;
    uint8_t* o = out + static_cast<size_t>(r) * out_step;
    switch (encoding)
    {
      case PixelFormat::Uyvy:  // U Y0 V Y1; a grey image has neutral chroma
        for (int u = 0; u < width; u += 2, o += 4)
        {
          o[0] = 128;
          o[1] = g[u];
          o[2] = 128;
          o[3] = g[u + 1];
        }
        break;
      case PixelFormat::Yuyv:  // Y0 U Y1 V
        for (int u = 0; u < width; u += 2, o += 4)
        {
          o[0] = g[u];
          o[1] = 128;
          o[2] = g[u + 1];
          o[3] = 128;
        }
        break;
      default:  // rgb8 / bgr8: grey in all channels
        for (int u = 0; u < width; ++u, o += 3)
          o[0] = o[1] = o[2] = g[u];
        break;
    }
  }
}

}  // namespace

std::string CameraSimConfig::validate() const
{
  std::ostringstream s;
  const std::string model_problem = model.validate();
  if (!model_problem.empty())
    s << "camera model: " << model_problem << "; ";
  if (modes.empty())
    s << "no camera mode configured; ";
  std::set<std::string> names;
  for (const CameraMode& m : modes)
  {
    if (m.name.empty() || !names.insert(m.name).second)
      s << "camera mode name '" << m.name << "' empty or duplicated; ";
    if (m.width <= 0 || m.height <= 0)
      s << "mode " << m.name << ": size " << m.width << "x" << m.height << " not positive; ";
    else if (model.width > 0 && model.height > 0)
    {
      const double sc = static_cast<double>(m.width) / model.width;
      if (std::abs(sc * model.height - m.height) > 0.5)
        s << "mode " << m.name << ": " << m.width << "x" << m.height << " has not the aspect ratio of the "
          << model.width << "x" << model.height << " calibration; ";
    }
    if (!(std::isfinite(m.fps) && m.fps > 0.0))
      s << "mode " << m.name << ": fps " << m.fps << " not positive; ";
    if ((encoding == PixelFormat::Uyvy || encoding == PixelFormat::Yuyv) && m.width % 2 != 0)
      s << "mode " << m.name << ": 4:2:2 encodings need an even width, got " << m.width << "; ";
  }
  if (!initial_mode.empty() && !names.count(initial_mode))
    s << "initial mode '" << initial_mode << "' is not a configured mode; ";
  if (!(std::isfinite(delay_min) && std::isfinite(delay_max) && delay_min >= 0.0 && delay_max >= delay_min))
    s << "delay must satisfy 0 <= min <= max, got [" << delay_min << ", " << delay_max << "]; ";
  if (!(exposure.time > 0.0 && exposure.reference_time > 0.0 && exposure.min_time > 0.0 &&
        exposure.max_time >= exposure.min_time))
    s << "exposure times must be positive with min <= max; ";
  if (!(drop_probability >= 0.0 && drop_probability < 1.0))
    s << "drop_probability must be in [0, 1), got " << drop_probability << "; ";
  if (lamp_ids.size() != scene.lamps.size())
    s << "lamp_ids (" << lamp_ids.size() << ") do not match the scene's lamps (" << scene.lamps.size() << "); ";
  if (!schedules.empty() && schedules.size() != scene.lamps.size())
    s << "schedules (" << schedules.size() << ") do not match the scene's lamps (" << scene.lamps.size() << "); ";
  std::string r = s.str();
  if (r.size() >= 2)
    r.resize(r.size() - 2);
  return r;
}

CameraSim::CameraSim(const CameraSimConfig& config, uint32_t seed) : config_(config)
{
  const std::string problem = config_.validate();
  if (!problem.empty())
    throw std::invalid_argument("camera simulation: " + problem);
  for (const CameraMode& m : config_.modes)
    models_.push_back(config_.model.scaled(static_cast<double>(m.width) / config_.model.width));
  renderers_.resize(config_.modes.size());
  if (config_.schedules.empty())
    config_.schedules.resize(config_.scene.lamps.size());
  mode_ = 0;
  for (size_t i = 0; i < config_.modes.size(); ++i)
    if (config_.modes[i].name == config_.initial_mode)
      mode_ = static_cast<int>(i);
  exposure_time_ = config_.exposure.time;
  // Independent streams: sensor noise must not shift the flicker and delay draws (or vice versa)
  // when, say, the resolution changes the number of noise samples.
  std::seed_seq noise_seed{ seed, 0x5eedu, 1u };
  std::seed_seq event_seed{ seed, 0x5eedu, 2u };
  std::seed_seq drop_seed{ seed, 0x5eedu, 3u };
  noise_rng_.seed(noise_seed);
  event_rng_.seed(event_seed);
  drop_rng_.seed(drop_seed);
  hist_.resize(256);
  for (const CeilingLamp& l : config_.scene.lamps)
    nominal_.push_back(l.radiance);
  radiance_.resize(nominal_.size());
}

bool CameraSim::setMode(const std::string& name, double t)
{
  for (size_t i = 0; i < config_.modes.size(); ++i)
  {
    if (config_.modes[i].name == name)
    {
      if (static_cast<int>(i) != mode_)
      {
        mode_ = static_cast<int>(i);
        next_capture_ = t + 1.0 / config_.modes[i].fps;
      }
      return true;
    }
  }
  return false;
}

size_t CameraSim::step() const
{
  return static_cast<size_t>(mode().width) * static_cast<size_t>(bytesPerPixel(config_.encoding));
}

void CameraSim::start(double t)
{
  next_capture_ = t;
}

Eigen::Isometry3d CameraSim::worldTCamera(const Pose2d& p) const
{
  Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();
  world_T_base.translation() = Eigen::Vector3d(p.x, p.y, 0.0);
  world_T_base.linear() = Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return world_T_base * config_.base_T_camera;
}

double CameraSim::radianceAt(size_t i, double t)
{
  const LampSchedule& s = config_.schedules[i];
  const double nominal = nominal_[i];
  if (s.out_of_order)
    return 0.0;
  double r = nominal;
  if (s.period > 0.0)
  {
    const double x = std::fmod(t + s.phase, s.period);
    const double phase = (x < 0.0 ? x + s.period : x) / s.period;
    if (phase >= s.duty)
      r = s.low;
  }
  if (s.random_off > 0.0)
  {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    if (u(event_rng_) < s.random_off)
      r = 0.0;
  }
  return r;
}

void CameraSim::autoExpose(const uint8_t* gray, int width, int height, size_t step)
{
  // The paper sets the exposure from the background brightness: lamps cover a small part of the
  // image, so the median of a sparse sample is the ceiling's level whatever the lamps do.
  std::fill(hist_.begin(), hist_.end(), 0u);
  uint32_t n = 0;
  for (int v = 1; v < height; v += 4)
  {
    const uint8_t* row = gray + static_cast<size_t>(v) * step;
    for (int u = 1; u < width; u += 4)
    {
      ++hist_[row[u]];
      ++n;
    }
  }
  if (n == 0)
    return;
  uint32_t acc = 0;
  int median = 0;
  for (; median < 255; ++median)
  {
    acc += hist_[median];
    if (2 * acc >= n)
      break;
  }
  const double ratio = config_.exposure.target_background / std::max(1.0, static_cast<double>(median));
  exposure_time_ *= std::pow(ratio, config_.exposure.gain);
  exposure_time_ = std::clamp(exposure_time_, config_.exposure.min_time, config_.exposure.max_time);
}

FrameInfo CameraSim::capture(const Pose2d& base_pose, double v, double w, uint8_t* out, size_t out_step)
{
  const CameraMode& m = mode();
  const CameraModel& cam = models_[mode_];
  FrameInfo f;
  f.seq = seq_++;
  f.capture_time = next_capture_;
  f.mode = mode_;
  f.width = m.width;
  f.height = m.height;
  f.step = out_step;
  f.encoding = config_.encoding;
  f.exposure_time = exposure_time_;
  f.world_T_camera = worldTCamera(base_pose);

  CeilingScene& scene = config_.scene;
  std::vector<double>& radiance = radiance_;
  for (size_t i = 0; i < scene.lamps.size(); ++i)
    radiance[i] = radianceAt(i, f.capture_time);
  for (size_t i = 0; i < scene.lamps.size(); ++i)
    scene.lamps[i].radiance = radiance[i];

  // Motion blur: where the ceiling point on the optical axis at the start of the exposure has
  // moved in the image by its end, for the base moving at (v, w).
  const Eigen::Isometry3d end_T_camera = worldTCamera(poseAfter(base_pose, v, w, exposure_time_));
  f.blur_px = axisPointShiftPx(cam, f.world_T_camera, end_T_camera, scene.ceiling_z);

  RenderOptions opt = config_.render;
  opt.exposure = exposure_time_ / config_.exposure.reference_time;
  opt.motion_blur_px = f.blur_px;
  if (!renderers_[mode_])
    renderers_[mode_] = std::make_unique<CeilingRenderer>(cam);

  const bool direct = config_.encoding == PixelFormat::Mono8;
  uint8_t* gray = out;
  size_t gray_step = out_step;
  if (!direct)
  {
    gray_.resize(static_cast<size_t>(m.width) * m.height);
    gray = gray_.data();
    gray_step = static_cast<size_t>(m.width);
  }
  renderers_[mode_]->render(scene, f.world_T_camera, opt, noise_rng_, gray, gray_step);
  if (config_.exposure.automatic)
    autoExpose(gray, m.width, m.height, gray_step);
  if (!direct)
    encodeGrey(gray, gray_step, m.width, m.height, config_.encoding, out, out_step);

  for (size_t i = 0; i < scene.lamps.size(); ++i)
  {
    if (radiance[i] >= config_.lit_threshold)
    {
      LampTruth t = projectLamp(cam, f.world_T_camera, scene.lamps[i]);
      if (t.in_view)
        f.lamps.push_back({ config_.lamp_ids[i], t, radiance[i] });
    }
    scene.lamps[i].radiance = nominal_[i];
  }

  double delay = config_.delay_min;
  if (config_.delay_max > config_.delay_min)
  {
    std::uniform_real_distribution<double> u(config_.delay_min, config_.delay_max);
    delay = u(event_rng_);
  }
  // A camera link delivers frames in order, however late.
  f.publish_time = std::max(f.capture_time + delay, last_publish_ + 1e-6);
  if (config_.drop_probability > 0.0)
    f.dropped = std::uniform_real_distribution<double>(0.0, 1.0)(drop_rng_) < config_.drop_probability;
  if (!f.dropped)
    last_publish_ = f.publish_time;
  next_capture_ += 1.0 / m.fps;
  return f;
}

}  // namespace ceiling_lamp_nav
