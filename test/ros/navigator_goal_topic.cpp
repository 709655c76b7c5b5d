// Goals on navigate/goal_node against the navigator nodelet alone (navigator_goal_topic.test):
// the robot is never localized, so a goal stays active (waiting for localization) and only a
// second goal can end it. A goal node delivered twice must stay one goal: roscpp can deliver a
// latched message twice when it is published while the subscriber connects, and a latched
// publisher advertised again delivers it again. Each repeat used to become a goal of its own,
// cancelling the running one with an empty result (arrived false, no message): the closed-loop
// mission then ended after a second. Every wait is bounded.
#include "ceiling_lamp_nav/NavigateAction.h"

#include <actionlib_msgs/GoalStatus.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace
{
using namespace ceiling_lamp_nav;

class NavigatorGoalTopic : public ::testing::Test
{
protected:
  void SetUp() override
  {
    result_sub_ = nh_.subscribe("navigate/result", 20, &NavigatorGoalTopic::resultCb, this);
    feedback_sub_ = nh_.subscribe("navigate/feedback", 50, &NavigatorGoalTopic::feedbackCb, this);
    goal_pub_ = nh_.advertise<std_msgs::String>("navigate/goal_node", 10);
    ASSERT_TRUE(waitFor([this] { return goal_pub_.getNumSubscribers() > 0 && result_sub_.getNumPublishers() > 0 &&
                                        feedback_sub_.getNumPublishers() > 0; },
                        30.0))
        << "the navigator did not connect to navigate/goal_node, navigate/result, navigate/feedback";
  }

  //! Spins (wall time) until `done` holds or `timeout` s pass.
  bool waitFor(const std::function<bool()>& done, double timeout)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < end)
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (done())
          return true;
      }
      ros::WallDuration(0.01).sleep();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    return done();
  }

  void resultCb(const NavigateActionResultConstPtr& r)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    results_.push_back(*r);
  }

  void feedbackCb(const NavigateActionFeedbackConstPtr& f)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    feedback_goals_.push_back(f->status.goal_id.id);
  }

  void publish(ros::Publisher& pub, const std::string& goal)
  {
    std_msgs::String s;
    s.data = goal;
    pub.publish(s);
  }

  //! Clears the feedback seen so far and waits for feedback of a goal for `node` (the navigator's
  //! goal ids end in "/<node>"); returns its goal id, empty on timeout.
  std::string activeGoalFor(const std::string& node)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      feedback_goals_.clear();
    }
    const std::string tail = "/" + node;
    std::string id;
    waitFor(
        [&] {
          for (const auto& g : feedback_goals_)
            if (g.size() > tail.size() && g.compare(g.size() - tail.size(), tail.size(), tail) == 0)
              id = g;
          return !id.empty();
        },
        10.0);
    return id;
  }

  //! The goal ids of the feedback received since activeGoalFor().
  std::set<std::string> feedbackGoals()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::set<std::string>(feedback_goals_.begin(), feedback_goals_.end());
  }

  std::size_t resultCount()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return results_.size();
  }

  //! Checks that the navigator drives to one goal only for `node` (id `id`) for 1.5 s: no result,
  //! all feedback from that goal.
  void expectOneGoal(const std::string& node, const std::string& id, std::size_t results_before)
  {
    ros::WallDuration(1.5).sleep();
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = results_before; i < results_.size(); ++i)
      ADD_FAILURE() << "the repeated goal '" << node << "' ended a goal: " << results_[i].status.goal_id.id
                    << " status " << int(results_[i].status.status) << ", arrived " << bool(results_[i].result.arrived)
                    << ", message '" << results_[i].result.message << "'";
    for (const auto& g : feedback_goals_)
      EXPECT_EQ(g, id) << "feedback of another goal after the repeats of '" << node << "'";
  }

  ros::NodeHandle nh_;
  ros::Subscriber result_sub_, feedback_sub_;
  ros::Publisher goal_pub_;
  std::mutex mutex_;
  std::vector<NavigateActionResult> results_;
  std::vector<std::string> feedback_goals_;
};

// The tests run in this order on one navigator; each starts from the goal the previous one left.

TEST_F(NavigatorGoalTopic, RepeatedGoalNodeStaysOneGoal)
{
  // back to back: the second arrives before the timer accepted the first (the latch case)
  publish(goal_pub_, "robotics_lab");
  publish(goal_pub_, "robotics_lab");
  const std::string id = activeGoalFor("robotics_lab");
  ASSERT_FALSE(id.empty()) << "no feedback for the goal robotics_lab";
  expectOneGoal("robotics_lab", id, 0);
  // while it runs
  publish(goal_pub_, "robotics_lab");
  ros::WallDuration(0.3).sleep();
  publish(goal_pub_, "robotics_lab");
  expectOneGoal("robotics_lab", id, 0);
}

TEST_F(NavigatorGoalTopic, NewGoalNodePreemptsWithAMessage)
{
  const std::size_t before = resultCount();
  publish(goal_pub_, "home");
  ASSERT_TRUE(waitFor([&] { return results_.size() > before; }, 10.0)) << "the goal robotics_lab was not preempted";
  const std::string id = activeGoalFor("home");
  ASSERT_FALSE(id.empty()) << "no feedback for the goal home";
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ASSERT_EQ(results_.size(), before + 1) << "one goal was running, more than one ended";
    const NavigateActionResult& r = results_.back();
    EXPECT_EQ(r.status.status, actionlib_msgs::GoalStatus::PREEMPTED);
    EXPECT_FALSE(r.result.arrived);
    EXPECT_NE(r.result.message.find("preempted"), std::string::npos)
        << "the preempted goal's result says why it ended: '" << r.result.message << "'";
  }
  publish(goal_pub_, "home");
  expectOneGoal("home", id, before + 1);
}

TEST_F(NavigatorGoalTopic, LatchedPublisherAdvertisedAgainKeepsTheGoal)
{
  goal_pub_.shutdown();  // the latched publisher below is then this node's only one on the topic
  std::size_t before = resultCount();
  std::string id;
  for (int i = 0; i < 5; ++i)
  {
    // a new connection each time: the latched goal is delivered again on it
    ros::Publisher latched = nh_.advertise<std_msgs::String>("navigate/goal_node", 2, true);
    publish(latched, "lab_door");
    ASSERT_TRUE(waitFor([&] { return latched.getNumSubscribers() > 0; }, 10.0));
    if (i == 0)
    {
      ASSERT_TRUE(waitFor([&] { return results_.size() > before; }, 10.0)) << "the goal home was not preempted";
      id = activeGoalFor("lab_door");
      ASSERT_FALSE(id.empty()) << "no feedback for the goal lab_door";
      before = resultCount();
    }
    ros::WallDuration(0.3).sleep();
    latched.shutdown();
    ros::WallDuration(0.2).sleep();
  }
  expectOneGoal("lab_door", id, before);
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "navigator_goal_topic");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return rc;
}
