#include "ceiling_lamp_nav/capture/exposure_controller.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{

LumaView makeLumaView(PixelFormat f, const uint8_t* data, int width, int height, size_t step)
{
  LumaView v;
  v.width = width;
  v.height = height;
  v.step = step;
  switch (f)
  {
    case PixelFormat::Mono8:
      v.data = data;
      v.pixel_stride = 1;
      return v;
    case PixelFormat::Yuyv:  // Y0 U Y1 V
      v.data = data;
      v.pixel_stride = 2;
      return v;
    case PixelFormat::Uyvy:  // U Y0 V Y1
      v.data = data ? data + 1 : nullptr;
      v.pixel_stride = 2;
      return v;
    case PixelFormat::Rgb8:
    case PixelFormat::Bgr8:
      break;
  }
  throw std::invalid_argument(std::string("makeLumaView: format '") + toEncoding(f) +
                              "' has no luminance plane (expected mono8, yuv422 or yuv422_yuy2)");
}

std::string validateExposureConfig(const ExposureConfig& c)
{
  std::ostringstream err;
  auto bad = [&err](const std::string& what) { err << (err.tellp() > 0 ? "; " : "") << what; };
  if (!(c.target_background > 0.0 && c.target_background < 255.0))
    bad("target_background " + std::to_string(c.target_background) + " not in (0, 255)");
  if (!(c.background_quantile >= 0.0 && c.background_quantile <= 1.0))
    bad("background_quantile " + std::to_string(c.background_quantile) + " not in [0, 1]");
  if (c.lamp_threshold < 1 || c.lamp_threshold > 256)
    bad("lamp_threshold " + std::to_string(c.lamp_threshold) + " not in [1, 256]");
  else if (c.lamp_threshold <= c.target_background)
    bad("lamp_threshold " + std::to_string(c.lamp_threshold) + " must exceed target_background " +
        std::to_string(c.target_background));
  if (!(c.min_background_fraction >= 0.0 && c.min_background_fraction <= 1.0))
    bad("min_background_fraction " + std::to_string(c.min_background_fraction) + " not in [0, 1]");
  if (c.sample_stride < 1)
    bad("sample_stride " + std::to_string(c.sample_stride) + " must be >= 1");
  if (!(c.deadband >= 0.0))
    bad("deadband " + std::to_string(c.deadband) + " must be >= 0");
  if (!(c.resume_band >= c.deadband))
    bad("resume_band " + std::to_string(c.resume_band) + " must be >= deadband " + std::to_string(c.deadband));
  if (!(c.kp >= 0.0 && c.kp <= 1.5))
    bad("kp " + std::to_string(c.kp) + " not in [0, 1.5] (larger oscillates)");
  if (!(c.ki >= 0.0 && c.ki <= 1.0))
    bad("ki " + std::to_string(c.ki) + " not in [0, 1]");
  if (!(c.kp > 0.0 || c.ki > 0.0))
    bad("kp and ki are both 0: the controller would never move");
  if (!(c.max_step_ratio > 0.0 && std::isfinite(c.max_step_ratio)))
    bad("max_step_ratio " + std::to_string(c.max_step_ratio) + " must be > 0");
  if (c.settle_updates < 0)
    bad("settle_updates " + std::to_string(c.settle_updates) + " must be >= 0");
  if (!(std::isfinite(c.min_exposure) && std::isfinite(c.max_exposure) && c.min_exposure <= c.max_exposure))
    bad("exposure range [" + std::to_string(c.min_exposure) + ", " + std::to_string(c.max_exposure) +
        "] is empty or not finite");
  if (!(c.exposure_step > 0.0 && std::isfinite(c.exposure_step)))
    bad("exposure_step " + std::to_string(c.exposure_step) + " must be > 0");
  return err.str();
}

BackgroundMeasurement measureBackground(const LumaView& img, const ExposureConfig& c)
{
  BackgroundMeasurement m;
  if (!img.data || img.width <= 0 || img.height <= 0)
  {
    m.overexposed = false;
    return m;
  }
  std::array<uint32_t, 256> hist{};
  const int s = std::max(1, c.sample_stride);
  // Start half a stride in so that the sample grid is centred (borders are often vignetted).
  for (int v = s / 2; v < img.height; v += s)
  {
    const uint8_t* row = img.data + static_cast<size_t>(v) * img.step;
    for (int u = s / 2; u < img.width; u += s)
      ++hist[row[static_cast<size_t>(u) * img.pixel_stride]];
  }
  size_t background_samples = 0;
  for (int i = 0; i < 256; ++i)
  {
    m.samples += hist[i];
    if (i < c.lamp_threshold)
      background_samples += hist[i];
  }
  m.lamp_samples = m.samples - background_samples;
  if (m.samples == 0)
    return m;
  if (background_samples == 0 ||
      static_cast<double>(background_samples) < c.min_background_fraction * static_cast<double>(m.samples))
  {
    // Nearly everything is at lamp level: the ceiling itself is saturated.
    m.overexposed = true;
    m.background = 255.0;
    return m;
  }
  const double q = std::clamp(c.background_quantile, 0.0, 1.0);
  const size_t rank = std::min(background_samples - 1, static_cast<size_t>(q * static_cast<double>(background_samples - 1) + 0.5));
  size_t seen = 0;
  for (int i = 0; i < c.lamp_threshold && i < 256; ++i)
  {
    seen += hist[i];
    if (seen > rank)
    {
      m.background = i;
      break;
    }
  }
  return m;
}

ExposureController::ExposureController(const ExposureConfig& config) : config_(config)
{
  const std::string err = validateExposureConfig(config_);
  if (!err.empty())
    throw std::invalid_argument("ExposureController: " + err);
}

void ExposureController::setRange(double min_exposure, double max_exposure, double step)
{
  ExposureConfig c = config_;
  c.min_exposure = min_exposure;
  c.max_exposure = max_exposure;
  c.exposure_step = step > 0.0 ? step : 1.0;
  const std::string err = validateExposureConfig(c);
  if (!err.empty())
    throw std::invalid_argument("ExposureController::setRange: " + err);
  config_ = c;
  reset();
}

void ExposureController::reset()
{
  integral_ = 0.0;
  settled_ = false;
  skip_ = 0;
}

double ExposureController::quantize(double exposure) const
{
  const double lo = config_.min_exposure;
  const double hi = config_.max_exposure;
  double q = lo + std::round((std::clamp(exposure, lo, hi) - lo) / config_.exposure_step) * config_.exposure_step;
  if (q > hi)
    q -= config_.exposure_step;
  return std::clamp(q, lo, hi);
}

ExposureUpdate ExposureController::update(const LumaView& img, double current_exposure)
{
  return updateFromBackground(measureBackground(img, config_), current_exposure);
}

ExposureUpdate ExposureController::updateFromBackground(const BackgroundMeasurement& m, double current_exposure)
{
  ExposureUpdate out;
  out.measurement = m;
  const double current = std::isfinite(current_exposure) ? quantize(current_exposure) : config_.min_exposure;
  out.exposure = current;
  out.settled = settled_;
  if (m.samples == 0)
    return out;  // nothing measured: hold
  if (skip_ > 0)
  {
    // The frame was (probably) exposed before our last change took effect.
    --skip_;
    return out;
  }
  const double err_levels = m.background - config_.target_background;
  const double band = settled_ ? config_.resume_band : config_.deadband;
  if (std::abs(err_levels) <= band)
  {
    if (!settled_)
      integral_ = 0.0;  // arrived: the next adjustment starts from a clean state
    settled_ = true;
    out.settled = true;
    return out;
  }
  settled_ = false;
  out.settled = false;

  // Log domain: brightness ~ exposure, so log(target / background) is the log exposure change that
  // would bring the background to the target in one step; the gains damp it.
  const double e = std::log(config_.target_background / std::max(m.background, 1.0));
  const double log_lo = std::log(std::max(config_.min_exposure, 1e-9));
  const double log_hi = std::log(std::max(config_.max_exposure, 1e-9));
  const double log_cur = std::log(std::max(current, 1e-9));
  // Anti-windup: do not integrate an error the range cannot correct.
  const bool pinned = (e > 0.0 && log_cur >= log_hi - 1e-12) || (e < 0.0 && log_cur <= log_lo + 1e-12);
  const double max_log_step = std::log1p(config_.max_step_ratio);
  // Conditional integration: integrate only while the step is not rate-limited either, otherwise a
  // long climb from a dark start winds the integral up and the exposure overshoots.
  const double candidate = std::clamp(integral_ + e, -5.0, 5.0);
  if (!pinned && std::abs(config_.kp * e + config_.ki * candidate) <= max_log_step)
    integral_ = candidate;
  const double delta = std::clamp(config_.kp * e + config_.ki * integral_, -max_log_step, max_log_step);
  double next = quantize(std::exp(log_cur + delta));
  if (next == current && delta != 0.0)
  {
    // The step rounds to nothing: move by one control step toward the target (coarse controls,
    // e.g. a 1..10 range, would otherwise never move).
    next = quantize(current + (delta > 0.0 ? config_.exposure_step : -config_.exposure_step));
  }
  out.exposure = next;
  out.changed = next != current;
  if (out.changed)
    skip_ = config_.settle_updates;
  return out;
}

}  // namespace ceiling_lamp_nav
