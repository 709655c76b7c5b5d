#pragma once
//! @file exposure_controller.h
//! @brief Background-brightness measurement and exposure control (paper, section II: "the algorithm
//! dynamically computes the background brightness and then sets the webcam exposure"). ROS-free.

#include <cstddef>
#include <cstdint>
#include <string>

#include "ceiling_lamp_nav/capture/pixel_format.h"

namespace ceiling_lamp_nav
{

//! @brief A non-owning view of the luminance samples of a frame in any supported layout: pixel
//! (u, v) has its Y at data[v * step + u * pixel_stride] (Mono8: stride 1, YUYV: 2, UYVY: 2 with
//! data pointing one byte in).
struct LumaView
{
  const uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  size_t step = 0;       //!< bytes between rows
  int pixel_stride = 1;  //!< bytes between horizontally adjacent Y samples
};

//! @brief The luminance view of a frame of format f (Mono8, Yuyv, Uyvy; throws std::invalid_argument
//! for RGB/BGR, which carry no Y plane).
LumaView makeLumaView(PixelFormat f, const uint8_t* data, int width, int height, size_t step);

//! @brief Tuning of ExposureController. Luminance levels are 0..255.
struct ExposureConfig
{
  double target_background = 60.0;  //!< wanted background (ceiling) luminance, levels
  double background_quantile = 0.5;  //!< background = this quantile of the non-lamp samples (0..1)
  int lamp_threshold = 200;          //!< samples >= this are lamps/saturated and excluded, levels
  double min_background_fraction = 0.2;  //!< fewer non-lamp samples than this fraction: overexposed
  int sample_stride = 4;             //!< sample every Nth pixel in u and v (sparse sampling)
  double deadband = 6.0;     //!< |background - target| below this ends an adjustment, levels
  double resume_band = 15.0;  //!< a settled controller starts adjusting again only beyond this, levels
  double kp = 0.6;            //!< proportional gain on log(target/background) -> log exposure
  double ki = 0.15;           //!< integral gain (per update) on the same error
  double max_step_ratio = 0.5;   //!< largest relative exposure change per update (0.5 = x1.5 or /1.5)
  int settle_updates = 1;     //!< updates skipped after a change (the sensor applies it a frame late)
  double min_exposure = 1.0;  //!< control range (device units), from the device's VIDIOC_QUERYCTRL
  double max_exposure = 10000.0;
  double exposure_step = 1.0;  //!< control granularity (device units); outputs are multiples of it
};

//! @brief Empty when the configuration is usable; otherwise every problem, "; "-separated.
std::string validateExposureConfig(const ExposureConfig& c);

//! @brief Result of one measurement.
struct BackgroundMeasurement
{
  double background = 0.0;   //!< estimated background luminance, levels (255 when overexposed)
  size_t samples = 0;        //!< samples looked at
  size_t lamp_samples = 0;   //!< of those, >= lamp_threshold (excluded)
  bool overexposed = false;  //!< too few non-lamp samples: the whole view is saturated
};

//! @brief Background brightness of a frame: the background_quantile of the sparse samples below
//! lamp_threshold (lamps are a small bright minority on a ceiling, so a median of the rest is the
//! ceiling itself and does not move when a lamp enters the view). No allocation.
BackgroundMeasurement measureBackground(const LumaView& img, const ExposureConfig& c);

//! @brief Result of one controller update.
struct ExposureUpdate
{
  BackgroundMeasurement measurement;
  double exposure = 0.0;  //!< exposure to apply (device units, within range, multiple of the step)
  bool changed = false;   //!< exposure differs from the current value: write the control
  bool settled = false;   //!< within the hysteresis band, not adjusting
};

//! @brief Damped PI controller from measured background to exposure, in the log domain (the
//! background brightness is about proportional to exposure time, so a log-domain law has the same
//! dynamics whatever the scene). Hysteresis: once within `deadband` it holds the exposure until the
//! error exceeds `resume_band`, so noise and a lamp passing by do not make it hunt. Deterministic:
//! the output depends only on the sequence of inputs.
class ExposureController
{
public:
  //! @brief Throws std::invalid_argument naming every bad field (validateExposureConfig).
  explicit ExposureController(const ExposureConfig& config);

  //! @brief Updates the range when the device reports its control (device units).
  void setRange(double min_exposure, double max_exposure, double step);
  const ExposureConfig& config() const { return config_; }

  //! @brief One step from a frame's luminance and the exposure currently applied (device units).
  ExposureUpdate update(const LumaView& img, double current_exposure);
  //! @brief One step from an already measured background (levels); used by update() and tests.
  ExposureUpdate updateFromBackground(const BackgroundMeasurement& m, double current_exposure);

  //! @brief Forget the integral and hysteresis state (after a resolution change or reconnect).
  void reset();

private:
  double quantize(double exposure) const;

  ExposureConfig config_;
  double integral_ = 0.0;  // accumulated log error
  bool settled_ = false;
  int skip_ = 0;
};

}  // namespace ceiling_lamp_nav
