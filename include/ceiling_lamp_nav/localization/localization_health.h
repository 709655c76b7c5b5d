#pragma once
//! @file localization_health.h
//! @brief OK / DEGRADED / LOST with a reason (ROS-free): what `localization/status` says about
//! the estimate. One state machine with hysteresis (doc/localization.md#health is its
//! specification):
//!  - OK: the pose is trustworthy, including the ordinary stretches between lamps.
//!  - DEGRADED: the position uncertainty exceeds `degraded_sigma`, or lamps expected in view have
//!    not been matched for `degraded_distance` m, or the lamps in view contradicted the pose in
//!    `degraded_gate_failures` (>= 2) consecutive images, or they failed the gate (by less, or were
//!    ambiguous) in `lost_gate_failures` consecutive images: not confirmed for that long.
//!  - LOST: the pose cannot be trusted: uncertainty above `lost_sigma`, `lost_distance` m without
//!    a match while lamps are expected, or `lost_gate_failures` consecutive images in which the
//!    lamps contradicted the pose. Entering it is reported so that the estimator inflates its
//!    covariance.
//!  An image contradicts the pose when no lamp corrected it, a usable lamp failed the gate, none
//!  was ambiguous (two map lamps explain an ambiguous lamp: it agrees with the pose) and every
//!  usable lamp that failed lies at least `gate_min_offset` m from the nearest map lamp where the
//!  pose puts it. A smaller disagreement says the covariance is overconfident, not that the pose
//!  is wrong: such lamps count as expected and unmatched (the distance rule), not as evidence of
//!  a wrong pose.
//!  Worsening is immediate; improving needs evidence and dwell: DEGRADED -> OK only after
//!  `recover_images` consecutive images with a matched lamp, every DEGRADED condition clear with
//!  the uncertainty below `recover_sigma`, and at least `min_dwell` s in DEGRADED. LOST ->
//!  DEGRADED on the first image with a matched lamp (re-acquired in the wider gate), never straight
//!  to OK. Each change records its reason. A single failed gate changes nothing. Units: m, s.

#include <cstdint>
#include <limits>
#include <string>

namespace ceiling_lamp_nav
{

//! @brief Values of LocalizationStatus.state.
enum class LocalizationState : uint8_t
{
  Ok = 0,
  Degraded = 1,
  Lost = 2,
};
const char* toString(LocalizationState s);

struct HealthParams
{
  double degraded_distance = 3.0;  //!< (m) travelled with lamps expected in view and none matched -> DEGRADED
  double lost_distance = 8.0;      //!< (m) same -> LOST
  int degraded_gate_failures = 3;  //!< consecutive images whose usable lamps all fail the gate -> DEGRADED (>= 2)
  int lost_gate_failures = 10;     //!< ... -> LOST; also failures by less than gate_min_offset -> DEGRADED
  double gate_min_offset = 0.03;   //!< (m) a failed lamp contradicts the pose only this far from the nearest map lamp
  double degraded_sigma = 0.10;    //!< (m) position 1-sigma (largest axis) above this -> DEGRADED
  double recover_sigma = 0.07;     //!< (m) DEGRADED -> OK needs the position 1-sigma below this (<= degraded_sigma)
  double lost_sigma = 0.60;        //!< (m) ... -> LOST
  int recover_images = 3;          //!< consecutive images with a matched lamp needed to leave DEGRADED
  double min_dwell = 1.0;          //!< (s) a state is held at least this long before it may improve
};

//! @brief The evidence of one processed image.
struct HealthEvidence
{
  double t = 0.0;          //!< (s) the image's stamp
  double dt = 0.0;         //!< (s) since the previous processed image
  double distance = 0.0;   //!< (m) driven since the previous processed image
  int expected = 0;        //!< map lamps predicted in view
  int used_full = 0;       //!< whole lamps that corrected the pose
  int used_partial = 0;    //!< partial (recovered) lamps that corrected the pose
  int gate_failures = 0;   //!< lamps that could have corrected the pose but failed the gate
  int ambiguous = 0;       //!< lamps that could have corrected the pose but two map lamps passed the gate
  //! (m) of the lamps counted in gate_failures, the smallest distance between where the pose puts
  //! one and the nearest map lamp (infinite: not known, every failure contradicts the pose)
  double gate_offset = std::numeric_limits<double>::infinity();
  double position_sigma = 0.0;  //!< (m) largest position 1-sigma after the update
};

//! @brief One state change.
struct HealthChange
{
  double t = 0.0;
  LocalizationState from = LocalizationState::Ok, to = LocalizationState::Ok;
  std::string reason;  //!< why (for a change to OK: what cleared)
};

class LocalizationHealth
{
public:
  explicit LocalizationHealth(const HealthParams& params = {}) : params_(params) {}
  void setParams(const HealthParams& params) { params_ = params; }

  //! @brief Back to OK at time t (a new initial pose). Not counted as a change.
  void reset(double t);
  //! @brief Updates the state from one image. @return true when the state just became LOST.
  bool update(const HealthEvidence& e);
  //! @brief LOST at `t` for `reason` (global localization: the pose is not known); while LOST
  //! already, only the reason is refreshed.
  void forceLost(double t, const std::string& reason);
  //! @brief A pose found again (global localization committed at `t`): DEGRADED, confirmed to
  //! OK by the ordinary rule (recover_images matched images, dwell, uncertainty).
  void relocalized(double t, const std::string& reason);

  LocalizationState state() const { return state_; }
  //! @brief Why the state is not OK (empty when OK).
  const std::string& reason() const { return reason_; }
  //! @brief (s) stamp of the last image in which a lamp corrected the pose.
  double lastMatchTime() const { return last_match_t_; }
  //! @brief State changes since construction (resets not counted), and the last one.
  uint64_t changes() const { return changes_; }
  const HealthChange& lastChange() const { return last_change_; }

private:
  //! @brief Why the state should be LOST now (empty: no reason).
  std::string lostReason(double sigma) const;
  //! @brief Why the state should be DEGRADED now (empty: none).
  std::string degradedReason(double sigma) const;
  void accumulate(const HealthEvidence& e);
  //! @brief "lamps in view failed the gate by at least ... m in `images` consecutive images".
  std::string contradiction(int images) const;
  void change(double t, LocalizationState to, const std::string& reason);

  HealthParams params_;
  LocalizationState state_ = LocalizationState::Ok;
  std::string reason_;
  double last_match_t_ = 0.0;
  double since_ = 0.0;  // stamp of the last change
  double dist_unmatched_expected_ = 0.0;
  int gate_failure_streak_ = 0;   // consecutive images that contradicted the pose
  int unconfirmed_streak_ = 0;    // consecutive images whose usable lamps all failed the gate or were ambiguous
  double streak_offset_ = 0.0;    // (m) smallest gate_offset over the contradicting streak
  int match_streak_ = 0;
  uint64_t changes_ = 0;
  HealthChange last_change_;
};

}  // namespace ceiling_lamp_nav
