#pragma once
//! @file run_components.h
//! @brief 8-connected components of the pixels above a threshold, in one pass over a raw frame.
//!
//! Rows are scanned 16 bytes at a time (SSE2) so that dark blocks, most of a ceiling image, cost
//! one compare each (a portable scalar loop does the same where SSE2 is missing or the CMake
//! option CLN_FORCE_SCALAR is on); bright pixels become runs, and runs are joined by union-find when they
//! touch 8-connectedly (paper eq. 5). Buffers are sized in reserve(); label() allocates nothing.

#include "ceiling_lamp_nav/capture/pixel_format.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief True when this build of the vision library uses its SSE2 paths; false when it runs
//! the portable scalar fallback (no SSE2, or built with CLN_FORCE_SCALAR).
bool visionSimdEnabled();

//! @brief Pixels x0 .. x1-1 of row y are above the threshold.
struct PixelRun
{
  int32_t y = 0;
  int32_t x0 = 0;
  int32_t x1 = 0;          //!< one past the last pixel
  int32_t component = -1;  //!< index into RunLabeler::components()
  int32_t next = -1;       //!< next run (in row order) of the same component, -1 at the end
};

//! @brief One 8-connected component.
struct RunComponent
{
  uint32_t area = 0;  //!< pixels
  int x_min = 0, y_min = 0, x_max = 0, y_max = 0;  //!< inclusive bounding box (px)
  int32_t first_run = -1;  //!< head of its run list
  int32_t last_run = -1;
};

//! @brief The runs of the last RunLabeler::label() call, in row order (top to bottom, left to
//! right within a row): a view into the labeler's buffer, valid until its next label() or
//! reserve().
class PixelRuns
{
public:
  PixelRuns(const PixelRun* data, std::size_t size) : data_(data), size_(size) {}
  const PixelRun* begin() const { return data_; }
  const PixelRun* end() const { return data_ + size_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const PixelRun& operator[](std::size_t i) const { return data_[i]; }

private:
  const PixelRun* data_;
  std::size_t size_;
};

class RunLabeler
{
public:
  //! @brief Sizes the buffers for frames up to width x height (allocates).
  void reserve(int width, int height);
  //! @brief Labels the pixels of `image` whose value is > threshold. Image must fit reserve().
  void label(const GrayView& image, int threshold);
  PixelRuns runs() const { return PixelRuns(runs_.data(), n_runs_); }
  const std::vector<RunComponent>& components() const { return components_; }

private:
  int32_t find(int32_t i);
  std::vector<PixelRun> runs_;  //!< sized for the most runs a reserved frame can have
  std::size_t n_runs_ = 0;      //!< runs of the last label()
  std::vector<int32_t> parent_;
  std::vector<int32_t> comp_of_root_;
  std::vector<RunComponent> components_;
  int width_ = 0, height_ = 0;
};

}  // namespace ceiling_lamp_nav
