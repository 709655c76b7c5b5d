#pragma once
//! @file simulator.h
//! @brief The simulator core, ROS-free: base model, scripted path (or external commands),
//! encoder sampling and the camera, stepped in simulated time. Used in-process by the scenario
//! recorder and by the SimNodelet. Units: m, rad, s; times are absolute sim seconds starting at
//! Scenario::start_time.

#include "ceiling_lamp_nav/sim/base_model.h"
#include "ceiling_lamp_nav/sim/camera_sim.h"
#include "ceiling_lamp_nav/sim/path_follower.h"
#include "ceiling_lamp_nav/sim/scenario.h"

#include <cstdint>
#include <random>

namespace ceiling_lamp_nav
{

//! @brief One encoder reading with the truth at the same time.
struct EncoderSample
{
  double t = 0.0;                   //!< (s)
  double left = 0.0, right = 0.0;   //!< encoder angles (rad), quantised, with slip
  double left_rate = 0.0, right_rate = 0.0;  //!< true wheel rates (rad/s)
  Pose2d truth;                     //!< true base_link pose in the map
  double v = 0.0, w = 0.0;          //!< true body velocity (m/s, rad/s)
};

class Simulator
{
public:
  //! @brief `seed` is the scenario's (already overridden by loadScenario when asked).
  explicit Simulator(const Scenario& scenario);

  double time() const { return t_; }
  double startTime() const { return scenario_.start_time; }
  //! @brief Last time to simulate (s): start + duration, or once the path is done + tail
  //! (bounded by max_duration); moves while the path is still running.
  double endTime() const;
  bool finished() const { return t_ >= endTime(); }

  //! @brief Scripted: the base follows the scenario path; otherwise it obeys setCommand().
  void setScripted(bool scripted) { scripted_ = scripted; }
  bool scripted() const { return scripted_; }
  void setCommand(double v, double w);

  //! @brief Integrates up to time `t` (s) in steps of at most physics_dt; the follower and the
  //! scenario's camera mode switches run at every step.
  void advanceTo(double t);

  //! @brief The next encoder reading or frame capture, whichever comes first, and which of the
  //! two are due then (both when they coincide).
  struct NextEvents
  {
    double t = 0.0;  //!< (s)
    bool encoder = false, frame = false;
  };
  NextEvents nextEvents() const;

  double nextEncoderTime() const { return next_encoder_; }
  //! @brief Reads the encoders now and schedules the next reading.
  EncoderSample sampleEncoders();

  //! @brief Captures the frame due now (camera().nextCaptureTime() <= time()) into `out`.
  FrameInfo captureFrame(uint8_t* out, size_t out_step);

  CameraSim& camera() { return camera_; }
  const CameraSim& camera() const { return camera_; }
  const BaseModel& base() const { return base_; }
  const PathFollower& follower() const { return follower_; }
  const Scenario& scenario() const { return scenario_; }
  bool pathDone() const { return follower_.done(); }

private:
  void applySwitches();

  Scenario scenario_;
  BaseModel base_;
  PathFollower follower_;
  CameraSim camera_;
  std::mt19937 slip_rng_;
  double t_ = 0.0;
  double next_encoder_ = 0.0;
  double path_done_time_ = -1.0;
  bool scripted_ = true;
  BaseCommand command_;
  std::vector<bool> switch_done_;
  double last_left_ = 0.0, last_right_ = 0.0, last_sample_t_ = 0.0;
};

}  // namespace ceiling_lamp_nav
