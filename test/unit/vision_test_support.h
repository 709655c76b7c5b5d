#pragma once
// Helpers shared by the vision gtests that score detections against rendered truth.

#include "ceiling_lamp_nav/vision/lamp_detection.h"

#include <cmath>
#include <vector>

namespace ceiling_lamp_nav
{

//! The detection whose centre is closest to (u, v) and nearer than `gate` (px); null when none is.
inline const LampDetection* nearestDetection(const std::vector<LampDetection>& lamps, double u, double v,
                                             double gate)
{
  const LampDetection* best = nullptr;
  for (const LampDetection& l : lamps)
  {
    const double d = std::hypot(l.u - u, l.v - v);
    if (d < gate)
    {
      gate = d;
      best = &l;
    }
  }
  return best;
}

}  // namespace ceiling_lamp_nav
