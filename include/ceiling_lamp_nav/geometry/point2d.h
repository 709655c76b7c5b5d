#pragma once
//! @file point2d.h
//! @brief A point of the plane: image coordinates (px), normalized camera coordinates, or metres.

namespace ceiling_lamp_nav
{

//! @brief A 2-D point; the unit is the caller's (pixels, normalized coordinates, metres).
struct Point2d
{
  double x = 0.0;
  double y = 0.0;
};

}  // namespace ceiling_lamp_nav
