#pragma once
//! @file camera_sim.h
//! @brief The simulated upward webcam, ROS-free: resolution modes with their frame rates, the
//! mount on the base, capture controls (exposure with the paper's automatic exposure from the
//! background brightness, brightness, contrast), motion blur from speed x exposure time, lamps
//! out of order or flickering, bright non-lamps, webcam encodings and a capture-to-publication
//! delay. Images come from CeilingRenderer; truth from projectLamp(). Units: m, rad, s.

#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/control/wheel_odometry.h"
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/camera_model.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief One configured resolution.
struct CameraMode
{
  std::string name;  //!< "low", "high", ...
  int width = 0, height = 0;  //!< (px)
  double fps = 0.0;  //!< frame rate (Hz)
};

//! @brief Exposure time control. The renderer's relative exposure is time / reference_time.
struct ExposureParams
{
  double time = 0.01;              //!< exposure time (s); the start value when automatic
  double reference_time = 0.01;    //!< exposure time that renders a lamp at its nominal brightness (s)
  bool automatic = false;          //!< paper: set the exposure from the background brightness
  double target_background = 50.0; //!< automatic: wanted median grey level of the image
  double min_time = 0.001;         //!< automatic: bounds (s)
  double max_time = 0.04;
  double gain = 0.5;               //!< automatic: fraction of the log-ratio corrected per frame
};

//! @brief A lamp's brightness over time: out of order, or a square-wave / random flicker.
struct LampSchedule
{
  bool out_of_order = false;  //!< never lit
  double period = 0.0;        //!< square-wave period (s), 0 = steady
  double duty = 0.5;          //!< fraction of the period the lamp is lit
  double phase = 0.0;         //!< (s) offset of the wave
  double low = 0.0;           //!< radiance while "off" in the wave (relative)
  double random_off = 0.0;    //!< probability that the lamp is dark in any one frame
};

//! @brief Everything the camera simulation needs.
struct CameraSimConfig
{
  CameraModel model;                 //!< calibration at some resolution; modes scale it
  std::vector<CameraMode> modes;     //!< at least one; names unique
  std::string initial_mode;          //!< name of the mode to start in (empty = the first)
  PixelFormat encoding = PixelFormat::Mono8;
  double delay_min = 0.0;            //!< capture stamp -> publication (s), drawn uniformly per frame
  double delay_max = 0.0;
  Eigen::Isometry3d base_T_camera = Eigen::Isometry3d::Identity();  //!< mount: camera optical frame in base_link
  RenderOptions render;              //!< exposure field overridden by `exposure`
  ExposureParams exposure;
  CeilingScene scene;                //!< lamps of the map (radiance = nominal) and extras
  std::vector<std::string> lamp_ids; //!< map id of each scene.lamps entry (same order)
  std::vector<LampSchedule> schedules;  //!< empty or one per scene.lamps entry
  double lit_threshold = 0.2;        //!< radiance below which a lamp counts as dark in the ground truth
  //! @brief Probability that a captured frame is lost on the camera link (FrameInfo::dropped: it
  //! is rendered, so automatic exposure runs, but never published). Drawn from its own stream.
  double drop_probability = 0.0;

  //! @brief Empty when usable; otherwise what is wrong.
  std::string validate() const;
};

//! @brief Ground truth of a map lamp in one frame.
struct LampInFrame
{
  std::string id;
  LampTruth truth;
  double radiance = 0.0;  //!< radiance it was rendered with
};

//! @brief What one captured frame is.
struct FrameInfo
{
  uint64_t seq = 0;
  double capture_time = 0.0;   //!< (s) the header stamp
  double publish_time = 0.0;   //!< (s) capture_time + delay, never earlier than the previous frame's
  int mode = 0;                //!< index into modes
  int width = 0, height = 0;
  size_t step = 0;             //!< bytes per row written
  PixelFormat encoding = PixelFormat::Mono8;
  double exposure_time = 0.0;  //!< (s)
  Eigen::Vector2d blur_px{ 0.0, 0.0 };
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();
  std::vector<LampInFrame> lamps;  //!< lit map lamps whose centre projects into the image
  bool dropped = false;  //!< lost on the link (CameraSimConfig::drop_probability): not to be published
};

class CameraSim
{
public:
  //! @throws std::invalid_argument when the configuration is unusable (the message says why).
  CameraSim(const CameraSimConfig& config, uint32_t seed);

  //! @brief Switches resolution; the next frame comes one new frame period after `t` (s).
  //! Returns false (and leaves the mode) when `name` is not a configured mode.
  bool setMode(const std::string& name, double t);
  int modeIndex() const { return mode_; }
  const CameraMode& mode() const { return config_.modes[mode_]; }
  const std::vector<CameraMode>& modes() const { return config_.modes; }
  //! @brief Calibration of the current mode (K and P scaled from the configured model).
  const CameraModel& model() const { return models_[mode_]; }
  const CameraModel& model(int mode) const { return models_[mode]; }
  //! @brief Bytes per row for the current mode and encoding (no padding).
  size_t step() const;
  //! @brief Time of the next capture (s).
  double nextCaptureTime() const { return next_capture_; }
  //! @brief Sets the time of the first capture (s).
  void start(double t);

  //! @brief Captures the frame due at nextCaptureTime() for the true base pose and velocity at
  //! that time; renders it encoded into `out` (height() rows of at least step() bytes, `out_step`
  //! apart) and schedules the next frame.
  FrameInfo capture(const Pose2d& base_pose, double v, double w, uint8_t* out, size_t out_step);

  double exposureTime() const { return exposure_time_; }
  const Eigen::Isometry3d& baseTCamera() const { return config_.base_T_camera; }
  const CameraSimConfig& config() const { return config_; }

  //! @brief Pose of the camera optical frame in the world for a base pose (z = 0 at the floor).
  Eigen::Isometry3d worldTCamera(const Pose2d& base_pose) const;

private:
  double radianceAt(size_t i, double t);
  void autoExpose(const uint8_t* gray, int width, int height, size_t step);

  CameraSimConfig config_;
  std::vector<CameraModel> models_;
  std::vector<std::unique_ptr<CeilingRenderer>> renderers_;  //!< one per mode, built on first use
  int mode_ = 0;
  double next_capture_ = 0.0;
  double last_publish_ = -1e300;
  uint64_t seq_ = 0;
  double exposure_time_ = 0.01;
  std::mt19937 noise_rng_, event_rng_, drop_rng_;
  std::vector<uint8_t> gray_;  //!< mono render buffer for the 4:2:2 and colour encodings
  std::vector<uint32_t> hist_;
  std::vector<double> nominal_, radiance_;  //!< per map lamp: configured and current radiance
};

}  // namespace ceiling_lamp_nav
