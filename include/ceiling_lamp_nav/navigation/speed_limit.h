#pragma once
//! @file speed_limit.h
//! @brief The speed limit that guarantees every lamp on the way is seen fully in at least N
//! processed images (paper section IV; formula and derivation in doc/control.md#speed-limit).
//! ROS-free. Units: m, s, rad, pixels.

#include <vector>

namespace ceiling_lamp_nav
{

//! @brief The camera as the speed limit needs it: a pinhole looking straight up at the lamp
//! plane, with the image axes' directions in the robot frame (forward, left).
struct CameraView
{
  int width = 352, height = 288;              //!< image size of the current resolution (px)
  double fx = 300.0, fy = 300.0, cx = 175.5, cy = 143.5;  //!< undistorted intrinsics (camera_info P)
  double distance = 2.5;      //!< camera centre to the lamp plane (m), > 0
  //! Directions in the robot frame (forward, left) of the optical x axis (+u) and y axis (+v),
  //! unit vectors; the default is the simulator's zero mount (top of the image = forward).
  double ux_fwd = 0.0, ux_left = 1.0;
  double vy_fwd = -1.0, vy_left = 0.0;
  double cam_fwd = 0.0, cam_left = 0.0;  //!< camera centre in the robot frame (m)
  double margin_px = 3.0;     //!< a lamp counts as fully in view only this far inside the border
};

//! @brief A lamp relative to a straight pass: its size and the angle of its long axis to the
//! direction of travel.
struct LampPass
{
  double length = 1.2, width = 0.3;  //!< (m)
  double relative_yaw = 0.0;          //!< long axis minus travel heading (rad)
  //! Signed lateral offset of the robot's path from the lamp centre (m, + when the lamp is to
  //! the robot's left).
  double lateral = 0.0;
};

//! @brief The interval of robot positions along a straight pass (s, m; 0 where the robot
//! origin is abreast of the lamp centre, + ahead) in which the whole lamp (its four corners) is
//! inside the image, `margin_px` from the border (pixel centres 0 .. width - 1, 0 .. height - 1),
//! the robot driving heading 0, so the lamp centre is at (-s, lateral) in the robot frame.
//! Exact for the pinhole model: the intersection
//! of the 16 half-line constraints (4 corners x 4 borders).
struct VisibilityWindow
{
  bool visible = false;    //!< false: the lamp is never fully in view on this pass
  double s_begin = 0.0, s_end = 0.0;
  double length() const { return visible ? s_end - s_begin : 0.0; }
};
VisibilityWindow lampVisibilityWindow(const CameraView& cam, const LampPass& lamp);

//! @brief Image processing as the speed limit needs it: measured rates and delays.
struct ProcessingRate
{
  double frame_rate = 10.0;       //!< processed images per second, measured (Hz), > 0
  double processing_delay = 0.0;  //!< image time to lamps available (s), measured, >= 0
};

//! @brief Speed limit (m/s) so that the lamp is fully visible in >= `frames` processed images
//! and the last of them is processed while the lamp is still fully in view:
//!   v_max = W / (frames / r + d)
//! with W the visibility window length, r the processed frame rate and d the processing delay.
//! 0 when the lamp is never fully in view on this pass; `frames` >= 1.
double lampSpeedLimit(const CameraView& cam, const LampPass& lamp, const ProcessingRate& rate, int frames);

//! @brief Number of images, taken at t0 + k / r (k = 0, 1, ...), in which the lamp is fully in
//! view while the robot drives the pass at constant `speed` from s = s_start: the brute-force
//! count (projects the four corners of every image) that the formula is tested against.
//! Image times before t0 (t < 0) are not taken; the pass ends at s = s_stop.
int countFramesFullyInView(const CameraView& cam, const LampPass& lamp, double speed, double frame_rate,
                           double t0, double s_start, double s_stop);

//! @brief The times (s, from the start of the pass) of the images that countFramesFullyInView
//! counts, in order.
std::vector<double> imageTimesFullyInView(const CameraView& cam, const LampPass& lamp, double speed,
                                          double frame_rate, double t0, double s_start, double s_stop);

}  // namespace ceiling_lamp_nav
