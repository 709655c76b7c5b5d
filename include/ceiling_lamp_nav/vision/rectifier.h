#pragma once
//! @file rectifier.h
//! @brief Undistortion of whole frames through ViSP (vpImageTools::remap), ROS-free.
//!
//! The detector never needs a rectified frame (it maps lamp pixels through LensTables); people
//! and other nodes do (`camera/image_rect`, the debug image). ViSP's own lens model has a single
//! radial coefficient and cannot hold plumb_bob or the grid error map E, so the remap maps are
//! built once per lens from our own models: for every rectified pixel (the P frame of the
//! camera, or the error map's ideal frame) the raw position it comes from, by
//! CameraModel::rectifiedToRaw or ErrorMap::idealToRaw (the lens tables hold the other
//! direction, raw -> rectified). mapU/mapV hold its integer part, mapDu/mapDv the fraction, as
//! vpImageTools::initUndistortMap does. The rectified frame has the raw frame's size; rectified
//! pixels whose source is outside the raw image (or has no inverse) are 0 (black).
//!
//! Zero copy: a luminance view with packed rows (step == width; a mono8 message read in place,
//! or the pipeline's converted luminance) is wrapped by a vpImage<unsigned char> over its memory
//! (copyData = false), and the output vpImage wraps the caller's buffer (e.g. the outgoing
//! message's data), so remap reads and writes the final memory. A view with padded rows is
//! first packed into a scratch buffer (counted by lastInPlace()).
//!
//! Threads: ViSP's remap is an OpenMP loop with dynamic scheduling. On a loaded machine (two
//! cores shared with other nodes) its threads wait for each other: 16 ms per 352x288 frame with
//! two threads under load against 1.7 ms with one. The Rectifier therefore runs it with
//! setThreads() threads (default 1) and restores the calling thread's OpenMP setting after.

#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/error_map.h"

#include <visp3/core/vpArray2D.h>

#include <cstdint>
#include <vector>

namespace ceiling_lamp_nav
{

class Rectifier
{
public:
  //! @brief Builds the maps for a plumb_bob camera (rectified = camera_info's P frame) unless
  //! they were built for an equal camera; true when rebuilt. @throws std::invalid_argument
  //! when camera.validate() fails.
  bool build(const CameraModel& camera);
  //! @brief Builds the maps for the grid error map E (rectified = its ideal intrinsics) unless
  //! they were built for this map object (compared by address); true when rebuilt.
  //! @throws std::invalid_argument when map.validate() fails.
  bool build(const ErrorMap& map);

  bool ready() const { return width_ > 0; }
  int width() const { return width_; }
  int height() const { return height_; }

  //! @brief Rectified image of `raw` into `out` (width() * height() bytes, rows packed). `raw`
  //! is only read. @throws std::logic_error without maps, std::invalid_argument when the size
  //! of `raw` differs or a pointer is null.
  void rectify(const GrayView& raw, uint8_t* out);
  //! @brief OpenMP threads of remap (>= 1; default 1, see the file comment).
  void setThreads(int threads) { threads_ = threads < 1 ? 1 : threads; }
  //! @brief The last rectify() read the view's memory directly (no packing copy).
  bool lastInPlace() const { return last_in_place_; }

  //! @brief The raw position the rectified pixel (u, v) is read from, as the maps hold it
  //! (px; negative = outside, the pixel is black).
  Point2d source(int u, int v) const;

private:
  template <class ToRaw>
  void fill(int width, int height, ToRaw to_raw);

  int width_ = 0, height_ = 0;
  vpArray2D<int> map_u_, map_v_;
  vpArray2D<float> map_du_, map_dv_;
  CameraModel camera_;                 //!< the camera the maps were built for (no error map)
  const ErrorMap* map_key_ = nullptr;  //!< the error map they were built for, null: camera_
  bool from_camera_ = false;
  std::vector<uint8_t> packed_;  //!< scratch for views with padded rows
  bool last_in_place_ = false;
  int threads_ = 1;
};

}  // namespace ceiling_lamp_nav
