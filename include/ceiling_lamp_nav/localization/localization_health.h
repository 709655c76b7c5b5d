#pragma once
//! @file localization_health.h
//! @brief OK / DEGRADED / LOST with a reason (ROS-free): what `localization/status` says about
//! the estimate. Evidence per processed image: whether a lamp corrected the pose, whether lamps
//! were expected in view, whether the lamps that could correct the pose failed the gate or were
//! ambiguous, the distance and time driven, the position uncertainty. LOST is sticky until a lamp
//! matches again; entering it is reported so that the estimator inflates its covariance (never a
//! confident wrong pose). Units: m, s.

#include <cstdint>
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
  double degraded_distance = 1.5;  //!< (m) travelled with lamps expected in view and none matched -> DEGRADED
  double lost_distance = 5.0;      //!< (m) same -> LOST
  double degraded_time = 5.0;      //!< (s) without a matched lamp while lamps are expected -> DEGRADED
  int degraded_gate_failures = 1;  //!< consecutive images whose in-view lamps all fail the gate -> DEGRADED
  int lost_gate_failures = 5;      //!< ... -> LOST
  double degraded_sigma = 0.10;    //!< (m) position 1-sigma (largest axis) above this -> DEGRADED
  double lost_sigma = 0.60;        //!< (m) ... -> LOST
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
  int gate_failures = 0;   //!< lamps that could have corrected the pose but failed the gate or were ambiguous
  double position_sigma = 0.0;  //!< (m) largest position 1-sigma after the update
};

class LocalizationHealth
{
public:
  explicit LocalizationHealth(const HealthParams& params = {}) : params_(params) {}
  void setParams(const HealthParams& params) { params_ = params; }

  //! @brief Back to OK at time t (a new initial pose).
  void reset(double t);
  //! @brief Updates the state from one image. @return true when the state just became LOST.
  bool update(const HealthEvidence& e);

  LocalizationState state() const { return state_; }
  const std::string& reason() const { return reason_; }
  //! @brief (s) stamp of the last image in which a lamp corrected the pose.
  double lastMatchTime() const { return last_match_t_; }

private:
  //! @brief Why the state should be LOST now (empty: no reason).
  std::string lostReason(double sigma) const;
  //! @brief Why the state should be DEGRADED now (empty: OK).
  std::string degradedReason(const HealthEvidence& e) const;

  HealthParams params_;
  LocalizationState state_ = LocalizationState::Ok;
  std::string reason_;
  double last_match_t_ = 0.0;
  double dist_unmatched_expected_ = 0.0;
  double time_unmatched_expected_ = 0.0;
  int gate_failure_streak_ = 0;
};

}  // namespace ceiling_lamp_nav
