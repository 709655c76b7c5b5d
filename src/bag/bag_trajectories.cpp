#include "ceiling_lamp_nav/bag/bag_trajectories.h"

#include "ceiling_lamp_nav/LocalizationStatus.h"

#include <ros/message_traits.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

namespace ceiling_lamp_nav
{
namespace
{
std::string normalizeTopic(const std::string& t)
{
  std::size_t i = 0;
  while (i < t.size() && t[i] == '/')
    ++i;
  return t.substr(i);
}

// topic (without leading '/') -> (name as stored, datatype)
std::map<std::string, std::pair<std::string, std::string>> bagTopics(rosbag::Bag& bag)
{
  std::map<std::string, std::pair<std::string, std::string>> out;
  rosbag::View all(bag);
  for (const rosbag::ConnectionInfo* c : all.getConnections())
    out[normalizeTopic(c->topic)] = {c->topic, c->datatype};
  return out;
}

std::string listTopics(const std::map<std::string, std::pair<std::string, std::string>>& topics)
{
  std::string s;
  for (const auto& t : topics)
    s += (s.empty() ? "" : ", ") + t.second.first + " (" + t.second.second + ")";
  return s.empty() ? "none" : s;
}

// Reads every message of `topic` as M into `sink`; false when the topic is absent and optional.
template <class M, class Sink>
bool readTopic(rosbag::Bag& bag, const std::string& path, const std::string& topic, bool required, Sink sink)
{
  const auto topics = bagTopics(bag);
  const auto it = topics.find(normalizeTopic(topic));
  if (it == topics.end())
  {
    if (required)
      throw std::runtime_error(path + ": no topic '" + topic + "' (expected " + ros::message_traits::datatype<M>() +
                               "); the bag has: " + listTopics(topics));
    return false;
  }
  const std::string expected = ros::message_traits::datatype<M>();
  if (it->second.second != expected)
    throw std::runtime_error(path + ": topic '" + it->second.first + "' has type " + it->second.second + ", expected " +
                             expected);
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{it->second.first}));
  for (const rosbag::MessageInstance& m : view)
  {
    const boost::shared_ptr<M> msg = m.instantiate<M>();
    if (!msg)
      throw std::runtime_error(path + ": topic '" + it->second.first + "': a message could not be read as " + expected);
    sink(*msg);
  }
  return true;
}

void openBag(rosbag::Bag& bag, const std::string& path)
{
  try
  {
    bag.open(path, rosbag::bagmode::Read);
  }
  catch (const rosbag::BagException& e)
  {
    throw std::runtime_error(path + ": cannot open bag: " + e.what());
  }
}
}  // namespace

double yawOf(const geometry_msgs::Quaternion& q)
{
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

StampedPose2d fromPoseStamped(const geometry_msgs::PoseStamped& msg)
{
  StampedPose2d p;
  p.t = msg.header.stamp.toSec();
  p.x = msg.pose.position.x;
  p.y = msg.pose.position.y;
  p.yaw = yawOf(msg.pose.orientation);
  return p;
}

StampedPose2d fromPoseWithCovarianceStamped(const geometry_msgs::PoseWithCovarianceStamped& msg)
{
  StampedPose2d p;
  p.t = msg.header.stamp.toSec();
  p.x = msg.pose.pose.position.x;
  p.y = msg.pose.pose.position.y;
  p.yaw = yawOf(msg.pose.pose.orientation);
  static const int idx[3] = {0, 1, 5};  // x, y, rotation about z in the 6x6 row-major matrix
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      p.covariance(r, c) = msg.pose.covariance[static_cast<std::size_t>(idx[r] * 6 + idx[c])];
  p.has_covariance = !p.covariance.isZero(0.0);
  return p;
}

ImageLamps fromLampArray(const ceiling_lamp_nav::LampArray& msg)
{
  ImageLamps out;
  out.t = msg.header.stamp.toSec();
  out.lamps.reserve(msg.lamps.size());
  for (const auto& l : msg.lamps)
  {
    ImageLamp lamp;
    lamp.id = l.id;
    lamp.u = l.u;
    lamp.v = l.v;
    out.lamps.push_back(lamp);
  }
  return out;
}

BagReadInfo readRunFromBags(const std::string& truth_bag, const std::string& estimate_bag, const BagTopics& topics,
                            RunData& data)
{
  BagReadInfo info;
  rosbag::Bag truth;
  openBag(truth, truth_bag);
  readTopic<geometry_msgs::PoseStamped>(truth, truth_bag, topics.truth_pose, true,
                                        [&data](const geometry_msgs::PoseStamped& m) { data.truth.push_back(fromPoseStamped(m)); });
  info.has_truth_lamps = readTopic<ceiling_lamp_nav::LampArray>(
      truth, truth_bag, topics.truth_lamps, false,
      [&data](const ceiling_lamp_nav::LampArray& m) { data.truth_lamps.push_back(fromLampArray(m)); });

  rosbag::Bag estimate;
  openBag(estimate, estimate_bag);
  readTopic<geometry_msgs::PoseWithCovarianceStamped>(
      estimate, estimate_bag, topics.estimate_pose, true, [&data](const geometry_msgs::PoseWithCovarianceStamped& m) {
        data.estimate.push_back(fromPoseWithCovarianceStamped(m));
      });
  info.has_lamps = readTopic<ceiling_lamp_nav::LampArray>(
      estimate, estimate_bag, topics.lamps, false,
      [&data](const ceiling_lamp_nav::LampArray& m) { data.lamps.push_back(fromLampArray(m)); });
  info.has_status = readTopic<ceiling_lamp_nav::LocalizationStatus>(
      estimate, estimate_bag, topics.status, false, [&data](const ceiling_lamp_nav::LocalizationStatus& m) {
        const char* names[] = { "OK", "DEGRADED", "LOST" };
        data.states.push_back(StampedState{ m.header.stamp.toSec(), m.state < 3 ? names[m.state] : "?" });
      });
  return info;
}

}  // namespace ceiling_lamp_nav
