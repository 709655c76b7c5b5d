#include "ceiling_lamp_nav/navigation/navigation_params.h"

#include <string>

namespace ceiling_lamp_nav
{

namespace
{
using C = NavigationParams;

ParamSpec rosOnly(ParamSpec s)
{
  s.ros_only = true;
  return s;
}

const ParamRange kNonNegative = ParamRange::atLeast(0.0);
const ParamRange kPositive = ParamRange::above(0.0);
const ParamRange kFactor = ParamRange{ 0.0, 1.0, true, false };  // (0, 1]
constexpr double kPi = 3.14159265358979323846;

void addMissionAndHop(ParamTable<C>& t)
{
  t.section("Mission on the topological map")
      .add(paramSpec("node_radius", "m", "a robot this close to a node starts its mission at that node, else on the nearest edge", kPositive),
           [](C& c) -> double& { return c.mission.node_radius; })
      .add(paramSpec("turn_threshold", "rad", "smaller heading changes at a node are not a turn", ParamRange::closed(0.0, kPi)),
           [](C& c) -> double& { return c.mission.turn_threshold; });
  t.section("Hop-by-hop trajectory (paper IV: from lamp to lamp)")
      .add(paramSpec("lamp_lateral_offset", "m", "camera centre's offset from the lamp centre when passing under it, + left"),
           [](C& c) -> double& { return c.hop.lamp_lateral_offset; })
      .add(paramSpec("point_spacing", "m", "between the reference points sent to the base controller", ParamRange::closed(0.005, 1.0)),
           [](C& c) -> double& { return c.hop.point_spacing; })
      .add(paramSpec("obstacle_clearance", "m", "robot half-width plus margin kept from every map obstacle", kNonNegative),
           [](C& c) -> double& { return c.hop.obstacle_clearance; })
      .add(paramSpec("corner_radius", "m", "0: turn on the spot at nodes; > 0: an arc of this radius", kNonNegative),
           [](C& c) -> double& { return c.hop.corner_radius; })
      .add(paramSpec("cruise_speed", "m/s", "speed along corridors (the lamp speed limit and max_v may lower it)", kPositive),
           [](C& c) -> double& { return c.hop.cruise_speed; })
      .add(paramSpec("turn_speed_factor", "1", "speed near a turn node = cruise_speed times this", kFactor),
           [](C& c) -> double& { return c.hop.turn_speed_factor; })
      .add(paramSpec("door_speed_factor", "1", "speed on an EnterDoor step = cruise_speed times this", kFactor),
           [](C& c) -> double& { return c.hop.door_speed_factor; })
      .add(paramSpec("approach_speed", "m/s", "speed within approach_distance of the goal", kPositive),
           [](C& c) -> double& { return c.hop.approach_speed; })
      .add(paramSpec("approach_distance", "m", "from this close to the goal: approach_speed and high_resolution", kNonNegative),
           [](C& c) -> double& { return c.hop.approach_distance; })
      .add(paramSpec("max_lateral_shift", "m", "how far the path may leave the edge line for a lamp or an obstacle", kNonNegative),
           [](C& c) -> double& { return c.hop.max_lateral_shift; })
      .add(paramSpec("frames_per_lamp", "count", "speed limit: every lamp on the way fully in view in at least this many processed images", ParamRange::closed(1, 50)),
           [](C& c) -> int& { return c.hop.frames_per_lamp; });
}

void addLimitsAndGains(ParamTable<C>& t)
{
  t.section("Velocity limits of the base (applied last to every command)")
      .add(paramSpec("max_v", "m/s", "forward speed", kPositive), [](C& c) -> double& { return c.limits.max_v; })
      .add(paramSpec("max_reverse_v", "m/s", "backward speed (0: never backwards)", kNonNegative),
           [](C& c) -> double& { return c.limits.max_reverse_v; })
      .add(paramSpec("max_w", "rad/s", "yaw rate", kPositive), [](C& c) -> double& { return c.limits.max_w; })
      .add(paramSpec("max_accel", "m/s^2", "speeding up", kPositive), [](C& c) -> double& { return c.limits.max_accel; })
      .add(paramSpec("max_decel", "m/s^2", "slowing down: the smooth stop and the stop profile at the path's end", kPositive),
           [](C& c) -> double& { return c.limits.max_decel; })
      .add(paramSpec("max_w_accel", "rad/s^2", "yaw acceleration", kPositive), [](C& c) -> double& { return c.limits.max_w_accel; });
  t.section("Trajectory tracking (Kanayama et al. 1990): v = v_r cos(e_th) + kx e_x, w = w_r + v_r (ky e_y + kth sin(e_th))")
      .add(paramSpec("tracking_kx", "1/s", "gain on the error along the robot's heading", kPositive),
           [](C& c) -> double& { return c.tracking.kx; })
      .add(paramSpec("tracking_ky", "1/m^2", "gain on the lateral error", kPositive), [](C& c) -> double& { return c.tracking.ky; })
      .add(paramSpec("tracking_kth", "1/m", "gain on the heading error", kPositive), [](C& c) -> double& { return c.tracking.kth; });
  t.section("Posture stabilisation for the final approach (Aicardi et al. 1995)")
      .add(paramSpec("posture_gamma", "1/s", "v = gamma cos(alpha) rho", kPositive), [](C& c) -> double& { return c.posture.gamma; })
      .add(paramSpec("posture_k", "1/s", "w = k alpha + gamma cos(alpha) sin(alpha) / alpha (alpha + h theta)", kPositive),
           [](C& c) -> double& { return c.posture.k; })
      .add(paramSpec("posture_h", "1", "weight of the goal-heading error theta", kPositive), [](C& c) -> double& { return c.posture.h; })
      .add(paramSpec("posture_rho_done", "m", "closer than this the position is reached and only the heading is turned (below position_tolerance)", kPositive),
           [](C& c) -> double& { return c.posture.rho_done; })
      .add(paramSpec("posture_yaw_gain", "1/s", "gain of that last rotation on the spot", kPositive),
           [](C& c) -> double& { return c.posture.yaw_gain; });
}

void addSupervisorAndGoal(ParamTable<C>& t)
{
  t.section("Base supervisor: smooth stops and slow-down")
      .add(paramSpec("reference_timeout", "s", "the navigator's reference older than this during a goal: stop", kPositive),
           [](C& c) -> double& { return c.supervisor.reference_timeout; })
      .add(paramSpec("odom_timeout", "s", "odometry older than this: stop", kPositive),
           [](C& c) -> double& { return c.supervisor.odom_timeout; })
      .add(paramSpec("localization_timeout", "s", "localization status older than this: stop", kPositive),
           [](C& c) -> double& { return c.supervisor.localization_timeout; })
      .add(paramSpec("degraded_speed_factor", "1", "speed limits times this while the localization is DEGRADED", kFactor),
           [](C& c) -> double& { return c.supervisor.degraded_speed_factor; });
  t.section("Goal and arrival")
      .add(paramSpec("position_tolerance", "m", "arrived when the estimate is this close to the goal ...", kPositive),
           [](C& c) -> double& { return c.position_tolerance; })
      .add(paramSpec("yaw_tolerance", "rad", "... and this well aligned ...", kPositive), [](C& c) -> double& { return c.yaw_tolerance; })
      .add(paramSpec("stopped_speed", "m/s", "... and the base slower than this (and 0.01 rad/s)", kPositive),
           [](C& c) -> double& { return c.stopped_speed; })
      .add(paramSpec("fine_approach_distance", "m", "this close to the goal: posture stabilisation instead of path tracking (at most approach_distance)", kNonNegative),
           [](C& c) -> double& { return c.fine_approach_distance; })
      .add(paramSpec("replan_distance", "m", "farther than this off the planned path (initialpose, kidnap): plan again", kPositive),
           [](C& c) -> double& { return c.replan_distance; })
      .add(paramSpec("lost_abort_time", "s", "LOST (or not localized) longer than this during a goal: abort it", kPositive),
           [](C& c) -> double& { return c.lost_abort_time; })
      .add(paramSpec("goal_timeout", "s", "a goal taking longer is aborted", kPositive), [](C& c) -> double& { return c.goal_timeout; })
      .add(paramSpec("low_resolution", "mode", "camera/set_resolution mode while travelling"),
           [](C& c) -> std::string& { return c.low_resolution; })
      .add(paramSpec("high_resolution", "mode", "camera/set_resolution mode within approach_distance of the goal"),
           [](C& c) -> std::string& { return c.high_resolution; })
      .add(paramSpec("resolution_timeout", "s", "waiting for camera/set_resolution, then warn and go on", kNonNegative),
           [](C& c) -> double& { return c.resolution_timeout; })
      .add(paramSpec("default_frame_rate", "Hz", "speed limit: processed image rate assumed until it is measured", kPositive),
           [](C& c) -> double& { return c.default_frame_rate; })
      .add(paramSpec("default_processing_delay", "s", "speed limit: image-to-lamps delay assumed until it is measured", kNonNegative),
           [](C& c) -> double& { return c.default_processing_delay; })
      .add(paramSpec("goal_node_max_distance", "m", "a 2D Nav Goal farther than this from every node with a yaw is refused", kPositive),
           [](C& c) -> double& { return c.goal_node_max_distance; });
}

void addRos(ParamTable<C>& t)
{
  t.section("Rates, map and frames")
      .add(rosOnly(paramSpec("controller_rate", "Hz", "cmd_vel rate while a goal is active (the contract asks >= 10)", ParamRange::atLeast(10.0))),
           [](C& c) -> double& { return c.controller_rate; })
      .add(rosOnly(paramSpec("navigator_rate", "Hz", "progress, path and reference updates", kPositive)),
           [](C& c) -> double& { return c.navigator_rate; })
      .add(rosOnly(paramSpec("feedback_rate", "Hz", "action feedback", kPositive)), [](C& c) -> double& { return c.feedback_rate; })
      .add(rosOnly(paramSpec("map_file", "path", "the topological map (the localization's, maps/*.yaml)")),
           [](C& c) -> std::string& { return c.map_file; })
      .add(rosOnly(paramSpec("map_frame", "frame", "fixed frame of the map and of the path")), [](C& c) -> std::string& { return c.map_frame; })
      .add(rosOnly(paramSpec("base_frame", "frame", "robot frame")), [](C& c) -> std::string& { return c.base_frame; });
}

void crossChecks(const C& c, std::vector<ParamProblem>& out)
{
  if (c.posture.rho_done >= c.position_tolerance)
    out.push_back({ "posture_rho_done", "must be below position_tolerance (" + formatParamValue(c.position_tolerance) + ")" });
  if (c.fine_approach_distance > c.hop.approach_distance)
    out.push_back({ "fine_approach_distance",
                    "must not be above approach_distance (" + formatParamValue(c.hop.approach_distance) + ")" });
  if (c.hop.cruise_speed > c.limits.max_v)
    out.push_back({ "cruise_speed", "must not be above max_v (" + formatParamValue(c.limits.max_v) + ")" });
  if (c.hop.approach_speed > c.hop.cruise_speed)
    out.push_back({ "approach_speed", "must not be above cruise_speed (" + formatParamValue(c.hop.cruise_speed) + ")" });
  if (c.low_resolution.empty() || c.high_resolution.empty())
    out.push_back({ c.low_resolution.empty() ? "low_resolution" : "high_resolution", "must name a camera mode" });
}

ParamTable<C> makeTable()
{
  ParamTable<C> t;
  addMissionAndHop(t);
  addLimitsAndGains(t);
  addSupervisorAndGoal(t);
  addRos(t);
  t.check(crossChecks);
  return t;
}
}  // namespace

const ParamTable<NavigationParams>& navigationParamTable()
{
  static const ParamTable<NavigationParams> table = makeTable();
  return table;
}

NavigationParams loadNavigationParams(const std::string& path, YamlProblems& problems)
{
  return navigationParamTable().loadFile(path, problems);
}

}  // namespace ceiling_lamp_nav
