// In-process scenario run (see offline_run.h for what of the ROS path it stands in for).
#include "ceiling_lamp_nav/eval/offline_run.h"

#include "ceiling_lamp_nav/localization/localization_front_end.h"
#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/sim/simulator.h"
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"

#include <chrono>
#include <cmath>
#include <deque>
#include <iomanip>
#include <limits>
#include <memory>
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

StampedPose2d toStamped(double t, const Pose2d& p)
{
  StampedPose2d s;
  s.t = t;
  s.x = p.x;
  s.y = p.y;
  s.yaw = p.yaw;
  return s;
}

Scenario scenarioOf(const OfflineRunOptions& options)
{
  if (!options.scenario)
    throw std::invalid_argument("runOffline: no scenario given (OfflineRunOptions::scenario is null)");
  Scenario sc = *options.scenario;
  if (options.seed >= 0)
    sc.seed = static_cast<uint32_t>(options.seed);
  if (options.duration > 0.0)
    sc.duration = options.duration;
  return sc;
}

void checkParams(const OfflineRunOptions& options)
{
  const std::vector<ParamProblem> problems = localizationParamTable().validate(options.localization);
  if (problems.empty())
    return;
  std::ostringstream s;
  s << "runOffline: invalid localizer parameters:";
  for (const auto& p : problems)
    s << " " << p.text() << ";";
  throw std::invalid_argument(s.str());
}

LocalizationFrontEndParams frontEndParams(const OfflineRunOptions& options)
{
  LocalizationFrontEndParams p = options.localization.front_end;
  if (options.arrive_at_capture)
    p.odom_wait = 0.0;  // no waiting for the odometry at the stamp: extrapolate
  return p;
}

//! One run: the simulator's events in time order, through the same core as the nodelets.
class OfflineRun
{
public:
  explicit OfflineRun(const OfflineRunOptions& options)
    : options_(options)
    , scenario_(scenarioOf(options))
    , sim_(scenario_)
    , odom_(scenarioOdometryParams(scenario_, options.odometry))
    , queries_(scenario_.map)
    , front_end_(queries_, options.localization.filter, frontEndParams(options), scenario_.start)
  {
    sim_.setScripted(true);
    // The harness' initial pose at the start time; the front end floors its covariance.
    const double sxy = options.start_sigma_xy, syaw = options.start_sigma_yaw;
    front_end_.initialPose(rosStamp(scenario_.start_time), scenario_.start,
                           Eigen::Vector3d(sxy * sxy, sxy * sxy, syaw * syaw).asDiagonal());
    front_end_.setSink([this](const LampImage& image, const FrontEndOutput& out) { record(image, out); });

    configurePipeline(options.vision, pipeline_);
    const MapLampSizes sizes = mapLampSizes(scenario_.map);
    pipeline_.setMapLampSizes(sizes.sizes, sizes.plane_height);
  }

  OfflineRunResult run()
  {
    const auto wall0 = std::chrono::steady_clock::now();
    while (true)
    {
      const Simulator::NextEvents next = sim_.nextEvents();
      if (next.t > sim_.endTime() + 1e-9)
        break;
      sim_.advanceTo(next.t);
      if (next.encoder)
        onEncoder();
      if (next.frame)
        onFrame();
    }
    // End of the run: the last images arrive, and those newer than the odometry are forced.
    deliverBefore(std::numeric_limits<double>::infinity());
    front_end_.flush();

    OfflineRunCounts& counts = result_.counts;
    counts.sim_seconds = sim_.time() - sim_.startTime();
    counts.distance = sim_.base().distance();
    counts.path_done = sim_.pathDone();
    counts.localizer = front_end_.localizer().stats();
    counts.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return std::move(result_);
  }

private:
  //! Vision outputs on their way to localization: arrival = the frame's publication time.
  struct InFlight
  {
    double arrival;
    LampImage image;
  };

  void onEncoder()
  {
    const EncoderSample s = sim_.sampleEncoders();
    const double t = rosStamp(s.t);
    deliverBefore(t);  // images published before t reach localization before the odometry at t
    odom_.update(s.t, s.left, s.right);
    front_end_.addOdometry(t, odom_.pose(), t);
    result_.data.truth.push_back(toStamped(t, s.truth));
    ++result_.counts.encoder_samples;
  }

  void onFrame()
  {
    const CameraSim& cam = sim_.camera();
    const std::size_t step = cam.step();
    frame_.resize(step * static_cast<std::size_t>(cam.mode().height));
    const FrameInfo f = sim_.captureFrame(frame_.data(), step);
    if (f.dropped)
    {
      ++result_.counts.dropped_frames;  // lost on the camera link: no image, no truth message
      return;
    }
    const double stamp = rosStamp(f.capture_time);
    const CameraModel& model = cam.model(f.mode);
    ++result_.counts.frames;
    recordTruthLamps(f, stamp);

    const FrameView view{ f.encoding, frame_.data(), f.width, f.height, f.step };
    const std::vector<LampDetection>& lamps =
        pipeline_.process(view, model, stamp, cam.baseTCamera().translation().z());
    result_.counts.lamps_detected += lamps.size();
    ImageLamps seen;
    seen.t = stamp;
    for (const LampDetection& d : lamps)
    {
      ImageLamp l;
      l.u = d.u;
      l.v = d.v;
      seen.lamps.push_back(std::move(l));
    }
    result_.vision_lamps.push_back(std::move(seen));

    LampImage image;
    image.stamp = stamp;
    image.camera.intrinsics = model;
    image.camera.base_T_camera = cam.baseTCamera();
    image.lamps = lamps;
    in_flight_.push_back(InFlight{ options_.arrive_at_capture ? stamp : rosStamp(f.publish_time), std::move(image) });
  }

  //! ground_truth/lamps of a frame.
  void recordTruthLamps(const FrameInfo& f, double stamp)
  {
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
    result_.counts.truth_lamps += truth.lamps.size();
    result_.data.truth_lamps.push_back(std::move(truth));
  }

  //! One line per change of the published state, as scoreStates() counts them (the first
  //! estimate has no previous state).
  void logStateChange(double stamp, const LocalizationResult& r)
  {
    const std::string state = toString(r.state);
    if (result_.data.states.empty() || state == result_.data.states.back().state)
      return;
    const std::string& previous = result_.data.states.back().state;
    std::ostringstream line;
    line << std::fixed << std::setprecision(2) << "t=" << stamp - rosStamp(scenario_.start_time) << " s: " << previous
         << " -> " << state;
    if (!r.reason.empty())
      line << ": " << r.reason;
    result_.state_changes.push_back(line.str());
  }

  void deliverBefore(double t)
  {
    while (!in_flight_.empty() && in_flight_.front().arrival < t)
    {
      InFlight next = std::move(in_flight_.front());
      in_flight_.pop_front();
      front_end_.addImage(std::move(next.image), next.arrival);
    }
  }

  //! One estimate and one labelled-lamp image per image, as the collector records the topics.
  void record(const LampImage& image, const FrontEndOutput& out)
  {
    OfflineRunCounts& counts = result_.counts;
    const LocalizationResult& r = out.result;
    if (out.processed)
    {
      ++counts.processed;
      counts.forced += out.forced ? 1 : 0;
    }
    else
      ++counts.unprocessed;
    StampedPose2d e = toStamped(image.stamp, r.pose);
    e.covariance = r.covariance;
    e.has_covariance = !e.covariance.isZero(0.0);  // as bag_trajectories' fromPoseWithCovarianceStamped
    result_.data.estimate.push_back(e);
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
    result_.data.lamps.push_back(std::move(labelled));
    counts.lost_frames += r.state == LocalizationState::Lost ? 1 : 0;
    logStateChange(image.stamp, r);
    result_.data.states.push_back(StampedState{ image.stamp, toString(r.state) });
  }

  const OfflineRunOptions& options_;
  Scenario scenario_;
  Simulator sim_;
  WheelOdometry odom_;
  MapQueries queries_;
  LocalizationFrontEnd front_end_;
  LampPipeline pipeline_;
  std::deque<InFlight> in_flight_;
  std::vector<uint8_t> frame_;
  OfflineRunResult result_;
};

}  // namespace

OfflineRunResult runOffline(const OfflineRunOptions& options)
{
  checkParams(options);
  OfflineRun run(options);
  return run.run();
}

}  // namespace ceiling_lamp_nav
