#include "ceiling_lamp_nav/capture/frame_age.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

double FrameAgeEstimator::leastOfLast(size_t n) const
{
  double least = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i <= n; ++i)
    least = std::min(least, delays_[(next_ + kWindow - i) % kWindow]);
  return least;
}

void FrameAgeEstimator::restartFromRecent()
{
  std::array<double, kMinFrames> recent{};
  for (size_t i = 0; i < kMinFrames; ++i)
    recent[i] = delays_[(next_ + kWindow - kMinFrames + i) % kWindow];
  std::copy(recent.begin(), recent.end(), delays_.begin());
  count_ = kMinFrames;
  next_ = kMinFrames;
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
  const double recent = leastOfLast(std::min(count_, kMinFrames));
  if (plausible(recent))
  {
    source_ = FrameAgeSource::Driver;
    offset_ = 0.0;
    least_ = leastOfLast(std::min(count_, kWindow));
    return std::max(0.0, delay);
  }
  if (count_ < kMinFrames)
  {
    // Too few frames to tell an offset clock from a few late ones.
    source_ = FrameAgeSource::Fallback;
    offset_ = 0.0;
    least_ = recent;
    return fallback_latency_;
  }
  least_ = leastOfLast(std::min(count_, kWindow));
  if (plausible(least_) || std::abs(recent - least_) > max_latency_)
  {
    // The offset appeared or jumped within the window: the older frames had another one.
    restartFromRecent();
    least_ = recent;
  }
  // The least delayed frame of the window had the best-case latency; the others are older by what
  // the driver's own (consistent) clock says.
  offset_ = fallback_latency_ - least_;
  source_ = FrameAgeSource::Corrected;
  return std::max(0.0, delay + offset_);
}

}  // namespace ceiling_lamp_nav
