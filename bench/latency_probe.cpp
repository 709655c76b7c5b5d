// LatencyProbe: a camera stand-in inside the nodelet manager that measures the stack's
// image-to-pose latency and the manager's CPU (the latency benchmark, test/bench/latency.test).
//
// It renders a scenario into a bag (~bag; with ~reuse_bag an existing one is kept), loads the camera images,
// camera_info, odom and /tf_static into memory, then plays them on the bag's own clock with the
// stamps moved to the wall clock: odom and images at the rate the scenario's camera mode gives, each
// image a fresh message published once (the copy a capture driver makes out of its mmap buffer).
// For every image published after ~warmup seconds it records the wall time of publication and,
// when localization/pose with that stamp arrives, the latency. After ~duration seconds of
// measurement it prints and publishes (latched, latency_probe/result) one line:
//   latency 352x288: p50 A ms, p99 B ms, max C ms over N images (M without a pose); CPU D % of one core
// where CPU is the manager process's user + system time over the measurement window (getrusage),
// and appends it to ~output when given.
#include "ceiling_lamp_nav/bag/scenario_recorder.h"
#include "ceiling_lamp_nav/sim/scenario.h"

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <image_transport/image_transport.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace ceiling_lamp_nav
{
namespace
{

using Clock = std::chrono::steady_clock;

//! One message of the recording, in the order it is played.
struct Sample
{
  double bag_time = 0.0;  //!< (s) when the recorder published it
  sensor_msgs::ImageConstPtr image;
  sensor_msgs::CameraInfoConstPtr info;
  nav_msgs::OdometryConstPtr odom;
};

double cpuSeconds()
{
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double percentile(std::vector<double> v, double p)
{
  if (v.empty())
    return NAN;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * static_cast<double>(v.size())) - 1));
  return v[i];
}

}  // namespace

class LatencyProbeNodelet : public nodelet::Nodelet
{
public:
  ~LatencyProbeNodelet() override
  {
    stop_ = true;
    if (worker_.joinable())
      worker_.join();
  }

private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    scenario_ = pnh.param<std::string>("scenario", "");
    mode_ = pnh.param<std::string>("mode", "");
    bag_ = pnh.param<std::string>("bag", "");
    output_ = pnh.param<std::string>("output", "");
    warmup_ = pnh.param("warmup", 2.0);
    duration_ = pnh.param("duration", 20.0);
    reuse_bag_ = pnh.param("reuse_bag", false);
    it_ = std::make_unique<image_transport::ImageTransport>(nh);
    camera_pub_ = it_->advertiseCamera("camera/image_raw", 5);
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 50);
    result_pub_ = pnh.advertise<std_msgs::String>("result", 1, true);
    pose_sub_ = nh.subscribe("localization/pose", 50, &LatencyProbeNodelet::poseCb, this);
    worker_ = std::thread([this] { run(); });
  }

  void run()
  {
    try
    {
      prepareBag();
      loadBag();
      waitForStack();
      play();
      report();
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL_STREAM("latency probe: " << e.what());
      std_msgs::String m;
      m.data = std::string("latency probe failed: ") + e.what();
      result_pub_.publish(m);
    }
  }

  //! Renders the scenario (in the requested camera mode) into the bag unless it is there already.
  void prepareBag()
  {
    if (bag_.empty())
      throw std::runtime_error("parameter ~bag is empty; give a path for the rendered recording");
    if (reuse_bag_ && std::ifstream(bag_).good())
      return;
    if (scenario_.empty())
      throw std::runtime_error("no bag at '" + bag_ + "' and parameter ~scenario is empty");
    Scenario sc = loadScenario(scenario_);
    if (!mode_.empty())
      sc.camera.initial_mode = mode_;
    RecordOptions options;
    options.duration = warmup_ + duration_ + 1.5;  // the wait for the stack, the tail
    const RecordResult r = recordScenario(sc, bag_, options);
    NODELET_INFO_STREAM("latency probe: rendered " << r.frames << " frames of " << scenario_ << " (mode "
                                                   << sc.camera.initial_mode << ") into " << bag_ << " in "
                                                   << r.wall_seconds << " s");
  }

  void loadBag()
  {
    rosbag::Bag bag(bag_, rosbag::bagmode::Read);
    rosbag::View view(bag);
    std::map<ros::Time, sensor_msgs::CameraInfoConstPtr> infos;
    for (const rosbag::MessageInstance& m : view)
    {
      const std::string& topic = m.getTopic();
      if (topic == "/tf_static")
      {
        // (held here: a range-for over a member of the temporary would read freed memory)
        const tf2_msgs::TFMessageConstPtr tf = m.instantiate<tf2_msgs::TFMessage>();
        if (tf)
          static_tf_.insert(static_tf_.end(), tf->transforms.begin(), tf->transforms.end());
      }
      else if (topic == "/camera/camera_info")
      {
        const sensor_msgs::CameraInfoConstPtr info = m.instantiate<sensor_msgs::CameraInfo>();
        infos[info->header.stamp] = info;
      }
      else if (topic == "/camera/image_raw")
        samples_.push_back({ m.getTime().toSec(), m.instantiate<sensor_msgs::Image>(), nullptr, nullptr });
      else if (topic == "/odom")
        samples_.push_back({ m.getTime().toSec(), nullptr, nullptr, m.instantiate<nav_msgs::Odometry>() });
    }
    for (Sample& s : samples_)
      if (s.image)
      {
        const auto it = infos.find(s.image->header.stamp);
        if (it == infos.end())
          throw std::runtime_error(bag_ + ": image at " + std::to_string(s.image->header.stamp.toSec()) +
                                   " has no camera_info with its stamp");
        s.info = it->second;
      }
    std::stable_sort(samples_.begin(), samples_.end(), [](const Sample& a, const Sample& b) { return a.bag_time < b.bag_time; });
    if (samples_.empty() || static_tf_.empty())
      throw std::runtime_error(bag_ + ": no images/odom or no /tf_static (not a recorded scenario?)");
  }

  //! Waits until the vision nodelet listens to the camera and localization publishes its pose.
  void waitForStack()
  {
    tf_static_.sendTransform(static_tf_);
    while (!stop_ && ros::ok() && (camera_pub_.getNumSubscribers() == 0 || pose_sub_.getNumPublishers() == 0))
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }

  void play()
  {
    const double bag0 = samples_.front().bag_time;
    const ros::Time wall0 = ros::Time::now();
    const Clock::time_point start = Clock::now();
    const ros::Duration shift = wall0 - ros::Time(bag0);
    for (const Sample& s : samples_)
    {
      const double t = s.bag_time - bag0;
      if (stop_ || !ros::ok() || t > warmup_ + duration_)
        break;
      std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t)));
      if (s.odom)
        publishOdom(*s.odom, shift);
      else
        publishImage(s, shift, t >= warmup_);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last poses
    std::lock_guard<std::mutex> lock(mutex_);
    measuring_ = false;
    cpu_ = cpuSeconds() - cpu0_;
    wall_ = std::chrono::duration<double>(Clock::now() - measure_start_).count();
  }

  void publishOdom(const nav_msgs::Odometry& in, const ros::Duration& shift)
  {
    auto m = boost::make_shared<nav_msgs::Odometry>(in);
    m->header.stamp += shift;
    odom_pub_.publish(m);
  }

  void publishImage(const Sample& s, const ros::Duration& shift, bool measured)
  {
    auto img = boost::make_shared<sensor_msgs::Image>(*s.image);
    auto info = boost::make_shared<sensor_msgs::CameraInfo>(*s.info);
    img->header.stamp += shift;
    info->header = img->header;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (measured && !measuring_ && published_.empty())
      {
        measuring_ = true;
        cpu0_ = cpuSeconds();
        measure_start_ = Clock::now();
        size_ = std::to_string(img->width) + "x" + std::to_string(img->height);
      }
      if (measuring_)
        published_[img->header.stamp] = Published{ Clock::now(), false };
    }
    camera_pub_.publish(img, info);
  }

  void poseCb(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg)
  {
    const Clock::time_point now = Clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = published_.find(msg->header.stamp);
    if (it == published_.end() || it->second.answered)
      return;
    it->second.answered = true;
    latency_ms_.push_back(1e3 * std::chrono::duration<double>(now - it->second.at).count());
  }

  void report()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (published_.empty())
      throw std::runtime_error("no image was published inside the measurement window (recording shorter than ~warmup?)");
    char line[256];
    std::snprintf(line, sizeof line,
                  "latency %s: p50 %.2f ms, p99 %.2f ms, max %.2f ms over %zu images (%zu without a pose); CPU %.1f %% of one core",
                  size_.c_str(), percentile(latency_ms_, 0.5), percentile(latency_ms_, 0.99),
                  percentile(latency_ms_, 1.0), published_.size(), published_.size() - latency_ms_.size(),
                  100.0 * cpu_ / std::max(wall_, 1e-9));
    NODELET_INFO_STREAM(line);
    if (!output_.empty())
      std::ofstream(output_, std::ios::app) << line << "\n";
    std_msgs::String m;
    m.data = line;
    result_pub_.publish(m);
  }

  std::string scenario_, mode_, bag_, output_;
  double warmup_ = 2.0, duration_ = 20.0;
  bool reuse_bag_ = false;
  std::unique_ptr<image_transport::ImageTransport> it_;
  image_transport::CameraPublisher camera_pub_;
  ros::Publisher odom_pub_, result_pub_;
  ros::Subscriber pose_sub_;
  tf2_ros::StaticTransformBroadcaster tf_static_;
  std::vector<geometry_msgs::TransformStamped> static_tf_;
  std::vector<Sample> samples_;

  std::mutex mutex_;
  bool measuring_ = false;
  struct Published
  {
    Clock::time_point at;  //!< when the image went out
    bool answered = false;  //!< its pose arrived
  };
  std::map<ros::Time, Published> published_;
  std::vector<double> latency_ms_;
  std::string size_;
  double cpu0_ = 0.0, cpu_ = 0.0, wall_ = 0.0;
  Clock::time_point measure_start_;

  std::atomic<bool> stop_{ false };
  std::thread worker_;
};

}  // namespace ceiling_lamp_nav

PLUGINLIB_EXPORT_CLASS(ceiling_lamp_nav::LatencyProbeNodelet, nodelet::Nodelet)
