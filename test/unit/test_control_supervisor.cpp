// The base supervisor: each stop reason, their priority, the DEGRADED slow-down and messages
// that name the ages and timeouts.
#include "ceiling_lamp_nav/control/base_supervisor.h"

#include <gtest/gtest.h>

#include <string>

using namespace ceiling_lamp_nav;

namespace
{
//! Everything fresh and OK, a goal active: the base drives.
SupervisorInputs healthy()
{
  SupervisorInputs in;
  in.now = 100.0;
  in.last_reference = 99.9;
  in.last_odom = 99.95;
  in.last_localization = 99.8;
  in.localization = LocState::Ok;
  in.goal_active = true;
  return in;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
}  // namespace

TEST(BaseSupervisor, DrivesWhenAllIsWell)
{
  const SupervisorDecision d = supervise(healthy(), SupervisorParams());
  EXPECT_FALSE(d.stop);
  EXPECT_EQ(d.reason, StopReason::None);
  EXPECT_EQ(d.speed_factor, 1.0);
}

TEST(BaseSupervisor, EachStopReason)
{
  const SupervisorParams p;
  SupervisorInputs in = healthy();
  in.emergency_stop = true;
  EXPECT_EQ(supervise(in, p).reason, StopReason::EmergencyStop);

  in = healthy();
  in.last_odom = in.now - 0.73;
  SupervisorDecision d = supervise(in, p);
  EXPECT_TRUE(d.stop);
  EXPECT_EQ(d.reason, StopReason::OdometryStale);
  EXPECT_EQ(d.speed_factor, 0.0);
  EXPECT_TRUE(contains(d.message, "odometry is 0.73 s old (timeout 0.50 s)")) << d.message;

  in = healthy();
  in.last_localization = in.now - 2.0;
  d = supervise(in, p);
  EXPECT_EQ(d.reason, StopReason::LocalizationStale);
  EXPECT_TRUE(contains(d.message, "2.00 s old (timeout 1.50 s)")) << d.message;

  in = healthy();
  in.localization = LocState::Lost;
  EXPECT_EQ(supervise(in, p).reason, StopReason::LocalizationLost);

  in = healthy();
  in.last_reference = in.now - 1.25;
  d = supervise(in, p);
  EXPECT_EQ(d.reason, StopReason::ReferenceStale);
  EXPECT_TRUE(contains(d.message, "reference is 1.25 s old (timeout 1.00 s)")) << d.message;

  in = healthy();
  in.goal_active = false;
  d = supervise(in, p);
  EXPECT_TRUE(d.stop);
  EXPECT_EQ(d.reason, StopReason::Idle);
  in.last_reference = -1e9;  // no reference without a goal: idle, not stale
  EXPECT_EQ(supervise(in, p).reason, StopReason::Idle);
}

TEST(BaseSupervisor, NothingReceivedYet)
{
  const SupervisorParams p;
  SupervisorInputs in;  // all stamps at the -1e9 default, state Unknown
  in.now = 5.0;
  SupervisorDecision d = supervise(in, p);
  EXPECT_EQ(d.reason, StopReason::OdometryStale);
  EXPECT_TRUE(contains(d.message, "no odometry received yet")) << d.message;
  in.last_odom = 4.99;
  d = supervise(in, p);
  EXPECT_EQ(d.reason, StopReason::LocalizationStale);
  EXPECT_TRUE(contains(d.message, "no localization status received yet")) << d.message;
  in.last_localization = 4.9;  // a status came, without a state
  EXPECT_EQ(supervise(in, p).reason, StopReason::LocalizationStale);
}

// emergency stop > stale odometry > stale localization > LOST > stale reference > idle.
TEST(BaseSupervisor, PriorityOrder)
{
  const SupervisorParams p;
  SupervisorInputs in = healthy();
  in.emergency_stop = true;
  in.last_odom = in.now - 10.0;
  in.last_localization = in.now - 10.0;
  in.localization = LocState::Lost;
  in.last_reference = in.now - 10.0;
  const StopReason order[] = { StopReason::EmergencyStop, StopReason::OdometryStale, StopReason::LocalizationStale,
                               StopReason::LocalizationLost, StopReason::ReferenceStale, StopReason::Idle };
  for (StopReason expected : order)
  {
    const SupervisorDecision d = supervise(in, p);
    EXPECT_TRUE(d.stop);
    EXPECT_EQ(d.reason, expected) << "got " << toString(d.reason) << ", expected " << toString(expected);
    // Clear the cause just reported; the next one in priority shows.
    switch (expected)
    {
      case StopReason::EmergencyStop: in.emergency_stop = false; break;
      case StopReason::OdometryStale: in.last_odom = in.now; break;
      case StopReason::LocalizationStale: in.last_localization = in.now; break;
      case StopReason::LocalizationLost: in.localization = LocState::Degraded; break;
      case StopReason::ReferenceStale: in.goal_active = false; break;
      default: break;
    }
  }
}

TEST(BaseSupervisor, DegradedSlowsDown)
{
  SupervisorParams p;
  p.degraded_speed_factor = 0.4;
  SupervisorInputs in = healthy();
  in.localization = LocState::Degraded;
  const SupervisorDecision d = supervise(in, p);
  EXPECT_FALSE(d.stop);
  EXPECT_EQ(d.reason, StopReason::None);
  EXPECT_DOUBLE_EQ(d.speed_factor, 0.4);
  EXPECT_TRUE(contains(d.message, "DEGRADED")) << d.message;
}

TEST(BaseSupervisor, AgesAtTheTimeoutAreFresh)
{
  const SupervisorParams p;
  SupervisorInputs in = healthy();
  in.last_odom = in.now - p.odom_timeout;
  in.last_localization = in.now - p.localization_timeout;
  in.last_reference = in.now - p.reference_timeout;
  EXPECT_FALSE(supervise(in, p).stop);
}

TEST(BaseSupervisor, ReasonNames)
{
  EXPECT_STREQ(toString(StopReason::None), "none");
  EXPECT_STREQ(toString(StopReason::Idle), "idle");
  EXPECT_STREQ(toString(StopReason::EmergencyStop), "emergency_stop");
  EXPECT_STREQ(toString(StopReason::ReferenceStale), "reference_stale");
  EXPECT_STREQ(toString(StopReason::OdometryStale), "odometry_stale");
  EXPECT_STREQ(toString(StopReason::LocalizationStale), "localization_stale");
  EXPECT_STREQ(toString(StopReason::LocalizationLost), "localization_lost");
}
