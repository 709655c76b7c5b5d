#pragma once
//! @file lamp_detection.h
//! @brief What the detector reports for one lamp in one image (ROS-free mirror of Lamp.msg).

#include <cstdint>

namespace ceiling_lamp_nav
{

//! @brief One lamp measured in one image. Pixel quantities are in the rectified pixel frame (P of
//! camera_info), pixel centres at integer coordinates; angles in rad.
struct LampDetection
{
  double u = 0.0, v = 0.0;   //!< centre of the lamp rectangle (px)
  double theta = 0.0;        //!< long axis from +u toward +v (rad), in (-pi/2, pi/2]
  double cog_u = 0.0, cog_v = 0.0;  //!< paper eq. 6 luminance-weighted centre of gravity (px)
  uint32_t area = 0;         //!< pixels of the visible component in the raw image
  //! cut by the raw image border or by the edge of the lens model's valid domain. Lamps are
  //! measured from raw pixels, so a lamp inside the raw image but partly outside the rectified
  //! image's frame is not partial (its u, v may then lie outside [0, width)).
  bool partial = false;
  bool recovered = false;    //!< partial lamp completed from its known rectangle
  double length = 0.0;       //!< measured long side (px, rectified)
  double width = 0.0;        //!< measured short side (px, rectified)
  double reliability = 0.0;  //!< 0..1
  double sigma_u = 0.0, sigma_v = 0.0, sigma_theta = 0.0;  //!< 1-sigma (px, px, rad)
  int bbox_x = 0, bbox_y = 0, bbox_w = 0, bbox_h = 0;      //!< raw-image bounding box (px)
  uint32_t track_id = 0;     //!< filled by LampTracker (0 = untracked)
};

}  // namespace ceiling_lamp_nav
