// In-process scenario run (see offline_run.h for what of the ROS path it reproduces and how).
#include "ceiling_lamp_nav/eval/offline_run.h"

#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/sim/simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace ceiling_lamp_nav
{

namespace
{

// Stamps travel as ros::Time (integer nanoseconds) on the ROS path; the same rounding here keeps
// the image, truth and odometry stamps identical to the rostest's.
double rosStamp(double t)
{
  const double sec = std::floor(t);
  const double nsec = std::round((t - sec) * 1e9);
  return sec + nsec * 1e-9;
}

// VisionRos::loadMapShape + lampShape: lamp sizes of the map (most common first) and the camera
// distance to the most common lamp height.
class ShapeSource
{
public:
  ShapeSource(const TopologicalMap& map, const VisionOfflineConfig& config, const Eigen::Isometry3d& base_T_camera)
    : length_(config.lamp_length), width_(config.lamp_width), distance_(config.lamp_distance)
  {
    std::map<std::pair<double, double>, int> sizes;
    std::map<double, int> heights;
    for (const MapLamp& l : map.lamps)
    {
      ++sizes[{ l.length, l.width }];
      ++heights[l.z];
    }
    if (sizes.empty())
      return;  // the parameters' shape (as the nodelet without a usable map)
    const auto size = std::max_element(sizes.begin(), sizes.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    const auto height = std::max_element(heights.begin(), heights.end(),
                                         [](const auto& a, const auto& b) { return a.second < b.second; });
    length_ = size->first.first;
    width_ = size->first.second;
    for (const auto& sz : sizes)
      if (sz.first != size->first && sz.first.first > 0.0 && sz.first.second > 0.0)
        others_.push_back(sz.first);
    // tf base_link -> camera frame: the mount's height above the floor.
    distance_ = height->first - base_T_camera.translation().z();
  }

  //! The shapes for this camera, or empty (recovery off).
  std::vector<LampShape> shapes(const CameraModel& camera) const
  {
    std::vector<LampShape> out;
    if (length_ <= 0.0 || width_ <= 0.0 || !(distance_ > 0.0))
      return out;
    const double f = 0.5 * (camera.pfx + camera.pfy);
    const LampShape main{ length_ / distance_ * f, width_ / distance_ * f };
    out.push_back(main);
    const double px_per_m = main.length_px / length_;
    for (const auto& sz : others_)
      out.push_back(LampShape{ sz.first * px_per_m, sz.second * px_per_m });
    return out;
  }

private:
  double length_, width_, distance_;
  std::vector<std::pair<double, double>> others_;
};

bool sameShapes(const std::vector<LampShape>& a, const std::vector<LampShape>& b)
{
  if (a.size() != b.size())
    return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].length_px != b[i].length_px || a[i].width_px != b[i].width_px)
      return false;
  return true;
}

StampedPose2d toStamped(double t, const Pose2d& p)
{
  StampedPose2d s;
  s.t = t;
  s.x = p.x;
  s.y = p.y;
  s.yaw = p.yaw;
  return s;
}

}  // namespace

OfflineRunResult runOffline(const OfflineRunOptions& options)
{
  const auto wall0 = std::chrono::steady_clock::now();
  if (!options.scenario)
    throw std::invalid_argument("runOffline: no scenario given (OfflineRunOptions::scenario is null)");
  Scenario sc = *options.scenario;
  if (options.seed >= 0)
    sc.seed = static_cast<uint32_t>(options.seed);
  if (options.duration > 0.0)
    sc.duration = options.duration;

  const LocalizerParams& lp = options.localization.params;
  {
    const std::vector<std::string> problems = LampLocalizer::validate(lp);
    if (!problems.empty())
    {
      std::ostringstream s;
      s << "runOffline: invalid localizer parameters:";
      for (const auto& p : problems)
        s << " " << p << ";";
      throw std::invalid_argument(s.str());
    }
  }

  Simulator sim(sc);
  sim.setScripted(true);

  // Odometry exactly as the scenario recorder writes the bag's odom topic.
  WheelOdometry odom(scenarioOdometryParams(sc, options.odometry));

  const MapQueries queries(sc.map);
  LampLocalizer localizer(queries, lp);
  {
    // The harness' initialpose at the start time; the nodelet floors its covariance.
    const double sxy = std::max(options.start_sigma_xy, options.localization.initial_sigma_xy);
    const double syaw = std::max(options.start_sigma_yaw, options.localization.initial_sigma_yaw);
    const Eigen::Matrix3d P0 = Eigen::Vector3d(sxy * sxy, sxy * sxy, syaw * syaw).asDiagonal();
    localizer.initialize(rosStamp(sc.start_time), sc.start, P0);
  }

  LampDetector detector;
  detector.setParams(options.vision.detector);
  LampTracker tracker(options.vision.tracker);
  tracker.reserve(64);
  const ShapeSource shape_source(sc.map, options.vision, sim.camera().baseTCamera());
  std::vector<LampShape> current_shapes;
  bool shapes_set = false;
  int tracker_width = -1, tracker_height = -1;
  double last_image_stamp = -1e300;

  OfflineRunResult result;
  OfflineRunCounts& counts = result.counts;
  RunData& data = result.data;
  std::vector<uint8_t> frame, luma;
  std::vector<LampDetection> lamps;
  std::vector<TrackEvent> events;
  // Vision outputs on their way to localization (arrival = the frame's publication time, when the
  // bag plays it), and the images localization holds until the odometry covers them.
  struct InFlight
  {
    double arrival;
    LampImage image;
  };
  std::deque<InFlight> in_flight;
  std::deque<LampImage> pending;

  auto process = [&](const LampImage& image, bool force) {
    LocalizationResult r;
    if (!localizer.processImage(image, &r, force))
    {
      // As LocalizationRos::processOne: one answer per image, the current estimate, no ids.
      r.stamp = image.stamp;
      r.pose = localizer.pose();
      r.covariance = localizer.covariance();
      r.state = localizer.state();
      r.labels.assign(image.lamps.size(), LampLabel{});
      ++counts.unprocessed;
    }
    else
    {
      ++counts.processed;
      counts.forced += force ? 1 : 0;
    }
    StampedPose2d e = toStamped(image.stamp, r.pose);
    e.covariance = r.covariance;
    e.has_covariance = !e.covariance.isZero(0.0);  // as bag_trajectories' fromPoseWithCovarianceStamped
    data.estimate.push_back(e);
    ImageLamps labelled;
    labelled.t = image.stamp;
    for (std::size_t i = 0; i < image.lamps.size(); ++i)
    {
      ImageLamp l;
      l.id = i < r.labels.size() ? r.labels[i].id : std::string();
      l.u = image.lamps[i].u;
      l.v = image.lamps[i].v;
      counts.lamps_labelled += l.id.empty() ? 0 : 1;
      labelled.lamps.push_back(std::move(l));
    }
    data.lamps.push_back(std::move(labelled));
    counts.lost_frames += r.state == LocalizationState::Lost ? 1 : 0;
  };

  // LocalizationRos::processPending: the oldest image waits for odometry covering its stamp
  // unless a later one is already waiting (the stream moved on).
  auto drain = [&]() {
    while (!pending.empty() && (localizer.canProcess(pending.front().stamp) || pending.size() > 1))
    {
      process(pending.front(), !localizer.canProcess(pending.front().stamp));
      pending.pop_front();
    }
  };
  // Images published before time t reach localization (lampsCb) before the odometry at t.
  auto deliverBefore = [&](double t) {
    while (!in_flight.empty() && in_flight.front().arrival < t)
    {
      pending.push_back(std::move(in_flight.front().image));
      in_flight.pop_front();
      drain();
    }
  };

  while (true)
  {
    const Simulator::NextEvents next = sim.nextEvents();
    if (next.t > sim.endTime() + 1e-9)
      break;
    sim.advanceTo(next.t);
    if (next.encoder)
    {
      const EncoderSample s = sim.sampleEncoders();
      const double t = rosStamp(s.t);
      deliverBefore(t);
      odom.update(s.t, s.left, s.right);
      localizer.addOdometry(t, odom.pose());  // LocalizationRos::odomCb, then processPending
      drain();
      data.truth.push_back(toStamped(t, s.truth));
      ++counts.encoder_samples;
    }
    if (next.frame)
    {
      const CameraSim& cam = sim.camera();
      const int height = cam.mode().height;
      const std::size_t step = cam.step();
      frame.resize(step * static_cast<std::size_t>(height));
      const FrameInfo f = sim.captureFrame(frame.data(), step);
      const double stamp = rosStamp(f.capture_time);
      const CameraModel& model = cam.model(f.mode);
      ++counts.frames;

      // Truth lamps (ground_truth/lamps).
      ImageLamps truth;
      truth.t = stamp;
      for (const LampInFrame& l : f.lamps)
      {
        ImageLamp tl;
        tl.id = l.id;
        tl.u = l.truth.u;
        tl.v = l.truth.v;
        truth.lamps.push_back(std::move(tl));
      }
      counts.truth_lamps += truth.lamps.size();
      data.truth_lamps.push_back(std::move(truth));

      // Vision (VisionRos::imageCb).
      detector.setCamera(model);
      const std::vector<LampShape> shapes = shape_source.shapes(model);
      if (!shapes_set || !sameShapes(shapes, current_shapes))
      {
        detector.setLampShapes(shapes);
        current_shapes = shapes;
        shapes_set = true;
      }
      GrayView view;
      if (f.encoding == PixelFormat::Mono8 && f.step == static_cast<std::size_t>(f.width))
      {
        view.data = frame.data();
        view.step = f.step;
      }
      else
      {
        luma.assign(static_cast<std::size_t>(f.width) * f.height, 0);
        extractLuminance(f.encoding, frame.data(), f.width, f.height, f.step, luma.data(),
                         static_cast<std::size_t>(f.width));
        view.data = luma.data();
        view.step = static_cast<std::size_t>(f.width);
      }
      view.width = f.width;
      view.height = f.height;
      detector.detect(view, lamps);
      if (model.width != tracker_width || model.height != tracker_height || stamp < last_image_stamp)
      {
        tracker.reset();
        tracker.setImageSize(model.width, model.height);
        tracker_width = model.width;
        tracker_height = model.height;
      }
      last_image_stamp = stamp;
      tracker.update(lamps, stamp, &events);
      counts.lamps_detected += lamps.size();
      ImageLamps seen;
      seen.t = stamp;
      for (const LampDetection& d : lamps)
      {
        ImageLamp l;
        l.u = d.u;
        l.v = d.v;
        seen.lamps.push_back(std::move(l));
      }
      result.vision_lamps.push_back(std::move(seen));

      // Localization input (LocalizationRos::lampsCb + cameraFor).
      LampImage image;
      image.stamp = stamp;
      image.camera.intrinsics = model;
      image.camera.base_T_camera = cam.baseTCamera();
      image.lamps = lamps;
      in_flight.push_back(InFlight{ options.arrive_at_capture ? stamp : rosStamp(f.publish_time), std::move(image) });
    }
  }
  // End of the run: the last images arrive, and those newer than the odometry are forced (the
  // nodelet's odom_wait).
  deliverBefore(std::numeric_limits<double>::infinity());
  while (!pending.empty())
  {
    process(pending.front(), !localizer.canProcess(pending.front().stamp));
    pending.pop_front();
  }

  counts.sim_seconds = sim.time() - sim.startTime();
  counts.distance = sim.base().distance();
  counts.path_done = sim.pathDone();
  counts.localizer = localizer.stats();
  counts.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace ceiling_lamp_nav
