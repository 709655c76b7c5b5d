// The localization nodelet's outputs other than localization/pose and lamps (which the bag
// regressions score): plays the committed bag (~bag) in lock-step through the stack that the
// .test launches and checks, against the contract (/work/shared/interface.md) and the map (~map):
//  1. tf map -> odom stamped image time + ~transform_tolerance; map -> base_link resolvable at the
//     image stamps and equal to localization/pose there;
//  2. localization/status, one per image, mostly OK, last_lamp a map lamp once lamps matched;
//  3. localization/graph_position on map nodes and edges;
//  4. localization/markers latched (a late subscriber gets it): one lamp per map lamp, nodes, edges;
//  5. /diagnostics: a "localization" status, not ERROR;
//  6. initialpose re-initialises: after the bag, a pose 1 m aside, then one more odometry (robot
//     standing) and one more (empty) vision/lamps frame: the next localization/pose is that pose.
// All waits are bounded (wall clock); nothing is timed for pass/fail.
#include "ceiling_lamp_nav/GraphPosition.h"
#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/LocalizationStatus.h"
#include "ceiling_lamp_nav/map/topological_map.h"
#include "ceiling_lamp_nav/bag/bag_replayer.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Empty.h>
#include <tf2/utils.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <boost/make_shared.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace
{
using namespace ceiling_lamp_nav;

double wrap(double a)
{
  return std::atan2(std::sin(a), std::cos(a));
}

//! Waits (wall clock, bounded) until `done` holds; true when it did.
bool waitFor(const std::function<bool()>& done, double timeout)
{
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < until)
  {
    if (done())
      return true;
    ros::WallDuration(0.02).sleep();
  }
  return done();
}

//! Everything the stack publishes, collected live.
struct Collected
{
  std::mutex m;
  std::vector<sensor_msgs::Image::ConstPtr> images;  // only the header is used
  std::vector<LampArray::ConstPtr> lamps;
  std::vector<geometry_msgs::PoseWithCovarianceStamped::ConstPtr> poses;
  std::vector<LocalizationStatus::ConstPtr> statuses;
  std::vector<GraphPosition::ConstPtr> graph;
  std::vector<geometry_msgs::TransformStamped> map_odom;
  std::vector<diagnostic_msgs::DiagnosticStatus> diagnostics;  // names containing "localization"
  std::vector<nav_msgs::Odometry::ConstPtr> odom;
  std::vector<std::string> log_lines;  // /rosout from the localization nodelet
};

//! One replay of the bag through the stack, then each part of the contract checked on what came.
class ContractCheck
{
public:
  ContractCheck() : pnh_("~"), tf_buffer_(ros::Duration(60.0)), tf_listener_(tf_buffer_, nh_)
  {
    pnh_.getParam("bag", bag_path_);
    pnh_.getParam("map", map_path_);
    tolerance_ = pnh_.param("transform_tolerance", 0.1);
  }

  void loadMapFile()
  {
    ASSERT_FALSE(bag_path_.empty()) << "~bag is required";
    ASSERT_FALSE(map_path_.empty()) << "~map is required";
    const MapLoadResult loaded = loadMap(map_path_);
    ASSERT_TRUE(loaded.ok()) << "test map " << map_path_ << " does not load";
    map_ = *loaded.map;
    for (const MapLamp& l : map_.lamps)
      lamp_ids_.insert(l.id);
    for (const MapNode& nd : map_.nodes)
      node_ids_.insert(nd.id);
    for (const MapEdge& e : map_.edges)
    {
      edges_.insert({ e.from, e.to });
      edge_length_[{ e.from, e.to }] = e.length;
    }
  }

  //! Everything the stack publishes, collected live.
  void subscribe()
  {
    Collected& c = c_;
    std::vector<ros::Subscriber>& subs = subs_;
    ros::NodeHandle& nh = nh_;
    auto keep = [&c](auto& into) {
      return [&c, &into](const auto& msg) {
        std::lock_guard<std::mutex> lock(c.m);
        into.push_back(msg);
      };
    };
    subs.push_back(nh.subscribe<sensor_msgs::Image>("camera/image_raw", 100, keep(c.images)));
    subs.push_back(nh.subscribe<LampArray>("lamps", 100, keep(c.lamps)));
    subs.push_back(nh.subscribe<geometry_msgs::PoseWithCovarianceStamped>("localization/pose", 100, keep(c.poses)));
    subs.push_back(nh.subscribe<LocalizationStatus>("localization/status", 100, keep(c.statuses)));
    subs.push_back(nh.subscribe<GraphPosition>("localization/graph_position", 100, keep(c.graph)));
    subs.push_back(nh.subscribe<nav_msgs::Odometry>("odom", 1000, keep(c.odom)));
    subs.push_back(nh.subscribe<tf2_msgs::TFMessage>("/tf", 1000, [&c](const tf2_msgs::TFMessage::ConstPtr& msg) {
      std::lock_guard<std::mutex> lock(c.m);
      for (const auto& t : msg->transforms)
        if (t.header.frame_id == "map" && t.child_frame_id == "odom")
          c.map_odom.push_back(t);
    }));
    subs.push_back(nh.subscribe<diagnostic_msgs::DiagnosticArray>(
        "/diagnostics", 100, [&c](const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
          std::lock_guard<std::mutex> lock(c.m);
          for (const auto& s : msg->status)
            if (s.name.find("localization") != std::string::npos)
              c.diagnostics.push_back(s);
        }));
    subs.push_back(nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [&c](const rosgraph_msgs::Log::ConstPtr& msg) {
      std::lock_guard<std::mutex> lock(c.m);
      c.log_lines.push_back(msg->msg);
    }));
    initial_pub_ = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("initialpose", 1);
  }

  //! Plays the bag in lock-step and indexes what came.
  void replay()
  {
    Collected& c = c_;
    std::vector<ros::Subscriber>& subs = subs_;
    ros::NodeHandle& nh = nh_;
    const std::string& bag_path = bag_path_;
    // The outputs' connections are up before the first image (so none of its outputs is missed).
    ASSERT_TRUE(waitFor(
        [&] {
          for (std::size_t i = 1; i <= 4; ++i)
            if (subs[i].getNumPublishers() == 0)
              return false;
          return true;
        },
        60.0))
        << "lamps, localization/pose, localization/status or localization/graph_position has no publisher";

    // --- replay the bag in lock-step --------------------------------------------------------------
    BagReplayOptions options;
    options.bag_path = bag_path;
    options.rate = 0.0;
    options.required_topics = { "camera/image_raw", "camera/camera_info", "odom" };
    options.wait_for_subscribers = { "camera/image_raw", "camera/camera_info", "odom" };
    options.sync_topics = { "vision/lamps", "lamps", "localization/pose", "localization/graph_position",
                            "localization/status" };
    options.sync_timeout = 10.0;
    options.wait_timeout = 60.0;
    options.linger_time = 0.0;
    BagReplayResult played;
    std::string replay_error;
    ASSERT_TRUE(replayBag(nh, options, &played, &replay_error)) << "replay of " << bag_path << " failed: " << replay_error;
    ASSERT_TRUE(ros::ok()) << "interrupted";
    ASSERT_GT(played.images, 10u) << "the bag " << bag_path << " has too few images for this test";
    EXPECT_TRUE(played.sync_topics_skipped.empty()) << "some localization output has no publisher";
    for (const auto& kv : played.outputs_missing)
      EXPECT_EQ(kv.second, 0u) << kv.first << ": " << kv.second << " of " << played.images << " images got no output";
    n_ = played.images;
    const std::size_t n = n_;
    EXPECT_TRUE(waitFor(
        [&] {
          std::lock_guard<std::mutex> lock(c.m);
          return c.images.size() >= n && c.poses.size() >= n && c.statuses.size() >= n && c.graph.size() >= n &&
                 c.lamps.size() >= n;
        },
        10.0))
        << "not every image's outputs reached the test";

    std::lock_guard<std::mutex> lock(c.m);
    ASSERT_EQ(c.images.size(), n);
    image_stamps_.clear();
    for (const auto& im : c.images)
      image_stamps_.push_back(im->header.stamp);
    image_set_ = std::set<ros::Time>(image_stamps_.begin(), image_stamps_.end());
    for (const auto& p : c.poses)
    {
      EXPECT_EQ(p->header.frame_id, "map");
      pose_at_[p->header.stamp] = p;
    }

  }

  void checkMapToOdom()
  {
    std::lock_guard<std::mutex> guard(c_.m);
    Collected& c = c_;
    const std::size_t n = n_;
    const double tolerance = tolerance_;
    const auto& image_set = image_set_;
    const auto& image_stamps = image_stamps_;
    const auto& pose_at = pose_at_;
    tf2_ros::Buffer& tf_buffer = tf_buffer_;
    // --- 1. tf map -> odom ------------------------------------------------------------------------
    ASSERT_FALSE(c.map_odom.empty()) << "no map -> odom transform on /tf";
    EXPECT_GE(c.map_odom.size(), n - 1) << "map -> odom should come with (nearly) every image";
    EXPECT_LE(c.map_odom.size(), n) << "more map -> odom transforms than images";
    for (const auto& t : c.map_odom)
    {
      const ros::Time image_time = t.header.stamp - ros::Duration(tolerance);
      EXPECT_TRUE(image_set.count(image_time))
          << "map -> odom stamped " << t.header.stamp << " is not an image stamp + " << tolerance << " s";
      EXPECT_TRUE(std::isfinite(t.transform.translation.x) && std::isfinite(t.transform.translation.y));
      EXPECT_NEAR(t.transform.translation.z, 0.0, 1e-9);
    }
    // map -> base_link resolves at the image stamps (from the second image: before the first
    // map -> odom there is nothing to interpolate from).
    std::size_t looked_up = 0;
    for (std::size_t k = 1; k < n; ++k)
    {
      try
      {
        tf_buffer.lookupTransform("map", "base_link", image_stamps[k]);
        ++looked_up;
      }
      catch (const tf2::TransformException& e)
      {
        ADD_FAILURE() << "lookupTransform(map, base_link) at image " << k << " stamp " << image_stamps[k] << ": "
                      << e.what();
      }
    }
    // Each image's map -> odom composed with odom -> base_link at the image stamp is that image's
    // localization/pose. (A lookup of map -> base_link at the stamp itself interpolates between the
    // corrections of two images, stamped stamp + tolerance, so it only approximates the pose.)
    for (const auto& m : c.map_odom)
    {
      const ros::Time image_time = m.header.stamp - ros::Duration(tolerance);
      auto it = pose_at.find(image_time);
      ASSERT_NE(it, pose_at.end()) << "no localization/pose for the image stamped " << image_time;
      geometry_msgs::TransformStamped ob;
      try
      {
        ob = tf_buffer.lookupTransform("odom", "base_link", image_time);
      }
      catch (const tf2::TransformException& e)
      {
        ADD_FAILURE() << "lookupTransform(odom, base_link) at " << image_time << ": " << e.what();
        continue;
      }
      const double myaw = tf2::getYaw(m.transform.rotation), oyaw = tf2::getYaw(ob.transform.rotation);
      const double cm = std::cos(myaw), sm = std::sin(myaw);
      const double x = m.transform.translation.x + cm * ob.transform.translation.x - sm * ob.transform.translation.y;
      const double y = m.transform.translation.y + sm * ob.transform.translation.x + cm * ob.transform.translation.y;
      const auto& p = it->second->pose.pose;
      EXPECT_NEAR(x, p.position.x, 1e-3) << "image stamped " << image_time;
      EXPECT_NEAR(y, p.position.y, 1e-3) << "image stamped " << image_time;
      EXPECT_NEAR(wrap(myaw + oyaw - tf2::getYaw(p.orientation)), 0.0, 1e-3) << "image stamped " << image_time;
    }
    EXPECT_EQ(looked_up, n - 1);

  }

  void checkStatus()
  {
    std::lock_guard<std::mutex> guard(c_.m);
    Collected& c = c_;
    const std::size_t n = n_;
    const auto& image_set = image_set_;
    const auto& lamp_ids = lamp_ids_;
    // --- 2. localization/status -------------------------------------------------------------------
    EXPECT_EQ(c.statuses.size(), n) << "one localization/status per image";
    ros::Time first_match;
    // A lamp that can correct the pose: partial lamps that were not completed are labelled only
    // (LocalizationStatus.last_lamp is the last lamp used for a correction).
    for (const auto& l : c.lamps)
      for (const auto& lamp : l->lamps)
        if (!lamp.id.empty() && (!lamp.partial || lamp.recovered) && first_match.isZero())
          first_match = l->header.stamp;
    ASSERT_FALSE(first_match.isZero()) << "no lamp was identified in the whole bag";
    std::size_t ok = 0;
    for (const auto& s : c.statuses)
    {
      EXPECT_TRUE(image_set.count(s->header.stamp)) << "status stamped " << s->header.stamp << " is no image stamp";
      EXPECT_LE(s->state, LocalizationStatus::LOST) << "state " << int(s->state) << " is not OK/DEGRADED/LOST";
      if (s->state == LocalizationStatus::OK)
      {
        ++ok;
        EXPECT_TRUE(s->reason.empty()) << "OK at " << s->header.stamp << " with reason '" << s->reason
                                       << "' (LocalizationStatus.msg: empty when OK)";
      }
      else
      {
        std::printf("[locnode] status at %.3f: state %d, reason '%s'\n", s->header.stamp.toSec(), int(s->state),
                    s->reason.c_str());
        EXPECT_FALSE(s->reason.empty()) << "state " << int(s->state) << " at " << s->header.stamp << " without reason";
      }
      EXPECT_TRUE(std::isfinite(s->since_last_lamp));
      EXPECT_GE(s->since_last_lamp, 0.0);
      if (s->header.stamp > first_match)
      {
        EXPECT_FALSE(s->last_lamp.empty()) << "status at " << s->header.stamp << ": last_lamp empty after lamps matched";
        EXPECT_TRUE(lamp_ids.count(s->last_lamp)) << "last_lamp '" << s->last_lamp << "' is not a map lamp";
      }
    }
    std::printf("[locnode] %zu images, %zu map->odom, %zu statuses (%zu OK), first lamp identified at %.3f, "
                "last status '%s' %.3f s, %zu diagnostics\n",
                n, c.map_odom.size(), c.statuses.size(), ok, first_match.toSec(), c.statuses.back()->last_lamp.c_str(),
                c.statuses.back()->since_last_lamp, c.diagnostics.size());
    std::fflush(stdout);
    EXPECT_GE(ok, n * 8 / 10) << "localization/status OK for only " << ok << " of " << n << " images";
    EXPECT_EQ(c.statuses.back()->state, LocalizationStatus::OK) << c.statuses.back()->reason;

  }

  void checkGraphPosition()
  {
    std::lock_guard<std::mutex> guard(c_.m);
    Collected& c = c_;
    const std::size_t n = n_;
    // --- 3. localization/graph_position -----------------------------------------------------------
    EXPECT_EQ(c.graph.size(), n) << "one localization/graph_position per image";
    for (const auto& g : c.graph)
    {
      EXPECT_TRUE(g->node.empty() || node_ids_.count(g->node)) << "node '" << g->node << "' is not in the map";
      const bool known = edges_.count({ g->edge_from, g->edge_to }) > 0;
      EXPECT_TRUE(known) << "edge '" << g->edge_from << "' -> '" << g->edge_to << "' is not a map edge";
      if (known)
      {
        const double len = edge_length_[{ g->edge_from, g->edge_to }];
        EXPECT_GE(g->progress, -0.5) << g->edge_from << " -> " << g->edge_to;
        EXPECT_LE(g->progress, len + 0.5) << g->edge_from << " -> " << g->edge_to;
      }
    }
    // The bag starts at home (a node) and drives 3 m along the corridor (between nodes).
    EXPECT_EQ(c.graph.front()->node, "home");
    EXPECT_TRUE(c.graph.back()->node.empty()) << "at the end the robot is between nodes, not at " << c.graph.back()->node;
    EXPECT_GT(c.graph.back()->progress, c.graph.front()->progress + 1.0);

  }

  void checkDiagnostics()
  {
    // --- 5. /diagnostics --------------------------------------------------------------------------
    // The updater publishes once per second of sim time; a short lock-step replay on a loaded
    // machine may end before its first status reached us. Let the clock run on a little (less
    // than the 1 s step 6 leaves before its own frame) until one arrives.
    ros::Time last_stamp;
    {
      std::lock_guard<std::mutex> guard(c_.m);
      ASSERT_FALSE(c_.odom.empty()) << "no odom received";
      last_stamp = c_.odom.back()->header.stamp;
      if (!c_.poses.empty())
        last_stamp = std::max(last_stamp, c_.poses.back()->header.stamp);
    }
    ros::Publisher clock_pub = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    for (int k = 1; k <= 9; ++k)
    {
      const bool got = waitFor(
          [&] {
            std::lock_guard<std::mutex> l(c_.m);
            return !c_.diagnostics.empty();
          },
          1.0);
      if (got)
        break;
      auto clock = boost::make_shared<rosgraph_msgs::Clock>();
      clock->clock = last_stamp + ros::Duration(0.1 * k);
      clock_pub.publish(clock);
    }
    std::lock_guard<std::mutex> guard(c_.m);
    Collected& c = c_;
    ASSERT_FALSE(c.diagnostics.empty()) << "no /diagnostics status whose name mentions localization";
    const auto& d = c.diagnostics.back();
    EXPECT_TRUE(d.level == diagnostic_msgs::DiagnosticStatus::OK || d.level == diagnostic_msgs::DiagnosticStatus::WARN)
        << d.name << ": level " << int(d.level) << " " << d.message;
    bool has_state = false;
    for (const auto& kv : d.values)
      has_state = has_state || kv.key == "state";
    EXPECT_TRUE(has_state) << d.name << " has no 'state' value";

  }

  void checkMarkers()
  {
    Collected& c = c_;
    ros::NodeHandle& nh = nh_;
    const TopologicalMap& map = map_;
    std::unique_lock<std::mutex> lock(c.m, std::defer_lock);  // the collectors keep running while we wait
    // --- 4. localization/markers, latched: subscribe only now ------------------------------------
    visualization_msgs::MarkerArray::ConstPtr markers;
    std::mutex markers_mutex;
    ros::Subscriber markers_sub = nh.subscribe<visualization_msgs::MarkerArray>(
        "localization/markers", 1, [&](const visualization_msgs::MarkerArray::ConstPtr& m) {
          std::lock_guard<std::mutex> l(markers_mutex);
          markers = m;
        });
    const bool got_markers = waitFor(
        [&] {
          std::lock_guard<std::mutex> l(markers_mutex);
          return markers != nullptr;
        },
        10.0);
    lock.lock();
    ASSERT_TRUE(got_markers) << "a late subscriber got no localization/markers: not latched?";
    std::map<std::string, std::set<int>> ids_by_ns;
    std::size_t edge_points = 0;
    for (const auto& m : markers->markers)
    {
      EXPECT_EQ(m.header.frame_id, "map") << m.ns << " " << m.id;
      EXPECT_TRUE(ids_by_ns[m.ns].insert(m.id).second) << "duplicate marker " << m.ns << " " << m.id;
      if (m.ns == "lamps")
      {
        EXPECT_EQ(m.type, visualization_msgs::Marker::CUBE);
      }
      if (m.ns == "edges")
        edge_points += m.points.size();
    }
    EXPECT_EQ(ids_by_ns["lamps"].size(), map.lamps.size()) << "one lamp marker per map lamp";
    // Observed lamps are highlighted (map_markers.cpp: green); the latched array is the one of some
    // image after the first identification (all images near the end identify a lamp), so at least
    // one lamp is, and only lamps that were identified.
    std::set<std::string> identified, highlighted;
    for (const auto& l : c.lamps)
      for (const auto& lamp : l->lamps)
        if (!lamp.id.empty())
          identified.insert(lamp.id);
    for (const auto& m : markers->markers)
      if (m.ns == "lamps" && m.id >= 0 && static_cast<std::size_t>(m.id) < map.lamps.size() && m.color.g > 0.99f &&
          m.color.r < 0.2f && m.color.b < 0.2f)
        highlighted.insert(map.lamps[static_cast<std::size_t>(m.id)].id);
    std::string highlighted_list;
    for (const auto& id : highlighted)
      highlighted_list += " " + id;
    std::printf("[locnode] latched markers: %zu, highlighted:%s; diagnostics name '%s'\n", markers->markers.size(),
                highlighted_list.c_str(), c.diagnostics.empty() ? "" : c.diagnostics.back().name.c_str());
    std::fflush(stdout);
    EXPECT_FALSE(highlighted.empty()) << "no observed lamp highlighted in localization/markers";
    for (const auto& id : highlighted)
      EXPECT_TRUE(identified.count(id)) << "lamp " << id << " highlighted but never identified";
    EXPECT_EQ(ids_by_ns["nodes"].size(), map.nodes.size()) << "one node marker per map node";
    EXPECT_EQ(edge_points, 2 * map.edges.size()) << "one line per map edge";

  }

  //! One more frame at `t_new`: the robot stands (the odometry pose of `last_odom`, twice), the
  //! clock moves on, then an empty vision/lamps frame (no lamp in view).
  static void publishStandingFrame(ros::Publisher& odom_pub, ros::Publisher& lamps_pub, ros::Publisher& clock_pub,
                                   const nav_msgs::Odometry& last_odom, const ros::Time& t_new,
                                   const std::string& image_frame)
  {
    for (const ros::Time& t : { t_new, t_new + ros::Duration(0.05) })
    {
      auto o = boost::make_shared<nav_msgs::Odometry>(last_odom);
      o->header.stamp = t;
      odom_pub.publish(o);
    }
    auto clock = boost::make_shared<rosgraph_msgs::Clock>();
    clock->clock = t_new + ros::Duration(0.05);
    clock_pub.publish(clock);
    ros::WallDuration(0.3).sleep();
    auto frame = boost::make_shared<LampArray>();
    frame->header.stamp = t_new;
    frame->header.frame_id = image_frame;
    lamps_pub.publish(frame);
  }

  void checkInitialPose()
  {
    Collected& c = c_;
    ros::NodeHandle& nh = nh_;
    ros::Publisher& initial_pub = initial_pub_;
    std::unique_lock<std::mutex> lock(c.m);
    // --- 6. initialpose ---------------------------------------------------------------------------
    ASSERT_FALSE(c.odom.empty());
    const nav_msgs::Odometry last_odom = *c.odom.back();
    const auto last_pose = c.poses.back()->pose.pose;
    const double yaw0 = tf2::getYaw(last_pose.orientation);
    // 1 m to the robot's left, turned by 0.2 rad.
    const double x1 = last_pose.position.x - std::sin(yaw0), y1 = last_pose.position.y + std::cos(yaw0);
    const double yaw1 = wrap(yaw0 + 0.2);
    const double sigma_xy = 0.05, sigma_yaw = 0.03;
    const std::string image_frame = c.images.back()->header.frame_id;
    lock.unlock();
    ASSERT_TRUE(waitFor([&] { return initial_pub.getNumSubscribers() > 0; }, 10.0)) << "nobody subscribes to initialpose";
    ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("odom", 10);
    ros::Publisher lamps_pub = nh.advertise<LampArray>("vision/lamps", 10);
    ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    ASSERT_TRUE(waitFor([&] { return odom_pub.getNumSubscribers() > 0 && lamps_pub.getNumSubscribers() > 0; }, 10.0))
        << "the localization nodelet does not subscribe to odom and vision/lamps";
    {
      auto msg = boost::make_shared<geometry_msgs::PoseWithCovarianceStamped>();
      msg->header.frame_id = "map";
      msg->header.stamp = last_odom.header.stamp;
      msg->pose.pose.position.x = x1;
      msg->pose.pose.position.y = y1;
      msg->pose.pose.orientation.z = std::sin(yaw1 / 2.0);
      msg->pose.pose.orientation.w = std::cos(yaw1 / 2.0);
      msg->pose.covariance[0] = msg->pose.covariance[7] = sigma_xy * sigma_xy;
      msg->pose.covariance[35] = sigma_yaw * sigma_yaw;
      initial_pub.publish(msg);
    }
    // Its log line is the only sign that it was taken before the next frame (separate connections).
    EXPECT_TRUE(waitFor(
        [&] {
          std::lock_guard<std::mutex> l(c.m);
          for (const auto& line : c.log_lines)
            if (line.find("re-initialised") != std::string::npos)
              return true;
          return false;
        },
        10.0))
        << "the nodelet did not log the re-initialisation";
    // One more frame: the robot stands (same odometry pose), no lamp in view.
    const ros::Time t_new = last_odom.header.stamp + ros::Duration(0.2);
    publishStandingFrame(odom_pub, lamps_pub, clock_pub, last_odom, t_new, image_frame);
    geometry_msgs::PoseWithCovarianceStamped::ConstPtr after;
    const bool got_pose = waitFor(
        [&] {
          std::lock_guard<std::mutex> l(c.m);
          for (const auto& p : c.poses)
            if (p->header.stamp == t_new)
              after = p;
          return after != nullptr;
        },
        10.0);
    ASSERT_TRUE(got_pose) << "no localization/pose for the frame after initialpose";
    std::printf("[locnode] initialpose (%.3f, %.3f, %.3f) -> pose (%.3f, %.3f, %.3f) var xx %.5f yaw %.5f\n", x1, y1,
                yaw1, after->pose.pose.position.x, after->pose.pose.position.y,
                tf2::getYaw(after->pose.pose.orientation), after->pose.covariance[0], after->pose.covariance[35]);
    std::fflush(stdout);
    EXPECT_NEAR(after->pose.pose.position.x, x1, 0.01);
    EXPECT_NEAR(after->pose.pose.position.y, y1, 0.01);
    EXPECT_NEAR(wrap(tf2::getYaw(after->pose.pose.orientation) - yaw1), 0.0, 0.01);
    EXPECT_GT(std::hypot(after->pose.pose.position.x - last_pose.position.x,
                         after->pose.pose.position.y - last_pose.position.y),
              0.9);
    // Its covariance is the one given (standing still adds none), not the tight one before.
    EXPECT_GT(after->pose.covariance[0], 0.5 * sigma_xy * sigma_xy);
    EXPECT_LT(after->pose.covariance[0], 2.0 * sigma_xy * sigma_xy);
    EXPECT_GT(after->pose.covariance[35], 0.5 * sigma_yaw * sigma_yaw);
    EXPECT_LT(after->pose.covariance[35], 2.0 * sigma_yaw * sigma_yaw);
  }

  //! 7. global_localization (std_srvs/Empty): after the call the pose is forgotten: the next
  //! frame's status is LOST with the search in the reason, its lamps carry no id, and the pose's
  //! covariance spans the map (a robot standing under no lamp cannot know better).
  void checkGlobalLocalization()
  {
    std::unique_lock<std::mutex> lock(c_.m);
    ASSERT_FALSE(c_.odom.empty());
    const nav_msgs::Odometry last_odom = *c_.odom.back();
    const std::string image_frame = c_.images.back()->header.frame_id;
    lock.unlock();
    ros::ServiceClient client = nh_.serviceClient<std_srvs::Empty>("global_localization");
    ASSERT_TRUE(client.waitForExistence(ros::Duration(10.0))) << "no global_localization service";
    std_srvs::Empty call;
    ASSERT_TRUE(client.call(call)) << "global_localization failed";
    ros::Publisher odom_pub = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    ros::Publisher lamps_pub = nh_.advertise<LampArray>("vision/lamps", 10);
    ros::Publisher clock_pub = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    ASSERT_TRUE(waitFor([&] { return odom_pub.getNumSubscribers() > 0 && lamps_pub.getNumSubscribers() > 0; }, 10.0));
    const ros::Time t_new = last_odom.header.stamp + ros::Duration(1.0);
    publishStandingFrame(odom_pub, lamps_pub, clock_pub, last_odom, t_new, image_frame);
    LocalizationStatus::ConstPtr status;
    geometry_msgs::PoseWithCovarianceStamped::ConstPtr pose;
    ASSERT_TRUE(waitFor(
        [&] {
          std::lock_guard<std::mutex> l(c_.m);
          for (const auto& st : c_.statuses)
            if (st->header.stamp == t_new)
              status = st;
          for (const auto& p : c_.poses)
            if (p->header.stamp == t_new)
              pose = p;
          return status && pose;
        },
        10.0))
        << "no localization/status and pose for the frame after global_localization";
    std::printf("[locnode] after global_localization: state %d, reason '%s', var xx %.1f yy %.1f\n", status->state,
                status->reason.c_str(), pose->pose.covariance[0], pose->pose.covariance[7]);
    EXPECT_EQ(status->state, LocalizationStatus::LOST);
    EXPECT_NE(status->reason.find("global localization"), std::string::npos) << status->reason;
    EXPECT_GT(pose->pose.covariance[0] + pose->pose.covariance[7], 1.0);
  }

  ros::AsyncSpinner& spinner() { return spinner_; }

private:
  ros::NodeHandle nh_, pnh_;
  std::string bag_path_, map_path_;
  double tolerance_ = 0.1;
  TopologicalMap map_;
  std::set<std::string> lamp_ids_, node_ids_;
  std::set<std::pair<std::string, std::string>> edges_;
  std::map<std::pair<std::string, std::string>, double> edge_length_;
  Collected c_;
  std::vector<ros::Subscriber> subs_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher initial_pub_;
  ros::AsyncSpinner spinner_{ 2 };
  std::size_t n_ = 0;
  std::vector<ros::Time> image_stamps_;
  std::set<ros::Time> image_set_;
  std::map<ros::Time, geometry_msgs::PoseWithCovarianceStamped::ConstPtr> pose_at_;
};

TEST(LocalizationNodelet, OutputsFollowTheContract)
{
  ContractCheck check;
  ASSERT_NO_FATAL_FAILURE(check.loadMapFile());
  check.subscribe();
  check.spinner().start();
  ASSERT_NO_FATAL_FAILURE(check.replay());
  ASSERT_NO_FATAL_FAILURE(check.checkMapToOdom());    // 1. tf map -> odom
  ASSERT_NO_FATAL_FAILURE(check.checkStatus());       // 2. localization/status
  check.checkGraphPosition();                         // 3. localization/graph_position
  ASSERT_NO_FATAL_FAILURE(check.checkDiagnostics());  // 5. /diagnostics
  ASSERT_NO_FATAL_FAILURE(check.checkMarkers());      // 4. localization/markers, latched
  check.checkInitialPose();                           // 6. initialpose
  check.checkGlobalLocalization();                    // 7. global_localization
  check.spinner().stop();
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "localization_nodelet_test");
  return RUN_ALL_TESTS();
}
