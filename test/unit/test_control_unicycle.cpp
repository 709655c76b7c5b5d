// The unicycle laws in closed loop with the command limiter, Monte Carlo over random initial
// errors: Kanayama tracking of a line and a circle, Aicardi posture stabilisation, the limiter's
// bounds in every run, and the path tracker on an L with a turn on the spot.
#include "ceiling_lamp_nav/control/unicycle_control.h"

#include "ceiling_lamp_nav/geometry/angles.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

using namespace ceiling_lamp_nav;

namespace
{
constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.05;  // 20 Hz, the controller rate
constexpr double kPosTol = 0.005, kYawTol = 0.5 * kPi / 180.0;

//! Exact unicycle motion for dt at constant (v, w).
Pose2d integrate(const Pose2d& p, const UnicycleCommand& c, double dt)
{
  Pose2d q = p;
  if (std::abs(c.w) < 1e-9)
  {
    q.x += c.v * dt * std::cos(p.yaw);
    q.y += c.v * dt * std::sin(p.yaw);
  }
  else
  {
    const double r = c.v / c.w, yaw = p.yaw + c.w * dt;
    q.x += r * (std::sin(yaw) - std::sin(p.yaw));
    q.y -= r * (std::cos(yaw) - std::cos(p.yaw));
  }
  q.yaw = wrapAngle(p.yaw + c.w * dt);
  return q;
}

//! Checks every limit of one limiter output against the previous one; counts violations.
struct LimitAudit
{
  VelocityLimits limits;
  int violations = 0;
  double max_v = 0.0, max_reverse = 0.0, max_w = 0.0;
  void check(const UnicycleCommand& prev, const UnicycleCommand& out, double dt)
  {
    const double eps = 1e-12;
    max_v = std::max(max_v, out.v);
    max_reverse = std::max(max_reverse, -out.v);
    max_w = std::max(max_w, std::abs(out.w));
    const bool speeding_up = std::abs(out.v) > std::abs(prev.v) + eps;
    const double dv_max = (speeding_up ? limits.max_accel : limits.max_decel) * dt;
    if (out.v > limits.max_v + eps || out.v < -limits.max_reverse_v - eps || std::abs(out.w) > limits.max_w + eps ||
        std::abs(out.v - prev.v) > dv_max + eps || std::abs(out.w - prev.w) > limits.max_w_accel * dt + eps ||
        (out.v * prev.v < 0.0))
      ++violations;
  }
};

//! A pose error of up to `pos` m in each direction and `yaw` rad.
Pose2d perturb(const Pose2d& p, std::mt19937& rng, double pos, double yaw)
{
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Pose2d{ p.x + pos * u(rng), p.y + pos * u(rng), wrapAngle(p.yaw + yaw * u(rng)) };
}

struct ConvergenceFigures
{
  int runs = 0, failures = 0;
  double worst_time = 0.0, worst_pos = 0.0, worst_yaw = 0.0;
  void print(const char* what) const
  {
    std::printf("%s: %d runs, %d not converged, worst convergence time %.2f s, worst final error %.3f mm / "
                "%.3f deg\n",
                what, runs, failures, worst_time, 1000.0 * worst_pos, worst_yaw * 180.0 / kPi);
  }
};

//! Tracks the reference `ref(t)` (pose, v_ref, w_ref) from `start` for `duration` s; the time
//! after which the error stays within the tolerances goes to `converged_at` (-1: never).
void trackRun(const std::function<Pose2d(double)>& ref, double v_ref, double w_ref, Pose2d robot, double duration,
              LimitAudit& audit, ConvergenceFigures& fig)
{
  CommandLimiter limiter(audit.limits);
  limiter.reset({ v_ref, w_ref });  // the base was already driving the reference
  double converged_at = -1.0, pos = 0.0, yaw = 0.0;
  for (double t = 0.0; t < duration; t += kDt)
  {
    const Pose2d r = ref(t);
    pos = std::hypot(r.x - robot.x, r.y - robot.y);
    yaw = std::abs(wrapAngle(r.yaw - robot.yaw));
    if (pos > kPosTol || yaw > kYawTol)
      converged_at = -1.0;
    else if (converged_at < 0.0)
      converged_at = t;
    const UnicycleCommand prev = limiter.last();
    const UnicycleCommand cmd = limiter.apply(trackingControl(robot, r, v_ref, w_ref, TrackingGains()), kDt);
    audit.check(prev, cmd, kDt);
    robot = integrate(robot, cmd, kDt);
  }
  ++fig.runs;
  if (converged_at < 0.0)
    ++fig.failures;
  fig.worst_time = std::max(fig.worst_time, converged_at);
  fig.worst_pos = std::max(fig.worst_pos, pos);
  fig.worst_yaw = std::max(fig.worst_yaw, yaw);
}
}  // namespace

// Kanayama on a straight line at 0.3 m/s from errors up to 0.5 m / 60 deg.
TEST(TrackingControl, ConvergesOnALine)
{
  std::mt19937 rng(1);
  LimitAudit audit;
  ConvergenceFigures fig;
  const double v = 0.3;
  const auto line = [v](double t) { return Pose2d{ v * t, 0.0, 0.0 }; };
  for (int i = 0; i < 300; ++i)
    trackRun(line, v, 0.0, perturb(line(0.0), rng, 0.5, kPi / 3.0), 40.0, audit, fig);
  fig.print("tracking a line");
  EXPECT_EQ(fig.failures, 0);
  EXPECT_LT(fig.worst_time, 25.0);
  EXPECT_EQ(audit.violations, 0);
  EXPECT_LE(audit.max_v, audit.limits.max_v + 1e-12);
  EXPECT_LE(audit.max_reverse, audit.limits.max_reverse_v + 1e-12);
}

// Kanayama on a circle of 1.5 m radius at 0.3 m/s, turning left and right.
TEST(TrackingControl, ConvergesOnACircle)
{
  std::mt19937 rng(2);
  LimitAudit audit;
  ConvergenceFigures fig;
  const double v = 0.3, radius = 1.5;
  for (int i = 0; i < 300; ++i)
  {
    const double w = (i % 2 == 0 ? 1.0 : -1.0) * v / radius;
    const auto circle = [v, w](double t) {
      const double r = v / w, yaw = w * t;
      return Pose2d{ r * std::sin(yaw), r * (1.0 - std::cos(yaw)), wrapAngle(yaw) };
    };
    trackRun(circle, v, w, perturb(circle(0.0), rng, 0.5, kPi / 3.0), 40.0, audit, fig);
  }
  fig.print("tracking a circle");
  EXPECT_EQ(fig.failures, 0);
  EXPECT_LT(fig.worst_time, 25.0);
  EXPECT_EQ(audit.violations, 0);
}

// Aicardi from random starts within 1 m of the goal and any heading, to 5 mm and 0.5 deg.
TEST(PostureControl, StabilisesFromAnyStart)
{
  std::mt19937 rng(3);
  LimitAudit audit;
  ConvergenceFigures fig;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 400; ++i)
  {
    const Pose2d goal{ 2.0 * u(rng), 2.0 * u(rng), kPi * u(rng) };
    const double r = std::sqrt(std::abs(u(rng))), bearing = kPi * u(rng);
    Pose2d robot{ goal.x + r * std::cos(bearing), goal.y + r * std::sin(bearing), kPi * u(rng) };
    CommandLimiter limiter(audit.limits);
    double converged_at = -1.0, pos = 0.0, yaw = 0.0;
    for (double t = 0.0; t < 60.0; t += kDt)
    {
      pos = std::hypot(goal.x - robot.x, goal.y - robot.y);
      yaw = std::abs(wrapAngle(goal.yaw - robot.yaw));
      if (pos > kPosTol || yaw > kYawTol)
        converged_at = -1.0;
      else if (converged_at < 0.0)
        converged_at = t;
      const UnicycleCommand prev = limiter.last();
      const UnicycleCommand cmd = limiter.apply(postureControl(robot, goal, PostureGains()), kDt);
      audit.check(prev, cmd, kDt);
      robot = integrate(robot, cmd, kDt);
    }
    ++fig.runs;
    if (converged_at < 0.0)
    {
      ++fig.failures;
      std::printf("run %d: not converged, final %.1f mm %.2f deg\n", i, 1000 * pos, yaw * 180 / kPi);
    }
    fig.worst_time = std::max(fig.worst_time, converged_at);
    fig.worst_pos = std::max(fig.worst_pos, pos);
    fig.worst_yaw = std::max(fig.worst_yaw, yaw);
  }
  fig.print("posture stabilisation");
  EXPECT_EQ(fig.failures, 0);
  EXPECT_LT(fig.worst_time, 45.0);
  EXPECT_EQ(audit.violations, 0);
}

// Random requests, including non-finite ones, reversals and limits lowered on the way (DEGRADED):
// the output stays within the limits, changes by at most the accelerations, and comes down to
// lowered limits at the deceleration.
TEST(CommandLimiter, NeverExceedsAnyLimit)
{
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  LimitAudit audit;
  int lowered_steps = 0;
  for (int run = 0; run < 200; ++run)
  {
    VelocityLimits full;
    CommandLimiter limiter(full);
    for (int k = 0; k < 400; ++k)
    {
      const bool degraded = (k / 100) % 2 == 1;
      VelocityLimits l = full;
      if (degraded)
      {
        l.max_v *= 0.5;
        l.max_w *= 0.5;
      }
      limiter.setLimits(l);
      UnicycleCommand want{ 2.0 * u(rng), 3.0 * u(rng) };
      if (k % 97 == 13)
        want.v = std::nan("");
      const UnicycleCommand prev = limiter.last();
      const double dt = k % 50 == 7 ? 0.0 : kDt * (0.5 + std::abs(u(rng)));
      const UnicycleCommand out = limiter.apply(want, dt);
      if (dt == 0.0)
      {
        EXPECT_EQ(out.v, prev.v);
        EXPECT_EQ(out.w, prev.w);
        continue;
      }
      ASSERT_TRUE(std::isfinite(out.v) && std::isfinite(out.w));
      audit.limits = full;  // the rates against the full limits ...
      audit.check(prev, out, dt);
      if (out.v > l.max_v + 1e-12 || std::abs(out.w) > l.max_w + 1e-12)
      {
        ++lowered_steps;  // ... and above lowered ones only while coming down to them
        EXPECT_LT(std::abs(out.v) > l.max_v ? std::abs(out.v) : std::abs(out.w),
                  std::abs(out.v) > l.max_v ? std::abs(prev.v) : std::abs(prev.w));
      }
    }
  }
  EXPECT_EQ(audit.violations, 0);
  EXPECT_LE(audit.max_v, VelocityLimits().max_v + 1e-12);
  EXPECT_LE(audit.max_reverse, VelocityLimits().max_reverse_v + 1e-12);
  EXPECT_LE(audit.max_w, VelocityLimits().max_w + 1e-12);
  EXPECT_LT(lowered_steps, 200 * 2 * 10) << "lowered limits must be reached within a few steps";
}

// Reversing stops at 0 first; a constant request is reached at max_accel and left at max_decel.
TEST(CommandLimiter, RampsAndReversal)
{
  VelocityLimits l;
  CommandLimiter limiter(l);
  UnicycleCommand out;
  for (int k = 0; k < 4; ++k)
    out = limiter.apply({ 0.8, 0.0 }, 0.1);
  EXPECT_NEAR(out.v, 4 * 0.1 * l.max_accel, 1e-12);
  out = limiter.apply({ -0.1, 0.0 }, 0.1);
  EXPECT_NEAR(out.v, 0.2 - 0.1 * l.max_decel, 1e-12);
  out = limiter.apply({ -0.1, 0.0 }, 0.1);
  EXPECT_NEAR(out.v, 0.2 - 0.2 * l.max_decel, 1e-12);
  out = limiter.apply({ -0.1, 0.0 }, 0.1);
  EXPECT_EQ(out.v, 0.0) << "a reversal stops at 0 first";
  out = limiter.apply({ -0.1, 0.0 }, 0.1);
  EXPECT_NEAR(out.v, -0.05, 1e-12);
  out = limiter.apply({ -0.1, 0.0 }, 0.1);
  EXPECT_NEAR(out.v, -0.1, 1e-12);
  limiter.reset();
  EXPECT_EQ(limiter.last().v, 0.0);
}

namespace
{
//! An L: 2 m east at 0.4 m/s, a quarter turn on the spot, 1.5 m north, speed 0 at the end.
std::vector<PathPoint> lPath()
{
  std::vector<PathPoint> pts;
  for (int i = 0; i <= 40; ++i)
    pts.push_back({ 0.05 * i, 0.0, 0.0, 0.4 });
  pts.push_back({ 2.0, 0.0, 0.5 * kPi, 0.4 });
  for (int i = 1; i <= 30; ++i)
    pts.push_back({ 2.0, 0.05 * i, 0.5 * kPi, 0.4 });
  pts.back().speed = 0.0;
  return pts;
}

struct LRun
{
  Pose2d final_pose;
  double worst_cross_track_in_turn = 0.0;
  int turn_steps = 0;
  double time = 0.0;
  bool turned_before_leg2 = true;
};

//! Follows the L with Kanayama on the tracker's reference, rotating on the spot (P law on the
//! heading) while it asks for a turn in place; posture control for the last `fine` m.
LRun followL(Pose2d robot, double fine, LimitAudit& audit)
{
  PathTracker tracker;
  tracker.setPath(lPath());
  CommandLimiter limiter(audit.limits);
  const Pose2d end{ 2.0, 1.5, 0.5 * kPi };
  LRun run;
  for (; run.time < 60.0; run.time += kDt)
  {
    const PathReference ref = tracker.reference(robot, audit.limits);
    UnicycleCommand want;
    if (ref.turn_in_place)
    {
      ++run.turn_steps;
      run.worst_cross_track_in_turn = std::max(run.worst_cross_track_in_turn, ref.cross_track);
      want.w = 2.0 * wrapAngle(ref.pose.yaw - robot.yaw);
    }
    else if (ref.remaining < fine)
      want = postureControl(robot, end, PostureGains());
    else
      want = trackingControl(robot, ref.pose, ref.v, ref.w, TrackingGains());
    if (robot.y > 0.1 && run.turn_steps == 0)
      run.turned_before_leg2 = false;
    const UnicycleCommand prev = limiter.last();
    const UnicycleCommand cmd = limiter.apply(want, kDt);
    audit.check(prev, cmd, kDt);
    robot = integrate(robot, cmd, kDt);
    if (std::abs(ref.w) > audit.limits.max_w + 1e-9)
      ++audit.violations;
    if (ref.remaining < 1e-9 && std::abs(cmd.v) < 1e-4 && std::abs(cmd.w) < 1e-4)
      break;
  }
  run.final_pose = robot;
  return run;
}
}  // namespace

// The L with a turn on the spot: the robot stops at the corner, turns there (staying within a
// centimetre of it), drives on and ends at the end. Tracking alone leaves the heading error it
// had when the reference stopped; with the final approach by posture control it ends within
// 5 mm / 0.5 deg.
TEST(PathTracker, LShapedPathWithTurnInPlace)
{
  std::mt19937 rng(5);
  LimitAudit audit;
  double worst_pos = 0.0, worst_yaw = 0.0, worst_fine_pos = 0.0, worst_fine_yaw = 0.0, worst_time = 0.0;
  for (int i = 0; i < 50; ++i)
  {
    const Pose2d start = perturb(Pose2d{ 0.0, 0.0, 0.0 }, rng, 0.05, 0.2);
    for (double fine : { 0.0, 0.3 })
    {
      const LRun run = followL(start, fine, audit);
      const double pos = std::hypot(run.final_pose.x - 2.0, run.final_pose.y - 1.5);
      const double yaw = std::abs(wrapAngle(run.final_pose.yaw - 0.5 * kPi));
      EXPECT_GT(run.turn_steps, 0) << "run " << i;
      EXPECT_TRUE(run.turned_before_leg2) << "run " << i;
      EXPECT_LT(run.worst_cross_track_in_turn, 0.015) << "run " << i;
      (fine > 0.0 ? worst_fine_pos : worst_pos) = std::max(fine > 0.0 ? worst_fine_pos : worst_pos, pos);
      (fine > 0.0 ? worst_fine_yaw : worst_yaw) = std::max(fine > 0.0 ? worst_fine_yaw : worst_yaw, yaw);
      worst_time = std::max(worst_time, run.time);
    }
  }
  std::printf("L path: tracking only worst %.2f mm / %.3f deg; with posture control worst %.2f mm / %.3f deg; "
              "worst time %.1f s\n",
              1000 * worst_pos, worst_yaw * 180 / kPi, 1000 * worst_fine_pos, worst_fine_yaw * 180 / kPi, worst_time);
  EXPECT_LT(worst_pos, 0.01);
  EXPECT_LT(worst_yaw, 2.0 * kPi / 180.0);
  EXPECT_LT(worst_fine_pos, kPosTol);
  EXPECT_LT(worst_fine_yaw, kYawTol);
  EXPECT_LT(worst_time, 60.0);
  EXPECT_EQ(audit.violations, 0);
}

// The projection never goes back, the reference speed obeys the stop profile and the curvature
// limit, and an empty path gives no motion.
TEST(PathTracker, SpeedShapingAndMonotoneProjection)
{
  VelocityLimits l;
  PathTracker tracker;
  EXPECT_TRUE(tracker.empty());
  const PathReference none = tracker.reference(Pose2d{ 1.0, 2.0, 0.3 }, l);
  EXPECT_EQ(none.v, 0.0);
  EXPECT_EQ(none.w, 0.0);
  // A circle arc of radius 0.25 m (curvature 4 1/m) at 0.8 m/s point speed: w <= max_w.
  std::vector<PathPoint> arc;
  for (int i = 0; i <= 60; ++i)
  {
    const double a = 0.05 * i;
    arc.push_back({ 0.25 * std::sin(a), 0.25 * (1.0 - std::cos(a)), a, 0.8 });
  }
  arc.back().speed = 0.0;
  tracker.setPath(arc);
  EXPECT_NEAR(tracker.length(), 0.25 * 3.0, 1e-3);
  double last_progress = 0.0;
  for (int i = 0; i <= 60; ++i)
  {
    const Pose2d robot{ arc[i].x, arc[i].y, arc[i].yaw };
    const PathReference ref = tracker.reference(robot, l);
    EXPECT_LE(std::abs(ref.w), l.max_w + 1e-9);
    EXPECT_LE(ref.v, std::sqrt(2.0 * l.max_decel * ref.remaining) + 1e-9);
    EXPECT_GE(tracker.progress(), last_progress);
    last_progress = tracker.progress();
  }
  // Standing back at the start does not move the projection back.
  const PathReference back = tracker.reference(Pose2d{ 0.0, 0.0, 0.0 }, l);
  EXPECT_GE(tracker.progress(), last_progress);
  EXPECT_NEAR(back.remaining, 0.0, 1e-9);
  EXPECT_EQ(back.v, 0.0);
}

// At the corner of the L: a turn in place towards the new heading until the robot faces it,
// then the reference goes on along the second leg.
TEST(PathTracker, TurnInPlaceNamesTheNewHeading)
{
  const VelocityLimits l;
  PathTracker tracker;
  tracker.setPath(lPath());
  PathReference ref = tracker.reference(Pose2d{ 1.0, 0.0, 0.0 }, l);
  EXPECT_FALSE(ref.turn_in_place);
  EXPECT_NEAR(ref.pose.x, 1.05, 1e-9);
  EXPECT_NEAR(ref.v, 0.4, 1e-9);
  EXPECT_NEAR(ref.remaining, 3.5 - 1.05, 1e-9);
  ref = tracker.reference(Pose2d{ 1.97, 0.0, 0.0 }, l);
  EXPECT_FALSE(ref.turn_in_place);
  EXPECT_NEAR(ref.pose.x, 2.0, 1e-9) << "the reference stops at the corner";
  EXPECT_EQ(ref.v, 0.0);
  ref = tracker.reference(Pose2d{ 1.995, 0.001, 0.0 }, l);
  EXPECT_TRUE(ref.turn_in_place);
  EXPECT_NEAR(ref.pose.yaw, 0.5 * kPi, 1e-12);
  EXPECT_NEAR(ref.pose.x, 2.0, 1e-12);
  EXPECT_NEAR(ref.pose.y, 0.0, 1e-12);
  EXPECT_EQ(ref.v, 0.0);
  EXPECT_EQ(ref.w, 0.0);
  ref = tracker.reference(Pose2d{ 1.995, 0.001, 0.8 }, l);  // half way round
  EXPECT_TRUE(ref.turn_in_place);
  ref = tracker.reference(Pose2d{ 1.999, 0.001, 0.5 * kPi - 0.005 }, l);  // facing north
  EXPECT_FALSE(ref.turn_in_place);
  EXPECT_NEAR(ref.pose.x, 2.0, 1e-9);
  EXPECT_NEAR(ref.pose.y, 0.051, 1e-3);
  EXPECT_NEAR(ref.pose.yaw, 0.5 * kPi, 1e-12);
  EXPECT_GT(ref.v, 0.0);
  EXPECT_GE(tracker.progress(), 2.0);
}
