#include "ceiling_lamp_nav/vision/rectifier.h"

#include <visp3/core/vpImage.h>
#include <visp3/core/vpImageTools.h>

#include <omp.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ceiling_lamp_nav
{

template <class ToRaw>
void Rectifier::fill(int width, int height, ToRaw to_raw)
{
  const unsigned int h = static_cast<unsigned int>(height), w = static_cast<unsigned int>(width);
  map_u_.resize(h, w, false, false);
  map_v_.resize(h, w, false, false);
  map_du_.resize(h, w, false, false);
  map_dv_.resize(h, w, false, false);
  for (unsigned int v = 0; v < h; ++v)
    for (unsigned int u = 0; u < w; ++u)
    {
      const Point2d r = to_raw(Point2d{ static_cast<double>(u), static_cast<double>(v) });
      const bool inside = std::isfinite(r.x) && std::isfinite(r.y) && r.x >= 0.0 && r.y >= 0.0 &&
                          r.x <= width - 1.0 && r.y <= height - 1.0;
      if (!inside)
      {
        // remap writes 0 for a source outside [0, w-1) x [0, h-1).
        map_u_[v][u] = -1;
        map_v_[v][u] = -1;
        map_du_[v][u] = 0.0f;
        map_dv_[v][u] = 0.0f;
        continue;
      }
      const double fu = std::floor(r.x), fv = std::floor(r.y);
      map_u_[v][u] = static_cast<int>(fu);
      map_v_[v][u] = static_cast<int>(fv);
      map_du_[v][u] = static_cast<float>(r.x - fu);
      map_dv_[v][u] = static_cast<float>(r.y - fv);
    }
  width_ = width;
  height_ = height;
}

bool Rectifier::build(const CameraModel& camera)
{
  if (ready() && from_camera_ && camera == camera_)
    return false;
  const std::string why = camera.validate();
  if (!why.empty())
    throw std::invalid_argument("Rectifier: camera model unusable: " + why);
  fill(camera.width, camera.height, [&camera](const Point2d& r) { return camera.rectifiedToRaw(r); });
  camera_ = camera;
  from_camera_ = true;
  map_key_ = nullptr;
  return true;
}

bool Rectifier::build(const ErrorMap& map)
{
  if (ready() && !from_camera_ && map_key_ == &map)
    return false;
  const std::string why = map.validate();
  if (!why.empty())
    throw std::invalid_argument("Rectifier: error map unusable: " + why);
  fill(map.width, map.height, [&map](const Point2d& r) { return map.idealToRaw(r.x, r.y); });
  from_camera_ = false;
  map_key_ = &map;
  return true;
}

Point2d Rectifier::source(int u, int v) const
{
  if (!ready() || u < 0 || v < 0 || u >= width_ || v >= height_)
    throw std::out_of_range("Rectifier::source: pixel outside the maps");
  const unsigned int uu = static_cast<unsigned int>(u), vv = static_cast<unsigned int>(v);
  return { map_u_[vv][uu] + static_cast<double>(map_du_[vv][uu]), map_v_[vv][uu] + static_cast<double>(map_dv_[vv][uu]) };
}

void Rectifier::rectify(const GrayView& raw, uint8_t* out)
{
  if (!ready())
    throw std::logic_error("Rectifier::rectify: no maps built (call build() first)");
  if (raw.width != width_ || raw.height != height_ || !raw.data || !out)
    throw std::invalid_argument("Rectifier::rectify: image " + std::to_string(raw.width) + "x" +
                                std::to_string(raw.height) + " does not match the maps " + std::to_string(width_) +
                                "x" + std::to_string(height_) + " (or a null buffer)");
  const unsigned int h = static_cast<unsigned int>(height_), w = static_cast<unsigned int>(width_);
  const uint8_t* src = raw.data;
  last_in_place_ = raw.step == static_cast<size_t>(width_);
  if (!last_in_place_)
  {
    // vpImage has no row stride: pack the rows once.
    packed_.resize(static_cast<size_t>(w) * h);
    for (unsigned int v = 0; v < h; ++v)
      std::memcpy(packed_.data() + static_cast<size_t>(v) * w, raw.row(static_cast<int>(v)), w);
    src = packed_.data();
  }
  // vpImage's external-memory constructor takes a non-const pointer. The const_cast is safe:
  // `input` is only ever passed as `const vpImage&` to remap (which only reads it), and with
  // copyData = false it neither copies, frees nor writes the memory (hasOwnership is false).
  const vpImage<unsigned char> input(const_cast<unsigned char*>(src), h, w, false);
  // remap's resize() of an image of the same size keeps the wrapped buffer: it writes `out`.
  vpImage<unsigned char> output(out, h, w, false);
  const int caller_threads = omp_get_max_threads();
  omp_set_num_threads(threads_);  // this thread's next parallel regions only
  vpImageTools::remap(input, map_u_, map_v_, map_du_, map_dv_, output);
  omp_set_num_threads(caller_threads);
}

}  // namespace ceiling_lamp_nav
