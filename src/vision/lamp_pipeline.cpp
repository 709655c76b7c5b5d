#include "ceiling_lamp_nav/vision/lamp_pipeline.h"

#include <stdexcept>
#include <string>

namespace ceiling_lamp_nav
{

namespace
{
bool sameShapes(const std::vector<LampShape>& a, const std::vector<LampShape>& b)
{
  if (a.size() != b.size())
    return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].length_px != b[i].length_px || a[i].width_px != b[i].width_px)
      return false;
  return true;
}
}  // namespace

LampPipeline::LampPipeline()
{
  tracker_.reserve(64);
  events_.reserve(128);
}

void LampPipeline::setMapLampSizes(const std::vector<std::pair<double, double>>& sizes, double plane_height)
{
  map_sizes_ = sizes;
  plane_height_ = plane_height;
}

void LampPipeline::setFallbackShape(double length, double width, double distance)
{
  fallback_length_ = length;
  fallback_width_ = width;
  fallback_distance_ = distance;
}

std::vector<LampShape> LampPipeline::shapesFor(const CameraModel& camera, std::optional<double> camera_height) const
{
  std::vector<LampShape> out;
  computeShapes(camera, camera_height, out);
  return out;
}

void LampPipeline::computeShapes(const CameraModel& camera, std::optional<double> camera_height,
                                 std::vector<LampShape>& out) const
{
  out.clear();
  double length = fallback_length_, width = fallback_width_, distance = fallback_distance_;
  if (!map_sizes_.empty())
  {
    if (!camera_height)
      return;  // the camera's height is not known for this frame: no shape
    length = map_sizes_.front().first;
    width = map_sizes_.front().second;
    distance = plane_height_ - *camera_height;
  }
  if (length <= 0.0 || width <= 0.0 || !(distance > 0.0))
    return;
  // Pinhole: a length L at distance Z spans L / Z * f pixels of the rectified frame.
  const double f = 0.5 * (camera.pfx + camera.pfy);
  const LampShape main{ length / distance * f, width / distance * f };
  out.push_back(main);
  const double px_per_m = main.length_px / length;
  for (std::size_t i = 1; i < map_sizes_.size(); ++i)
    out.push_back(LampShape{ map_sizes_[i].first * px_per_m, map_sizes_[i].second * px_per_m });
}

const std::vector<LampDetection>& LampPipeline::process(const FrameView& frame, const CameraModel& camera,
                                                        double stamp, std::optional<double> camera_height)
{
  if (camera.width != frame.width || camera.height != frame.height)
    throw std::invalid_argument("LampPipeline: frame " + std::to_string(frame.width) + "x" +
                                std::to_string(frame.height) + " but camera model " + std::to_string(camera.width) +
                                "x" + std::to_string(camera.height));
  detector_.setCamera(camera);  // rebuilds the tables only when the model changed
  computeShapes(camera, camera_height, scratch_shapes_);  // keeps its allocation
  if (!shapes_set_ || !sameShapes(scratch_shapes_, shapes_))
  {
    detector_.setLampShapes(scratch_shapes_);
    shapes_ = scratch_shapes_;
    shapes_set_ = true;
  }

  // Zero copy: a packed mono8 frame is read where it lies; anything else is converted once into
  // luma_, which keeps its allocation while the size stays the same.
  frame_stats_ = PipelineFrameStats{};
  frame_stats_.in_place = frame.format == PixelFormat::Mono8 && frame.step == static_cast<std::size_t>(frame.width);
  view_.width = frame.width;
  view_.height = frame.height;
  if (frame_stats_.in_place)
  {
    view_.data = frame.data;
    view_.step = frame.step;
  }
  else
  {
    const std::size_t n = static_cast<std::size_t>(frame.width) * frame.height;
    if (luma_.size() != n)
      luma_.assign(n, 0);
    extractLuminance(frame.format, frame.data, frame.width, frame.height, frame.step, luma_.data(),
                     static_cast<std::size_t>(frame.width));
    view_.data = luma_.data();
    view_.step = static_cast<std::size_t>(frame.width);
  }
  detector_.detect(view_, lamps_);

  // Track ids: a new resolution or time going backwards (a bag restarted) starts afresh.
  if (camera.width != tracker_width_ || camera.height != tracker_height_ || stamp < last_stamp_)
  {
    tracker_.reset();
    tracker_.setImageSize(camera.width, camera.height);
    tracker_width_ = camera.width;
    tracker_height_ = camera.height;
  }
  last_stamp_ = stamp;
  tracker_.update(lamps_, stamp, &events_);
  for (const TrackEvent& e : events_)
    (e.type == TrackEvent::kAppeared ? frame_stats_.tracks_started : frame_stats_.tracks_ended) += 1;
  frame_stats_.recovery_on = !shapes_.empty();
  return lamps_;
}

}  // namespace ceiling_lamp_nav
