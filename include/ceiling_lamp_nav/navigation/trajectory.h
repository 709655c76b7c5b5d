#pragma once
//! @file trajectory.h
//! @brief The paper's second navigation stage, hop by hop: the reference path from the robot's
//! current estimate past the next lamp, recomputed after every lamp correction, shaped so the
//! lamp crosses the image where the lens is best known, and around the map's obstacles
//! (doc/navigation.md#trajectory). ROS-free. Units: m, rad, m/s, map frame.

#include "ceiling_lamp_nav/geometry/pose2d.h"
#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/navigation/mission.h"
#include "ceiling_lamp_nav/navigation/speed_limit.h"

#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief One reference point: pose and the speed allowed there (m/s, >= 0).
struct TrajectoryPoint
{
  double x = 0.0, y = 0.0, yaw = 0.0;
  double speed = 0.0;  //!< upper bound: lamp speed limits, behaviour, the stop at the end
  int step = -1;       //!< index into Mission::steps this point belongs to
};

//! @brief The reference path handed to the base controller.
struct Trajectory
{
  std::vector<TrajectoryPoint> points;  //!< spaced <= point_spacing, first = the robot's position
  int next_lamp = -1;        //!< lamp index of the hop's target lamp (-1: none left before the goal)
  bool ends_at_goal = false; //!< the last point is the goal pose (speed 0 there)
  std::string warning;       //!< e.g. an obstacle that could not be passed with the clearance
};

//! @brief Hop planning options (config/navigation.yaml).
struct HopParams
{
  double lamp_lateral_offset = 0.0;  //!< (m) camera centre's offset from the lamp centre when passing, + left
  double point_spacing = 0.05;       //!< (m) between reference points
  double obstacle_clearance = 0.35;  //!< (m) robot half-width plus margin kept from every obstacle
  double corner_radius = 0.0;        //!< (m) 0: turn on the spot at nodes; > 0: arc of that radius
  double cruise_speed = 0.5;         //!< (m/s) along corridors
  double turn_speed_factor = 0.5;    //!< speed near a turn node = cruise * this
  double door_speed_factor = 0.5;    //!< speed on an EnterDoor step = cruise * this
  double approach_speed = 0.1;       //!< (m/s) within approach_distance of the goal
  double approach_distance = 1.0;    //!< (m)
  double max_lateral_shift = 1.0;    //!< (m) how far the path may leave the edge line for a lamp or obstacle
  int frames_per_lamp = 3;           //!< every lamp fully in view in at least this many images
};

//! @brief Where the robot is in its mission.
struct MissionProgress
{
  int step = 0;           //!< current index into Mission::steps
  int lamps_passed = 0;   //!< lamps of Mission::path.lamps passed so far (the next is this index)
};

//! @brief Computes the reference from the robot's estimated pose to the pass point of the next
//! lamp not yet passed and on along the mission to the pass point after it (or the goal), so the
//! controller never runs out of path before the next lamp correction recomputes it. The pass
//! point puts the camera centre (CameraView::cam_fwd, cam_left) abreast of the lamp at
//! lamp_lateral_offset from it, the robot's shift from the edge line clamped to
//! max_lateral_shift; a lamp that would not be fully in view there is passed at the feasible
//! offset nearest the edge line, or at the edge line when none is. The speed of each point is the
//! minimum of the behaviour's speed and lampSpeedLimit for every lamp whose visibility window
//! covers it (CameraView / ProcessingRate as measured now); the last point's speed is 0. Every
//! piece goes through avoidObstacles (detours at most max_lateral_shift from the mission's
//! path); when the way cannot be found the points stop short and `warning` says why.
Trajectory planHop(const MapQueries& q, const Mission& mission, const MissionProgress& progress,
                   const Pose2d& robot, const CameraView& camera, const ProcessingRate& rate,
                   const HopParams& params);

//! @brief Updates `progress` from the robot's pose: a lamp counts as passed once the robot is
//! abreast of it or beyond (along its step's edge), an edge step ends when its end node is
//! reached (within 0.1 m) or passed, a turn step when the heading is within 0.2 rad of the next
//! edge's or the robot is 0.3 m along it; Stop never ends. Returns true when something changed.
bool advanceProgress(const MapQueries& q, const Mission& mission, const Pose2d& robot, MissionProgress& progress);

//! @brief Obstacle-free shortest polyline from a to b around the map's obstacle polygons, each
//! grown by `clearance` (visibility graph over the grown polygons' vertices; each polygon's
//! convex hull is grown, its corners circumscribing the clearance disc, so the grown polygon
//! contains the whole clearance region; doc/navigation.md#obstacle-avoidance). Touching a grown outline is allowed. Returns {a, b} when
//! the straight segment is free; empty when b (or a) lies inside a grown obstacle or no way exists.
std::vector<std::pair<double, double>> avoidObstacles(const std::vector<MapObstacle>& obstacles, double clearance,
                                                      double ax, double ay, double bx, double by);

//! @brief Distance (m) from (x, y) to the nearest obstacle polygon, 0 inside one; infinity when
//! there is none.
double distanceToObstacles(const std::vector<MapObstacle>& obstacles, double x, double y);

}  // namespace ceiling_lamp_nav
