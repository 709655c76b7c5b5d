// replay_player: plays a scenario bag into the running stack in lock-step with its outputs and
// exits once the last image's outputs were published (the required node of replay.launch).
// Exit status: 0 done, 1 unreadable bag or missing topics, 2 the stack never connected, 3 the stack
// gave no output for ~max_consecutive_missing images in a row.
// Parameters (private, see config/replay.yaml): bag, rate, publish_ground_truth, input_topics,
// image_topic, required_topics, wait_for_subscribers, sync_topics, drop_topics, wait_for_node, wait_timeout,
// sync_timeout, max_consecutive_missing,
// settle_time, linger_time, clock_period, odom_frame.
#include "ceiling_lamp_nav/bag/bag_replayer.h"

#include <ros/ros.h>

#include <iostream>
#include <sstream>
#include <stdexcept>

namespace
{
// A parameter that is set but has the wrong type is an error, not a silent default.
template <typename T>
void param(const ros::NodeHandle& pnh, const std::string& name, T& value)
{
  if (pnh.hasParam(name) && !pnh.getParam(name, value))
    throw std::invalid_argument("parameter " + pnh.resolveName(name) + " has the wrong type");
}

// Topic lists: a YAML list, or one string of names separated by spaces or commas (command line).
void param(const ros::NodeHandle& pnh, const std::string& name, std::vector<std::string>& value)
{
  if (!pnh.hasParam(name))
    return;
  if (pnh.getParam(name, value))
    return;
  std::string text;
  if (!pnh.getParam(name, text))
    throw std::invalid_argument("parameter " + pnh.resolveName(name) + " must be a list of topic names");
  for (char& c : text)
    if (c == ',' || c == '[' || c == ']')
      c = ' ';
  std::istringstream in(text);
  value.clear();
  for (std::string t; in >> t;)
    value.push_back(t);
}
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "replay_player");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  ceiling_lamp_nav::BagReplayOptions opt;
  try
  {
    param(pnh, "bag", opt.bag_path);
    param(pnh, "rate", opt.rate);
    param(pnh, "publish_ground_truth", opt.publish_ground_truth);
    param(pnh, "input_topics", opt.input_topics);
    param(pnh, "image_topic", opt.image_topic);
    param(pnh, "required_topics", opt.required_topics);
    param(pnh, "wait_for_subscribers", opt.wait_for_subscribers);
    param(pnh, "sync_topics", opt.sync_topics);
    param(pnh, "drop_topics", opt.drop_topics);
    param(pnh, "wait_for_node", opt.wait_for_node);
    param(pnh, "wait_timeout", opt.wait_timeout);
    param(pnh, "sync_timeout", opt.sync_timeout);
    param(pnh, "max_consecutive_missing", opt.max_consecutive_missing);
    param(pnh, "settle_time", opt.settle_time);
    param(pnh, "linger_time", opt.linger_time);
    param(pnh, "clock_period", opt.clock_period);
    param(pnh, "odom_frame", opt.odom_frame);
  }
  catch (const std::invalid_argument& e)
  {
    ROS_FATAL("replay_player: %s", e.what());
    return 1;
  }
  if (!(opt.wait_timeout > 0.0) || !(opt.sync_timeout > 0.0) || opt.settle_time < 0.0 || opt.linger_time < 0.0 ||
      !(opt.clock_period > 0.0))
  {
    ROS_FATAL("replay_player: ~wait_timeout, ~sync_timeout and ~clock_period must be > 0, ~settle_time and "
              "~linger_time >= 0");
    return 1;
  }
  try
  {
    ceiling_lamp_nav::BagReplayer replayer(nh, opt);
    replayer.open();
    const ceiling_lamp_nav::BagReplayResult r = replayer.play();
    if (!ros::ok())
    {
      ROS_WARN("replay_player: interrupted after %zu of %zu images", r.images, replayer.imageCount());
      return 130;
    }
    std::size_t missing = 0;
    std::string per_topic;
    for (const auto& kv : r.outputs_seen)
    {
      const std::size_t miss = r.outputs_missing.count(kv.first) ? r.outputs_missing.at(kv.first) : 0;
      missing += miss;
      per_topic += " " + kv.first + " " + std::to_string(kv.second) + "/" + std::to_string(r.images);
    }
    ROS_INFO("replay_player: done: %zu images, %zu messages, %.2f s of bag time in %.2f s wall, %zu map->odom "
             "transforms dropped; %zu images dropped by the stack (announced); outputs:%s",
             r.images, r.messages, r.sim_duration, r.wall_duration, r.tf_dropped, r.frames_dropped, per_topic.c_str());
    for (const auto& t : r.sync_topics_skipped)
      ROS_WARN("replay_player: nobody published %s; it was not waited for", t.c_str());
    if (missing > 0)
      ROS_WARN("replay_player: %zu outputs did not come within ~sync_timeout (frames the stack dropped?)", missing);
    return 0;
  }
  catch (const ceiling_lamp_nav::BagReplayError& e)
  {
    ROS_FATAL("replay_player: %s", e.what());
    std::cerr << "replay_player: " << e.what() << std::endl;
    return e.exitCode();
  }
}
