#pragma once
//! @file base_supervisor.h
//! @brief The base controller's safety logic, ROS-free: when to stop smoothly (stale reference,
//! stale odometry, stale or LOST localization, emergency stop), when to slow down (DEGRADED),
//! and the reason of each stop for /diagnostics and the navigator's feedback.
//! Times in s on one clock (ROS time in the nodelet, sim time in tests).

#include <string>

namespace ceiling_lamp_nav
{

//! @brief Timeouts and factors (config/navigation.yaml).
struct SupervisorParams
{
  double reference_timeout = 1.0;     //!< (s) navigator's reference older than this: stop
  double odom_timeout = 0.5;          //!< (s) odometry older than this: stop
  double localization_timeout = 1.5;  //!< (s) localization status/pose older than this: stop
  double degraded_speed_factor = 0.5; //!< speed limits times this while DEGRADED
};

//! @brief Localization state as LocalizationStatus carries it.
enum class LocState
{
  Ok = 0,
  Degraded = 1,
  Lost = 2,
  Unknown = 3  //!< nothing received yet
};

//! @brief What the supervisor knows at one instant.
struct SupervisorInputs
{
  double now = 0.0;
  double last_reference = -1e9;     //!< receive time of the last navigator reference
  double last_odom = -1e9;          //!< stamp of the last odometry
  double last_localization = -1e9;  //!< receive time of the last localization status
  LocState localization = LocState::Unknown;
  bool emergency_stop = false;      //!< latched by the emergency_stop topic
  bool goal_active = false;         //!< a reference with a path is being followed
};

//! @brief Why the base is stopped or slowed; None while driving normally.
enum class StopReason
{
  None,
  Idle,               //!< no active goal: holding still
  EmergencyStop,
  ReferenceStale,
  OdometryStale,
  LocalizationStale,
  LocalizationLost,
};
const char* toString(StopReason r);  //!< "none", "idle", "emergency_stop", "reference_stale", ...

//! @brief The decision: stop (decelerating at max_decel) or drive with the speed limits scaled.
struct SupervisorDecision
{
  bool stop = true;
  StopReason reason = StopReason::Idle;
  double speed_factor = 0.0;  //!< 1 normally, degraded_speed_factor while DEGRADED, 0 when stopping
  std::string message;        //!< human-readable, naming the ages and timeouts involved
};

//! @brief Priority: emergency stop, stale odometry, stale localization (or its state Unknown),
//! LOST, stale reference (only while a goal is active: without one no reference comes), idle;
//! otherwise drive (slowed while DEGRADED). An age is stale when now - stamp > timeout.
SupervisorDecision supervise(const SupervisorInputs& in, const SupervisorParams& params);

}  // namespace ceiling_lamp_nav
