#pragma once
//! @file frame_age.h
//! @brief From a driver's buffer stamp to the age of a frame at its dequeue, with the classic
//! webcam driver bug handled: a UVC driver's stamps can be off the system's CLOCK_MONOTONIC by
//! hundreds of ms (a wrong conversion of the camera's own clock, or a driver that stamps with
//! another clock while it sets the monotonic flag). A frame cannot be older at its dequeue than
//! exposure + readout + transfer, nor younger than 0; when even the least delayed frame of a recent
//! window breaks those bounds the driver's clock is offset, and the estimator corrects it: the
//! least delayed frame is given the configured best-case latency and the others keep the driver's
//! (jitter-free) spacing. The decision is taken on the last kMinFrames frames (so that a jump of the
//! driver's clock mid-stream is followed within kMinFrames frames, and one late dequeue is not an
//! offset: the frames after it are prompt again); the offset on the whole window (less jitter),
//! which restarts from the recent frames when the offset jumps. ROS-free, no allocation per frame.

#include <array>
#include <cstddef>
#include <cstdint>

#include "ceiling_lamp_nav/capture/capture_device.h"

namespace ceiling_lamp_nav
{

//! @brief Where a frame's age came from.
enum class FrameAgeSource
{
  Driver,     //!< the driver's monotonic stamp, used as it is
  Corrected,  //!< the driver's stamp corrected by the estimated clock offset
  Fallback,   //!< no usable stamp: the configured latency
};

//! @brief "driver", "driver, offset corrected", "fallback latency" (diagnostics).
const char* frameAgeSourceName(FrameAgeSource s);

//! @brief Estimates each frame's age (s between its capture and its dequeue) from the driver's
//! stamps; reset it when a stream (re)starts, since a new stream may bring a new clock offset.
class FrameAgeEstimator
{
public:
  //! @brief Frames in the sliding window whose least delay tells the driver clock's offset.
  static constexpr size_t kWindow = 32;
  //! @brief Recent frames whose least delay decides between the driver's clock and an offset one;
  //! also the frames needed before an offset is trusted (before: the fallback latency).
  static constexpr size_t kMinFrames = 4;

  //! @param fallback_latency s, the age of a frame whose stamp is unusable, and the best-case age
  //!   an offset-corrected stream is anchored to (timestamp_latency)
  //! @param max_latency s, the largest plausible best-case delay between the driver's stamp and the
  //!   dequeue (timestamp_max_latency); a window whose least delay is beyond it (or below 0) means
  //!   the driver's clock is offset
  FrameAgeEstimator(double fallback_latency, double max_latency);

  //! @brief Forgets the window (a new stream: the offset is estimated afresh).
  void reset();
  //! @brief The age of `f` at f.dequeue_monotonic, s (>= 0).
  double age(const CapturedFrame& f);

  //! @brief Where the last age came from.
  FrameAgeSource source() const { return source_; }
  //! @brief Estimated offset of the driver clock, s (stamp - true capture time; 0 unless Corrected).
  double offset() const { return offset_; }
  //! @brief Least delay (dequeue - stamp) in the window, s (meaningful once frames were seen).
  double leastDelay() const { return least_; }

private:
  bool plausible(double least) const { return least >= 0.0 && least <= max_latency_; }
  double leastOfLast(size_t n) const;
  void restartFromRecent();

  double fallback_latency_;
  double max_latency_;
  std::array<double, kWindow> delays_{};
  size_t count_ = 0;  // frames seen since reset (the window holds min(count_, kWindow))
  size_t next_ = 0;   // ring index
  double least_ = 0.0;
  double offset_ = 0.0;
  FrameAgeSource source_ = FrameAgeSource::Fallback;
};

}  // namespace ceiling_lamp_nav
