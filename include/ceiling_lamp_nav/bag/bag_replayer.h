#pragma once
//! @file
//! @brief Plays a scenario bag into a running stack in lock-step with the stack's outputs.
//!
//! Used by the `replay_player` tool (replay.launch) and in-process by the regression tests. It
//! publishes `/clock` and the bag's inputs (`camera/*`, `odom`, `joint_states`, `/tf` without any
//! transform into the odom frame, `/tf_static` latched, `ground_truth/*` on request), but only once
//! the stack has subscribed, and never publishes an image before the outputs of the previous
//! image (e.g. `vision/lamps`, `localization/pose`) were seen, so that no image is lost to
//! queueing whatever the rate.

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <topic_tools/shape_shifter.h>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{
//! @brief Options of a replay; every field has a ROS parameter of the same name in replay_player.
struct BagReplayOptions
{
  std::string bag_path;        //!< bag to play (absolute path)
  double rate = 1.0;           //!< sim-time speed relative to wall time; <= 0: as fast as lock-step allows
  bool publish_ground_truth = false;  //!< also publish the bag's `ground_truth/*` topics
  //! Input topics played from the bag (relative names, matched with or without a leading '/').
  std::vector<std::string> input_topics{"camera/image_raw", "camera/camera_info", "joint_states", "odom",
                                        "tf", "tf_static"};
  std::string image_topic = "camera/image_raw";  //!< the topic whose messages are lock-stepped
  //! Topics the bag must hold; a missing one is an error naming it.
  std::vector<std::string> required_topics{"camera/image_raw", "camera/camera_info"};
  //! Topics (published by this player) that must have at least one subscriber before playing.
  std::vector<std::string> wait_for_subscribers{"camera/image_raw", "camera/camera_info"};
  //! Outputs expected once per image with the image's header stamp (first field a std_msgs/Header).
  //! Topics that nobody publishes when playback starts are not waited for (and reported).
  std::vector<std::string> sync_topics{"vision/lamps"};
  //! Announcements of dropped frames (first field a std_msgs/Header, the dropped image's): one
  //! with an image's stamp answers that image for every sync topic at once (no sync_timeout
  //! wait). Optional: not waited for, and nobody publishing one is fine.
  std::vector<std::string> drop_topics{"vision/dropped"};
  //! A node (e.g. the rosbag recorder of replay.launch) that must be connected to every publisher
  //! of every sync topic before playing, so that it records from the first output; empty: none.
  std::string wait_for_node;
  double wait_timeout = 60.0;  //!< wall s to wait for subscribers and output publishers
  double sync_timeout = 5.0;   //!< wall s to wait for one image's outputs before moving on
  //! This many images in a row without their outputs: the stack is not working, stop (exit 3).
  //! 0: never stop.
  int max_consecutive_missing = 5;
  double settle_time = 0.5;    //!< wall s between "everyone connected" and the first message
  double linger_time = 0.5;    //!< wall s after the last outputs, so recorders receive them too
  double clock_period = 0.01;  //!< sim s between /clock messages while waiting for the next message
  std::string odom_frame = "odom";  //!< transforms whose child is this frame are dropped from /tf
};

//! @brief What a replay did.
struct BagReplayResult
{
  std::size_t images = 0;            //!< images published
  std::size_t messages = 0;          //!< messages published (all topics, without /clock)
  std::size_t tf_dropped = 0;        //!< transforms into the odom frame removed from /tf
  std::map<std::string, std::size_t> outputs_seen;     //!< per sync topic: images whose output came
  std::map<std::string, std::size_t> outputs_missing;  //!< per sync topic: images whose output timed out
  std::size_t frames_dropped = 0;    //!< images answered by a drop announcement (drop_topics)
  std::vector<std::string> sync_topics_skipped;        //!< sync topics nobody published
  double sim_duration = 0.0;         //!< s of bag time played
  double wall_duration = 0.0;        //!< wall s from first message to last output
};

//! @brief Error opening or checking a bag, or a stack that never connected (message says which).
class BagReplayError : public std::runtime_error
{
public:
  BagReplayError(const std::string& what, int exit_code) : std::runtime_error(what), exit_code_(exit_code) {}
  //! @brief Suggested process exit status: 1 bad bag, 2 stack not connected, 3 stack gives no outputs.
  int exitCode() const { return exit_code_; }

private:
  int exit_code_;
};

//! @brief Lock-step bag player (see file comment). Not copyable; one replay per object.
class BagReplayer
{
public:
  //! @param nh node handle whose namespace the topics are resolved in
  BagReplayer(const ros::NodeHandle& nh, BagReplayOptions options);
  ~BagReplayer();
  BagReplayer(const BagReplayer&) = delete;
  BagReplayer& operator=(const BagReplayer&) = delete;

  //! @brief Opens the bag, checks its topics and advertises the publishers (no blocking).
  //! @throws BagReplayError (exit code 1) naming the bag and what is wrong.
  void open();
  //! @brief Waits for the stack, plays the whole bag and waits for the last image's outputs.
  //! Blocking; services its own callbacks. @throws BagReplayError (exit code 2) on timeouts
  //! waiting for the stack to connect, (exit code 3) when max_consecutive_missing images in a row
  //! got no output.
  BagReplayResult play();
  //! @brief Makes a running play() return early (thread-safe).
  void stop();

  //! @brief Number of images in the bag (valid after open()).
  std::size_t imageCount() const { return image_count_; }
  //! @brief Sync topics actually waited for (valid after play() started waiting).
  std::vector<std::string> activeSyncTopics() const;

private:
  void waitForStack();
  bool nodeConnectedToAll(const std::string& node, const std::vector<std::string>& topics) const;
  bool waitForOutputs(const ros::Time& stamp, std::size_t expected_count);
  void checkOutputs(const ros::Time& stamp, std::size_t expected_count, int& consecutive_missing);
  void publishClock(const ros::Time& t);
  void sleepUntil(const ros::WallTime& target, const ros::Time& sim_at_target);
  void outputCb(const std::string& topic, const topic_tools::ShapeShifter::ConstPtr& msg);
  void subscribeOutputs();
  //! An image's outputs came, or a drop announcement for it (caller holds mutex_).
  bool answered(const std::string& topic, const ros::Time& stamp, std::size_t expected_count) const;

  ros::NodeHandle nh_;
  BagReplayOptions opt_;
  rosbag::Bag bag_;
  bool opened_ = false;
  std::size_t image_count_ = 0;
  std::map<std::string, std::string> bag_to_output_topic_;  // bag topic -> published topic
  std::map<std::string, ros::Publisher> publishers_;        // published topic -> publisher
  ros::Publisher clock_pub_;
  ros::Publisher tf_static_pub_;
  ros::Time last_clock_;

  ros::CallbackQueue sync_queue_;
  std::unique_ptr<ros::AsyncSpinner> sync_spinner_;
  std::vector<ros::Subscriber> sync_subs_;
  std::vector<ros::Subscriber> drop_subs_;
  std::vector<std::string> active_sync_topics_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, std::map<ros::Time, std::size_t>> received_;  // topic -> stamp -> count
  std::map<ros::Time, std::size_t> dropped_;                          // stamp -> drop announcements
  std::atomic<bool> stop_{false};
  BagReplayResult result_;
};

//! @brief Opens and plays `options.bag_path` with a BagReplayer in one call: false, with the
//! error's text in `error`, where play() would throw (for tests that must not throw).
bool replayBag(const ros::NodeHandle& nh, const BagReplayOptions& options, BagReplayResult* result,
               std::string* error);

//! @brief Strips one leading '/' so that bag topics `/odom` and `odom` compare equal.
std::string normalizeTopic(const std::string& topic);

}  // namespace ceiling_lamp_nav
