#include "ceiling_lamp_nav/vision/lamp_pipeline.h"

#include <algorithm>
#include <limits>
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
bool sameExpected(const std::optional<ExpectedLampSize>& a, const ExpectedLampSize& b)
{
  return a && a->min_area == b.min_area && a->max_area == b.max_area && a->min_aspect == b.min_aspect &&
         a->max_aspect == b.max_aspect && a->max_length == b.max_length && a->max_width == b.max_width;
}
}  // namespace

ExpectedLampSize expectedLampSize(const CameraModel& camera, const std::vector<std::pair<double, double>>& sizes,
                                  double distance_min, double distance_max, const PlausibleLamps& plausible)
{
  double a_min = plausible.length_min * plausible.width_min, a_max = plausible.length_max * plausible.width_max;
  double r_min = plausible.aspect_min, r_max = plausible.length_max / std::max(1e-6, plausible.width_min);
  double l_max = plausible.length_max, w_max = plausible.width_max;
  if (!sizes.empty())
  {
    a_min = r_min = std::numeric_limits<double>::infinity();
    a_max = r_max = l_max = w_max = 0.0;
    for (const auto& sz : sizes)
    {
      const double l = std::max(sz.first, sz.second), w = std::max(1e-6, std::min(sz.first, sz.second));
      a_min = std::min(a_min, l * w);
      a_max = std::max(a_max, l * w);
      r_min = std::min(r_min, l / w);
      r_max = std::max(r_max, l / w);
      l_max = std::max(l_max, l);
      w_max = std::max(w_max, w);
    }
  }
  const double f = 0.5 * (camera.pfx + camera.pfy), f2 = camera.pfx * camera.pfy;
  const double z_min = std::max(1e-3, std::min(distance_min, distance_max)), z_max = std::max(distance_min, distance_max);
  ExpectedLampSize e;
  e.min_area = a_min * f2 / (z_max * z_max);
  e.max_area = a_max * f2 / (z_min * z_min);
  e.min_aspect = r_min;
  e.max_aspect = r_max;
  e.max_length = l_max * f / z_min;
  e.max_width = w_max * f / z_min;
  return e;
}

ExpectedLampSize LampPipeline::expectedFor(const CameraModel& camera, std::optional<double> camera_height) const
{
  // Per frame: no copy of the size lists (the per-frame path allocates nothing).
  double z_min = plausible_.distance_min, z_max = plausible_.distance_max;
  if (!map_sizes_.empty())
  {
    if (camera_height && plane_height_ - *camera_height > 0.0)
      z_min = z_max = plane_height_ - *camera_height;
    return expectedLampSize(camera, map_sizes_, z_min, z_max, plausible_);
  }
  if (fallback_distance_ > 0.0)
    z_min = z_max = fallback_distance_;
  return expectedLampSize(camera, fallback_sizes_, z_min, z_max, plausible_);
}

const char* toString(TrackerBackend backend)
{
  return backend == TrackerBackend::VispDot2 ? "visp_dot2" : "lamp_tracker";
}

std::optional<TrackerBackend> parseTrackerBackend(const std::string& name)
{
  for (TrackerBackend b : { TrackerBackend::LampTracker, TrackerBackend::VispDot2 })
    if (name == toString(b))
      return b;
  return std::nullopt;
}

void LampPipeline::setTrackerParams(const LampTrackerParams& params)
{
  tracker_.setParams(params);
  if (visp_)
    visp_->setParams(params);
}

void LampPipeline::setVispDotParams(const VispDotParams& params)
{
  visp_params_ = params;
  if (visp_)
    visp_->setDotParams(params);
}

void LampPipeline::setTrackerPrediction(const Eigen::Isometry2d& prev_to_current)
{
  if (backend_ == TrackerBackend::VispDot2 && visp_)
    visp_->setPrediction(prev_to_current);
  else
    tracker_.setPrediction(prev_to_current);
}

void LampPipeline::setTrackerBackend(TrackerBackend backend)
{
  if (backend == backend_)
    return;
  backend_ = backend;
  if (backend == TrackerBackend::VispDot2 && !visp_)
  {
    visp_ = std::make_unique<VispDotTracker>(tracker_.params());
    visp_->setDotParams(visp_params_);
    visp_->reserve(64);
  }
  tracker_width_ = tracker_height_ = -1;  // restart the tracks on the next frame
}

const std::vector<LampTrack>& LampPipeline::tracks() const
{
  return backend_ == TrackerBackend::VispDot2 ? visp_->tracks() : tracker_.tracks();
}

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

void LampPipeline::setFallbackShape(double length, double width, double distance, bool size_known)
{
  fallback_sizes_.clear();
  if (size_known && length > 0.0 && width > 0.0)
    fallback_sizes_.emplace_back(length, width);
  fallback_length_ = length;
  fallback_width_ = width;
  fallback_distance_ = distance;
}

//! Track ids from the back end in use: a new resolution or time going backwards (a bag
//! restarted) starts afresh.
void LampPipeline::track(const std::shared_ptr<const ErrorMap>* map, const CameraModel& frame_camera, double stamp)
{
  const CameraModel& camera = detector_.camera();
  if (backend_ == TrackerBackend::VispDot2)
  {
    if (map)
      visp_->setErrorMap(*map);  // the raw -> pixel-frame tables, built once per lens
    else
      visp_->setCamera(frame_camera);
  }
  if (camera.width != tracker_width_ || camera.height != tracker_height_ || stamp < last_stamp_)
  {
    tracker_.reset();
    tracker_.setImageSize(camera.width, camera.height);
    if (visp_)
    {
      visp_->reset();
      visp_->setImageSize(camera.width, camera.height);
    }
    tracker_width_ = camera.width;
    tracker_height_ = camera.height;
  }
  last_stamp_ = stamp;
  if (backend_ == TrackerBackend::VispDot2)
    visp_->update(view_, detector_.lastStats().threshold_used, lamps_, stamp, &events_);
  else
    tracker_.update(lamps_, stamp, &events_);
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

void LampPipeline::setErrorMaps(const std::vector<ErrorMap>& maps)
{
  std::vector<std::shared_ptr<const ErrorMap>> out;
  for (std::size_t i = 0; i < maps.size(); ++i)
  {
    const std::string size = std::to_string(maps[i].width) + "x" + std::to_string(maps[i].height);
    if (const std::string err = maps[i].validate(); !err.empty())
      throw std::invalid_argument("LampPipeline: error map " + std::to_string(i) + " (" + size + "): " + err);
    for (const auto& m : out)
      if (m->width == maps[i].width && m->height == maps[i].height)
        throw std::invalid_argument("LampPipeline: two error maps for " + size + " (one per resolution)");
    out.push_back(std::make_shared<const ErrorMap>(maps[i]));
  }
  error_maps_ = std::move(out);
}

const ErrorMap* LampPipeline::errorMapFor(int width, int height) const
{
  for (const auto& m : error_maps_)
    if (m->width == width && m->height == height)
      return m.get();
  return nullptr;
}

const std::vector<LampDetection>& LampPipeline::process(const FrameView& frame, const CameraModel& frame_camera,
                                                        double stamp, std::optional<double> camera_height)
{
  const std::shared_ptr<const ErrorMap>* map = nullptr;
  for (const auto& m : error_maps_)
    if (m->width == frame.width && m->height == frame.height)
      map = &m;
  if (map)
    detector_.setErrorMap(*map);  // E takes precedence; tables built once per map
  else if (frame_camera.width != frame.width || frame_camera.height != frame.height)
    throw std::invalid_argument("LampPipeline: frame " + std::to_string(frame.width) + "x" +
                                std::to_string(frame.height) + " but camera model " +
                                std::to_string(frame_camera.width) + "x" + std::to_string(frame_camera.height));
  else
    detector_.setCamera(frame_camera);  // rebuilds the tables only when the model changed
  const CameraModel& camera = detector_.camera();  // the pixel frame of the lamps
  computeShapes(camera, camera_height, scratch_shapes_);  // keeps its allocation
  if (!shapes_set_ || !sameShapes(scratch_shapes_, shapes_))
  {
    detector_.setLampShapes(scratch_shapes_);
    shapes_ = scratch_shapes_;
    shapes_set_ = true;
  }
  const ExpectedLampSize expected = expectedFor(camera, camera_height);
  if (!sameExpected(detector_.expectedLampSize(), expected))
    detector_.setExpectedLampSize(expected);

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

  track(map, frame_camera, stamp);
  for (const TrackEvent& e : events_)
    (e.type == TrackEvent::kAppeared ? frame_stats_.tracks_started : frame_stats_.tracks_ended) += 1;
  frame_stats_.recovery_on = !shapes_.empty();
  frame_stats_.error_map = map != nullptr;
  return lamps_;
}

}  // namespace ceiling_lamp_nav
