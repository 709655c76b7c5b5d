#include "ceiling_lamp_nav/capture/frame_age.h"

#include <algorithm>

namespace ceiling_lamp_nav
{

const char* frameAgeSourceName(FrameAgeSource s)
{
  switch (s)
  {
    case FrameAgeSource::Driver:
      return "driver";
    case FrameAgeSource::Corrected:
      return "driver, offset corrected";
    case FrameAgeSource::Fallback:
      break;
  }
  return "fallback latency";
}

FrameAgeEstimator::FrameAgeEstimator(double fallback_latency, double max_latency)
  : fallback_latency_(fallback_latency), max_latency_(std::max(max_latency, fallback_latency))
{
}

void FrameAgeEstimator::reset()
{
  count_ = 0;
  next_ = 0;
  least_ = 0.0;
  offset_ = 0.0;
  source_ = FrameAgeSource::Fallback;
}

double FrameAgeEstimator::age(const CapturedFrame& f)
{
  if (!f.timestamp_monotonic || !(f.timestamp > 0.0))
  {
    // Realtime or unknown clock: the stamp cannot be compared with CLOCK_MONOTONIC at all.
    source_ = FrameAgeSource::Fallback;
    offset_ = 0.0;
    return fallback_latency_;
  }
  const double delay = f.dequeue_monotonic - f.timestamp;
  delays_[next_] = delay;
  next_ = (next_ + 1) % kWindow;
  ++count_;
  const size_t n = std::min(count_, kWindow);
  least_ = *std::min_element(delays_.begin(), delays_.begin() + static_cast<std::ptrdiff_t>(n));
  const bool plausible = least_ >= 0.0 && least_ <= max_latency_;
  if (plausible)
  {
    source_ = FrameAgeSource::Driver;
    offset_ = 0.0;
    return std::max(0.0, delay);
  }
  if (count_ < kMinFrames)
  {
    // Too few frames to tell an offset clock from one late frame.
    source_ = FrameAgeSource::Fallback;
    offset_ = 0.0;
    return fallback_latency_;
  }
  // The least delayed frame of the window had the best-case latency; the others are older by what
  // the driver's own (consistent) clock says.
  offset_ = fallback_latency_ - least_;
  source_ = FrameAgeSource::Corrected;
  return std::max(0.0, delay + offset_);
}

}  // namespace ceiling_lamp_nav
