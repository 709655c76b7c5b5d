#include "ceiling_lamp_nav/bag/bag_replayer.h"
#include "ceiling_lamp_nav/bag/bag_file_check.h"

#include <ros/master.h>
#include <ros/network.h>
#include <xmlrpcpp/XmlRpcClient.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Header.h>
#include <tf2_msgs/TFMessage.h>

#include <boost/bind/bind.hpp>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

namespace ceiling_lamp_nav
{
namespace
{
bool contains(const std::vector<std::string>& list, const std::string& item)
{
  return std::find(list.begin(), list.end(), item) != list.end();
}

std::string joined(const std::vector<std::string>& list)
{
  std::string out;
  for (const auto& s : list)
    out += (out.empty() ? "" : ", ") + s;
  return out.empty() ? "(none)" : out;
}

std::string stripSlash(const std::string& frame)
{
  return (!frame.empty() && frame[0] == '/') ? frame.substr(1) : frame;
}

//! The first field of the message definition is a std_msgs/Header (comments, blank lines and
//! constants such as `uint8 OK=0`, which are no fields, skipped).
bool startsWithHeader(const std::string& definition)
{
  std::istringstream in(definition);
  std::string line;
  while (std::getline(in, line))
  {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#')
      continue;
    if (line.substr(0, line.find('#')).find('=') != std::string::npos)
      continue;
    return line.compare(first, 7, "Header ") == 0 || line.compare(first, 16, "std_msgs/Header ") == 0;
  }
  return false;
}
}  // namespace

std::string normalizeTopic(const std::string& topic)
{
  return stripSlash(topic);
}

BagReplayer::BagReplayer(const ros::NodeHandle& nh, BagReplayOptions options)
  : nh_(nh), opt_(std::move(options))
{
  for (auto* list : {&opt_.input_topics, &opt_.required_topics, &opt_.wait_for_subscribers, &opt_.sync_topics,
                     &opt_.drop_topics})
    for (auto& t : *list)
      t = normalizeTopic(t);
  opt_.image_topic = normalizeTopic(opt_.image_topic);
  opt_.odom_frame = stripSlash(opt_.odom_frame);
}

BagReplayer::~BagReplayer()
{
  if (sync_spinner_)
    sync_spinner_->stop();
  for (auto& s : sync_subs_)
    s.shutdown();
  for (auto& s : drop_subs_)
    s.shutdown();
  if (opened_)
    bag_.close();
}

void BagReplayer::open()
{
  const std::string& path = opt_.bag_path;
  if (path.empty())
    throw BagReplayError("no bag given (parameter ~bag / launch argument bag:=ABS_PATH)", 1);
  if (!std::ifstream(path).good())
    throw BagReplayError("cannot read bag '" + path + "': no such file or not readable", 1);
  // rosbag trusts the file's lengths and offsets; a damaged bag is refused before it reads one.
  if (const std::string why = checkBagFile(path); !why.empty())
    throw BagReplayError("cannot open bag " + why, 1);
  try
  {
    bag_.open(path, rosbag::bagmode::Read);
  }
  catch (const rosbag::BagException& e)
  {
    throw BagReplayError("cannot open bag '" + path + "': " + e.what(), 1);
  }
  opened_ = true;

  std::map<std::string, const rosbag::ConnectionInfo*> topics;  // normalised bag topic -> connection
  try
  {
    rosbag::View all(bag_);
    for (const rosbag::ConnectionInfo* c : all.getConnections())
      topics.emplace(normalizeTopic(c->topic), c);
  }
  catch (const rosbag::BagException& e)
  {
    throw BagReplayError("cannot read the index of bag '" + path + "': " + e.what(), 1);
  }
  std::vector<std::string> present;
  for (const auto& kv : topics)
    present.push_back(kv.first);
  std::vector<std::string> missing;
  for (const auto& t : opt_.required_topics)
    if (!topics.count(t))
      missing.push_back(t);
  if (!missing.empty())
    throw BagReplayError("bag '" + path + "' lacks the topic(s) " + joined(missing) + " (it holds: " +
                             joined(present) + ")",
                         1);
  if (topics.count(opt_.image_topic) && topics.at(opt_.image_topic)->datatype != "sensor_msgs/Image")
    throw BagReplayError("bag '" + path + "': topic " + opt_.image_topic + " holds " +
                             topics.at(opt_.image_topic)->datatype + ", expected sensor_msgs/Image",
                         1);

  ros::NodeHandle nh(nh_);
  for (const auto& kv : topics)
  {
    const std::string& topic = kv.first;
    const rosbag::ConnectionInfo& c = *kv.second;
    const bool is_gt = topic.rfind("ground_truth/", 0) == 0;
    if (!contains(opt_.input_topics, topic) && !(is_gt && opt_.publish_ground_truth))
      continue;
    if (topic == "tf_static")
      continue;  // published once, merged and latched, below
    if ((topic == "tf") && c.datatype != "tf2_msgs/TFMessage" && c.datatype != "tf/tfMessage")
      throw BagReplayError("bag '" + path + "': topic /tf holds " + c.datatype + ", expected tf2_msgs/TFMessage", 1);
    const std::string out = (topic == "tf") ? "/tf" : topic;
    bag_to_output_topic_[topic] = out;
    if (publishers_.count(out))
      continue;
    if (topic == "tf")
      publishers_[out] = nh.advertise<tf2_msgs::TFMessage>(out, 100);
    else if (topic == opt_.image_topic)
      publishers_[out] = nh.advertise<sensor_msgs::Image>(out, 2);
    else
    {
      topic_tools::ShapeShifter shape;
      shape.morph(c.md5sum, c.datatype, c.msg_def, "");
      publishers_[out] = shape.advertise(nh, out, 100);
    }
  }

  // Static transforms are timeless: merge every /tf_static message of the bag into one latched
  // message, published now so that the stack knows the camera extrinsics before the first image.
  if (topics.count("tf_static") && contains(opt_.input_topics, "tf_static"))
  {
    auto merged = boost::make_shared<tf2_msgs::TFMessage>();
    rosbag::View view(bag_, rosbag::TopicQuery(std::vector<std::string>{"tf_static", "/tf_static"}));
    for (const rosbag::MessageInstance& m : view)
    {
      auto msg = m.instantiate<tf2_msgs::TFMessage>();
      if (!msg)
        continue;
      for (const auto& t : msg->transforms)
      {
        auto same = std::find_if(merged->transforms.begin(), merged->transforms.end(), [&](const auto& o) {
          return stripSlash(o.child_frame_id) == stripSlash(t.child_frame_id);
        });
        if (same != merged->transforms.end())
          *same = t;
        else
          merged->transforms.push_back(t);
      }
    }
    tf_static_pub_ = nh.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
    tf_static_pub_.publish(merged);
  }

  rosbag::View images(bag_, rosbag::TopicQuery(std::vector<std::string>{opt_.image_topic, "/" + opt_.image_topic}));
  image_count_ = images.size();
  if (image_count_ == 0)
    throw BagReplayError("bag '" + path + "' holds no message on " + opt_.image_topic, 1);
  clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
}

std::vector<std::string> BagReplayer::activeSyncTopics() const
{
  return active_sync_topics_;
}

void BagReplayer::stop()
{
  std::lock_guard<std::mutex> lock(mutex_);
  stop_ = true;
  cv_.notify_all();
}

void BagReplayer::publishClock(const ros::Time& t)
{
  if (!last_clock_.isZero() && t <= last_clock_)
    return;
  auto clock = boost::make_shared<rosgraph_msgs::Clock>();
  clock->clock = t;
  clock_pub_.publish(clock);
  last_clock_ = t;
}

void BagReplayer::outputCb(const std::string& topic, const topic_tools::ShapeShifter::ConstPtr& msg)
{
  if (!startsWithHeader(msg->getMessageDefinition()))
  {
    ROS_ERROR_STREAM_THROTTLE(5.0, "replay: output topic " << topic << " carries " << msg->getDataType()
                                                           << ", whose first field is not a std_msgs/Header; "
                                                              "it cannot be matched to images");
    return;
  }
  // Header = uint32 seq, uint32 sec, uint32 nsec, string frame_id: read the stamp from the bytes.
  std::vector<uint8_t> buffer(msg->size());
  ros::serialization::OStream out(buffer.data(), static_cast<uint32_t>(buffer.size()));
  msg->write(out);
  std_msgs::Header header;
  try
  {
    ros::serialization::IStream in(buffer.data(), static_cast<uint32_t>(buffer.size()));
    ros::serialization::deserialize(in, header);
  }
  catch (const ros::serialization::StreamOverrunException&)
  {
    ROS_ERROR_STREAM_THROTTLE(5.0, "replay: message on " << topic << " is too short for a header");
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (contains(opt_.drop_topics, topic))
    ++dropped_[header.stamp];
  else
    ++received_[topic][header.stamp];
  cv_.notify_all();
}

bool BagReplayer::answered(const std::string& topic, const ros::Time& stamp, std::size_t expected_count) const
{
  std::size_t count = 0;
  auto t = received_.find(topic);
  if (t != received_.end() && t->second.count(stamp))
    count += t->second.at(stamp);
  if (dropped_.count(stamp))
    count += dropped_.at(stamp);
  return count >= expected_count;
}

void BagReplayer::subscribeOutputs()
{
  std::vector<std::string> topics = opt_.sync_topics;
  for (const auto& t : opt_.drop_topics)
    if (!contains(topics, t))
      topics.push_back(t);
  for (const auto& t : topics)
  {
    ros::SubscribeOptions ops;
    ops.template initByFullCallbackType<const topic_tools::ShapeShifter::ConstPtr&>(
        t, 100, boost::bind(&BagReplayer::outputCb, this, t, boost::placeholders::_1));
    ops.callback_queue = &sync_queue_;
    ops.transport_hints = ros::TransportHints().tcpNoDelay();
    ros::Subscriber sub = nh_.subscribe(ops);
    if (contains(opt_.sync_topics, t))
      sync_subs_.push_back(sub);
    else
      drop_subs_.push_back(sub);
  }
  sync_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &sync_queue_);
  sync_spinner_->start();
}

namespace
{
//! The bus connections of a node (its getBusInfo answer), or false when it cannot be asked.
bool busInfoOf(const std::string& node, XmlRpc::XmlRpcValue* info)
{
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, false))
    return false;
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port))
    return false;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue call;
  call[0] = ros::this_node::getName();
  XmlRpc::XmlRpcValue answer;
  if (!client.execute("getBusInfo", call, answer) || answer.getType() != XmlRpc::XmlRpcValue::TypeArray ||
      answer.size() < 3 || static_cast<int>(answer[0]) != 1)
    return false;
  *info = answer[2];
  return true;
}

//! Whether `info` (a publisher's getBusInfo) holds an outbound connection of `topic` to `node`:
//! entries are [id, destination caller id, direction, transport, topic, connected, ...].
bool hasOutbound(XmlRpc::XmlRpcValue& info, const std::string& topic, const std::string& node)
{
  if (info.getType() != XmlRpc::XmlRpcValue::TypeArray)
    return false;
  for (int i = 0; i < info.size(); ++i)
  {
    XmlRpc::XmlRpcValue& c = info[i];
    if (c.getType() != XmlRpc::XmlRpcValue::TypeArray || c.size() < 5)
      continue;
    if (c[1].getType() == XmlRpc::XmlRpcValue::TypeString && c[2].getType() == XmlRpc::XmlRpcValue::TypeString &&
        c[4].getType() == XmlRpc::XmlRpcValue::TypeString && static_cast<std::string>(c[1]) == node &&
        static_cast<std::string>(c[2]) == "o" && static_cast<std::string>(c[4]) == topic)
      return true;
  }
  return false;
}
}  // namespace

bool BagReplayer::nodeConnectedToAll(const std::string& node, const std::vector<std::string>& topics) const
{
  // Registered with the master is not enough: the subscriber connects to each publisher on its
  // own afterwards, and a message published before that connection is not received. So ask every
  // publisher of each topic (its getBusInfo) whether it already has a connection to `node`.
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (!ros::master::execute("getSystemState", args, result, payload, false) || payload.size() < 2)
    return false;
  std::map<std::string, std::set<std::string>> publishers, subscribers;  // topic -> nodes
  for (int kind = 0; kind < 2; ++kind)
  {
    XmlRpc::XmlRpcValue& list = payload[kind];  // [[topic, [node, ...]], ...]
    for (int i = 0; i < list.size(); ++i)
      for (int j = 0; j < list[i][1].size(); ++j)
        (kind == 0 ? publishers : subscribers)[static_cast<std::string>(list[i][0])].insert(
            static_cast<std::string>(list[i][1][j]));
  }
  std::map<std::string, XmlRpc::XmlRpcValue> bus;  // publisher node -> its connections
  for (const auto& t : topics)
  {
    const std::string topic = nh_.resolveName(t);
    if (!subscribers[topic].count(node))
      return false;
    for (const auto& pub : publishers[topic])
    {
      if (pub == ros::this_node::getName())
        continue;
      if (!bus.count(pub) && !busInfoOf(pub, &bus[pub]))
        return false;
      if (!hasOutbound(bus[pub], topic, node))
        return false;
    }
  }
  return true;
}

void BagReplayer::waitForStack()
{
  subscribeOutputs();

  ros::Time bag_begin;
  {
    rosbag::View all(bag_);
    bag_begin = all.getBeginTime();
  }
  for (const auto& t : opt_.wait_for_subscribers)
    if (!publishers_.count(t == "tf" ? "/tf" : t))
      ROS_WARN_STREAM("replay: not waiting for subscribers of " << t << ": the bag " << opt_.bag_path
                                                                << " does not hold it");
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(opt_.wait_timeout);
  std::vector<std::string> waiting;
  while (ros::ok() && !stop_)
  {
    publishClock(bag_begin);
    waiting.clear();
    for (const auto& t : opt_.wait_for_subscribers)
    {
      const std::string out = (t == "tf") ? "/tf" : t;
      auto p = publishers_.find(out);
      if (p == publishers_.end())
        continue;  // not in the bag (or not played): reported once below
      if (p->second.getNumSubscribers() == 0)
        waiting.push_back("a subscriber of " + t);
    }
    if (!opt_.wait_for_node.empty() && !nodeConnectedToAll(opt_.wait_for_node, opt_.sync_topics))
      waiting.push_back(opt_.wait_for_node + " connected to every publisher of " + joined(opt_.sync_topics));
    std::vector<std::string> no_publisher;
    for (std::size_t i = 0; i < sync_subs_.size(); ++i)
      if (sync_subs_[i].getNumPublishers() == 0)
        no_publisher.push_back(opt_.sync_topics[i]);
    if (waiting.empty() && no_publisher.empty())
      break;
    if (ros::WallTime::now() > deadline)
    {
      if (!waiting.empty())
        throw BagReplayError("the stack did not connect within " + std::to_string(opt_.wait_timeout) +
                                 " s: still waiting for " + joined(waiting) +
                                 " (is the stack running in this ROS master's graph?)",
                             2);
      if (no_publisher.size() == sync_subs_.size())
        throw BagReplayError("nobody publishes any of the outputs " + joined(opt_.sync_topics) + " after " +
                                 std::to_string(opt_.wait_timeout) + " s; is the stack running?",
                             2);
      ROS_WARN_STREAM("replay: nobody publishes " << joined(no_publisher)
                                                  << "; playing without waiting for those outputs");
      break;
    }
    for (const auto& t : no_publisher)
      waiting.push_back("a publisher of " + t);
    ROS_INFO_STREAM_THROTTLE(5.0, "replay: waiting for " << joined(waiting));
    ros::WallDuration(0.05).sleep();
  }
  for (std::size_t i = 0; i < sync_subs_.size(); ++i)
  {
    if (sync_subs_[i].getNumPublishers() > 0)
      active_sync_topics_.push_back(opt_.sync_topics[i]);
    else
      result_.sync_topics_skipped.push_back(opt_.sync_topics[i]);
  }
  // Connections to third parties (a recorder subscribed to the stack's outputs) are set up
  // concurrently with ours; give them a moment before the first message.
  ros::WallDuration(opt_.settle_time).sleep();
}

bool BagReplayer::waitForOutputs(const ros::Time& stamp, std::size_t expected_count)
{
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(opt_.sync_timeout);
  std::unique_lock<std::mutex> lock(mutex_);
  bool all = true;
  bool announced = false;
  for (const auto& topic : active_sync_topics_)
  {
    auto have = [&] { return stop_ || !ros::ok() || answered(topic, stamp, expected_count); };
    // wake up regularly so that a shut-down ROS (Ctrl-C) ends the wait
    while (!have() && std::chrono::steady_clock::now() < deadline)
      cv_.wait_for(lock, std::chrono::milliseconds(100));
    if (have() && !stop_ && ros::ok() && dropped_.count(stamp))
      announced = true;  // the stack dropped this image and said so: no output will come
    else if (have() && !stop_ && ros::ok())
      ++result_.outputs_seen[topic];
    else
    {
      all = false;
      if (!stop_ && ros::ok())
      {
        ++result_.outputs_missing[topic];
        ROS_WARN_STREAM("replay: no " << topic << " for the image stamped " << stamp << " within "
                                      << opt_.sync_timeout << " s; going on with the next image");
      }
    }
  }
  if (announced)
  {
    ++result_.frames_dropped;
    ROS_WARN_STREAM_THROTTLE(5.0, "replay: the stack dropped the image stamped " << stamp << " (announced on "
                                                                              << joined(opt_.drop_topics)
                                                                              << "); going on at once");
  }
  return all;
}

void BagReplayer::sleepUntil(const ros::WallTime& target, const ros::Time& sim_at_target)
{
  // Publish /clock every clock_period (sim) while waiting, so that sim-time timers keep running.
  while (ros::ok() && !stop_)
  {
    const ros::WallTime now = ros::WallTime::now();
    if (now >= target)
      return;
    const double wall_left = (target - now).toSec();
    const double sim_left = wall_left * opt_.rate;
    if (sim_left > opt_.clock_period)
      publishClock(sim_at_target - ros::Duration(sim_left));
    ros::WallDuration(std::min(wall_left, opt_.clock_period / std::max(opt_.rate, 1e-9))).sleep();
  }
}

void BagReplayer::checkOutputs(const ros::Time& stamp, std::size_t expected_count, int& consecutive_missing)
{
  if (waitForOutputs(stamp, expected_count) || stop_ || !ros::ok())
  {
    consecutive_missing = 0;
    return;
  }
  ++consecutive_missing;
  if (opt_.max_consecutive_missing > 0 && consecutive_missing >= opt_.max_consecutive_missing)
    throw BagReplayError(std::to_string(consecutive_missing) + " images in a row (the last stamped " +
                             std::to_string(stamp.toSec()) + ") got no output on " + joined(active_sync_topics_) +
                             " within " + std::to_string(opt_.sync_timeout) +
                             " s each: the stack drops the bag's images (see its log and /diagnostics)",
                         3);
}

bool replayBag(const ros::NodeHandle& nh, const BagReplayOptions& options, BagReplayResult* result,
               std::string* error)
{
  try
  {
    BagReplayer replayer(nh, options);
    replayer.open();
    *result = replayer.play();
    return true;
  }
  catch (const BagReplayError& e)
  {
    *error = e.what();
    return false;
  }
}

BagReplayResult BagReplayer::play()
{
  if (!opened_)
    open();
  waitForStack();
  for (const auto& t : active_sync_topics_)
  {
    result_.outputs_seen[t] = 0;
    result_.outputs_missing[t] = 0;
  }
  ROS_INFO_STREAM("replay: playing " << opt_.bag_path << " (" << image_count_ << " images) at rate " << opt_.rate
                                     << ", lock-step on " << joined(active_sync_topics_));

  std::vector<std::string> bag_topics;
  for (const auto& kv : bag_to_output_topic_)
  {
    bag_topics.push_back(kv.first);
    bag_topics.push_back("/" + kv.first);
  }
  rosbag::View view(bag_, rosbag::TopicQuery(bag_topics));
  const ros::WallTime wall_start = ros::WallTime::now();
  ros::WallTime wall_anchor = wall_start;
  ros::Time sim_anchor = view.getBeginTime();
  ros::Time last_time = sim_anchor;
  std::map<ros::Time, std::size_t> published_per_stamp;
  bool pending = false;
  ros::Time pending_stamp;
  int consecutive_missing = 0;

  for (const rosbag::MessageInstance& m : view)
  {
    if (!ros::ok() || stop_)
      break;
    const std::string topic = normalizeTopic(m.getTopic());
    const auto out = bag_to_output_topic_.find(topic);
    if (out == bag_to_output_topic_.end())
      continue;
    const ros::Time t = m.getTime();
    if (opt_.rate > 0.0 && t > sim_anchor)
      sleepUntil(wall_anchor + ros::WallDuration((t - sim_anchor).toSec() / opt_.rate), t);
    publishClock(t);
    last_time = std::max(last_time, t);
    ros::Publisher& pub = publishers_.at(out->second);

    if (topic == opt_.image_topic)
    {
      auto image = m.instantiate<sensor_msgs::Image>();
      if (!image)
        continue;
      if (pending)
      {
        // Lock-step: the previous image's outputs first; the time spent waiting does not count
        // against the rate (the clock stands still meanwhile).
        const ros::WallTime before = ros::WallTime::now();
        checkOutputs(pending_stamp, published_per_stamp[pending_stamp], consecutive_missing);
        wall_anchor += ros::WallTime::now() - before;
      }
      ++published_per_stamp[image->header.stamp];
      pending = true;
      pending_stamp = image->header.stamp;
      pub.publish(image);
      ++result_.images;
      ROS_INFO_STREAM_THROTTLE(10.0, "replay: " << opt_.image_topic << " " << result_.images << "/" << image_count_
                                                << " published");
    }
    else if (topic == "tf")
    {
      auto tf = m.instantiate<tf2_msgs::TFMessage>();
      if (!tf)
        continue;
      const std::size_t before = tf->transforms.size();
      tf->transforms.erase(std::remove_if(tf->transforms.begin(), tf->transforms.end(),
                                          [&](const geometry_msgs::TransformStamped& x) {
                                            return stripSlash(x.child_frame_id) == opt_.odom_frame;
                                          }),
                           tf->transforms.end());
      result_.tf_dropped += before - tf->transforms.size();
      if (tf->transforms.empty())
        continue;
      pub.publish(tf);
    }
    else
    {
      auto shape = m.instantiate<topic_tools::ShapeShifter>();
      if (!shape)
        continue;
      pub.publish(shape);
    }
    ++result_.messages;
  }
  if (pending && ros::ok() && !stop_)
    checkOutputs(pending_stamp, published_per_stamp[pending_stamp], consecutive_missing);
  result_.sim_duration = (last_time - view.getBeginTime()).toSec();
  result_.wall_duration = (ros::WallTime::now() - wall_start).toSec();
  if (ros::ok() && !stop_)
    ros::WallDuration(opt_.linger_time).sleep();
  return result_;
}

}  // namespace ceiling_lamp_nav
