#pragma once
//! @file run_score.h
//! @brief Scoring of a localization run against ground truth, ROS-free.
//!
//! Inputs are plain structs so that they can be filled from a bag (see
//! ceiling_lamp_nav/bag/bag_trajectories.h) or from messages collected live by a test node.
//! Units: metres, radians, seconds, pixels. All errors are estimate minus truth.
//!
//! Conventions (also in the README):
//! - Truth is interpolated at each estimate stamp (linear in x, y; shortest-arc on yaw, which is
//!   slerp for a planar rotation). Estimates outside the truth's time span, or between two truth
//!   samples further apart than ScoreOptions::max_truth_gap, are not matched and are counted.
//! - Per-axis statistics in the paper's Table I layout: min and max of the absolute error, mean
//!   and standard deviation (sample, N-1) of the signed error; also RMSE and the 95th percentile of
//!   the absolute error. Percentiles interpolate linearly between order statistics.
//! - Map-frame axes x, y; robot-frame axes along-track (the truth's heading) and cross-track (to
//!   its left); yaw wrapped into (-pi, pi].
//! - Relative pose error: for every matched estimate i, the first later estimate j whose truth
//!   path length from i reaches the segment length d; the error of the relative motion
//!   (T_i^-1 T_j)^-1 (E_i^-1 E_j) as translation % of the travelled truth path and deg/m.
//! - NEES: e^T P^-1 e with e = (dx, dy, dyaw) and P the estimate's covariance, averaged over the
//!   samples with a usable covariance (positive definite; singular or missing ones are counted and
//!   skipped); consistent when the average lies within the two-sided chi-square bounds of
//!   averageNeesBounds(N, 3, confidence).

#include "ceiling_lamp_nav/geometry/angles.h"

#include <Eigen/Core>

#include <cstddef>
#include <iosfwd>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief One pose of a trajectory: time (s), position (m) and heading (rad) in the map frame.
struct StampedPose2d
{
  double t = 0.0;
  double x = 0.0, y = 0.0, yaw = 0.0;
  bool has_covariance = false;
  //! Covariance of (x, y, yaw) (m^2, m*rad, rad^2); used when has_covariance.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};
using Trajectory2d = std::vector<StampedPose2d>;

//! @brief One lamp of one image: its map id (empty when unlabelled) and its centre in undistorted
//! pixels (NaN when unknown).
struct ImageLamp
{
  std::string id;
  double u = std::numeric_limits<double>::quiet_NaN();
  double v = std::numeric_limits<double>::quiet_NaN();
};

//! @brief All lamps of one image (time of the image, s).
struct ImageLamps
{
  double t = 0.0;
  std::vector<ImageLamp> lamps;
};

//! @brief The localization state (localization/status: "OK", "DEGRADED", "LOST") from one time
//! (s) on.
struct StampedState
{
  double t = 0.0;
  std::string state;
};

//! @brief Everything a run is scored on.
struct RunData
{
  Trajectory2d truth;                   //!< ground_truth/pose
  Trajectory2d estimate;                //!< localization/pose
  std::vector<ImageLamps> lamps;        //!< lamps (labelled by localization), one per image
  std::vector<ImageLamps> truth_lamps;  //!< ground_truth/lamps: true ids (and u, v) in view, may be empty
  std::vector<StampedState> states;     //!< localization state per estimate or status message, may be empty
};

struct ScoreOptions
{
  double max_truth_gap = 0.5;                  //!< (s) longest truth gap interpolated across
  std::vector<double> rpe_segments{1.0, 5.0};  //!< (m) segment lengths of the relative pose error
  double lamp_stamp_tolerance = 1e-4;          //!< (s) an image's truth is the one this close in time
  double lamp_match_px = 25.0;                 //!< (px) a detection and a true lamp further apart are not the same lamp
  double nees_confidence = 0.95;               //!< two-sided confidence of the NEES bounds
};

//! @brief Statistics of one error component (see the file comment for the conventions).
struct AxisStats
{
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();  //!< no sample
  std::size_t n = 0;
  double min_abs = kNone, max_abs = kNone;  //!< of |e|
  double mean = kNone, std = kNone;         //!< of signed e (sample standard deviation)
  double rmse = kNone, p95_abs = kNone;
};

//! @brief Relative pose error over segments of one length.
struct RpeStats
{
  double segment = 0.0;  //!< (m)
  std::size_t n = 0;     //!< segments evaluated
  double trans_mean_pct = 0.0, trans_rmse_pct = 0.0, trans_max_pct = 0.0;  //!< % of the path
  double rot_mean_deg_per_m = 0.0, rot_max_deg_per_m = 0.0;
};

struct NeesStats
{
  std::size_t n = 0;                     //!< samples used
  std::size_t n_singular = 0;            //!< covariance not positive definite (or not finite): skipped
  std::size_t n_without_covariance = 0;  //!< has_covariance false: skipped
  double average = AxisStats::kNone, max = AxisStats::kNone;
  double lower = AxisStats::kNone, upper = AxisStats::kNone;  //!< bounds of the average for n samples
  bool consistent = false;          //!< n > 0 and lower <= average <= upper
  //! Integrated autocorrelation time of the NEES series (>= 1, samples): the errors of one run are
  //! correlated over many frames (a lamp is seen in dozens of them), so n samples carry the
  //! information of only n / tau independent ones.
  double autocorrelation_time = AxisStats::kNone;
  double effective_n = AxisStats::kNone;  //!< n / autocorrelation_time
  //! Bounds of the average for effective_n samples, and whether the average is inside them: the
  //! consistency test of a single run (the bounds for n assume independent samples).
  double lower_effective = AxisStats::kNone, upper_effective = AxisStats::kNone;
  bool consistent_effective = false;
};

//! @brief Integrated autocorrelation time tau = 1 + 2 sum_k rho_k of a series, with Sokal's
//! automatic window (the sum stops at the first lag k >= 5 tau(k)); 1 for fewer than 4 samples
//! or a constant series.
double integratedAutocorrelationTime(const std::vector<double>& series);

struct TrajectoryScore
{
  std::size_t n_estimate = 0, n_truth = 0;
  std::size_t n_matched = 0, n_unmatched = 0;  //!< estimates with / without interpolated truth
  double duration = 0.0;                       //!< (s) from the first to the last matched estimate
  double path_length = 0.0;                    //!< (m) truth path over the matched estimates
  AxisStats position;                          //!< Euclidean position error (min/max/mean of the norm)
  AxisStats x, y, along, cross;                //!< (m)
  AxisStats yaw;                               //!< (rad)
  std::vector<RpeStats> rpe;
  NeesStats nees;
};

struct LampScore
{
  bool has_truth = false;                //!< truth lamps were given
  bool has_pixel_truth = false;          //!< they had u, v: detections paired by pixel distance
  std::size_t images = 0;                //!< images with labelled-lamp messages
  std::size_t images_without_truth = 0;  //!< no truth image at that stamp (has_truth only)
  std::size_t truth_images_without_output = 0;  //!< truth images (with lamps in view) no labelled message came for
  std::size_t detections = 0;            //!< lamps in the labelled messages
  std::size_t labelled = 0;              //!< with a non-empty id
  std::size_t right = 0;                 //!< id equals the true lamp's
  std::size_t wrong = 0;                 //!< id differs from the true lamp's, or a non-lamp got an id
  std::size_t not_labelled = 0;          //!< a true lamp detected but left without id
  std::size_t false_detections = 0;      //!< detections that are no true lamp (labelled ones count as wrong too)
  std::size_t missed = 0;                //!< true lamps in view that were not detected
  std::size_t pixel_pairs = 0;           //!< detection-truth pairs with pixel positions
  double pixel_error_mean = AxisStats::kNone, pixel_error_max = AxisStats::kNone;  //!< (px) of the lamp centres
  std::vector<std::string> wrong_examples;               //!< the first few wrong labels, described
};

//! @brief How often the localization state changed: every change between OK, DEGRADED and LOST
//! counts (a flicker OK -> DEGRADED -> OK is two).
struct StateScore
{
  bool has_states = false;  //!< states were given
  std::size_t samples = 0;  //!< state samples
  std::size_t changes = 0;  //!< samples whose state differs from the previous one's
  double duration = 0.0;    //!< (s) from the first to the last sample
  double changes_per_minute = AxisStats::kNone;  //!< changes / duration (NaN without a duration)
  std::size_t ok = 0, degraded = 0, lost = 0;    //!< samples in each state
};

//! @brief Counts the changes of `states` (sorted by time inside, a copy).
StateScore scoreStates(const std::vector<StampedState>& states);

struct RunScore
{
  TrajectoryScore trajectory;
  LampScore lamps;
  StateScore states;
};

//! @brief Golden bounds; unset ones are not checked. Angles in rad, distances in m.
struct ScoreBounds
{
  std::optional<double> max_rmse, max_p95, max_error;        //!< position (m)
  std::optional<double> max_abs_x, max_abs_y;                //!< map-frame axes (m)
  std::optional<double> max_yaw_error, max_yaw_rmse;         //!< (rad)
  std::optional<double> max_rpe_trans_pct;                   //!< mean translation RPE, every segment length (%)
  std::optional<std::size_t> max_wrong_labels;               //!< count
  std::optional<std::size_t> max_not_labelled;               //!< count
  std::optional<double> max_pixel_error;                     //!< mean lamp-centre error (px)
  std::optional<std::size_t> min_matched;                    //!< matched estimates
  std::optional<double> max_unmatched_fraction;              //!< unmatched / estimates
  bool require_nees_consistent = false;                      //!< average NEES within its bounds for the effective sample count
  std::optional<double> max_nees;                            //!< average NEES upper bound
  std::optional<std::size_t> max_state_changes;              //!< localization state changes (count)
  std::optional<double> max_state_changes_per_minute;        //!< localization state changes per minute
};

//! @brief Percentile p in [0, 100] of `values` with linear interpolation between order statistics
//! (as numpy's default); NaN for an empty vector.
double percentile(std::vector<double> values, double p);

//! @brief Statistics of signed errors (see the file comment).
AxisStats axisStats(const std::vector<double>& signed_errors);

//! @brief Truth at time t: linear in x, y, shortest arc in yaw between the bracketing samples of
//! `truth` (sorted by t). False outside its span or across a gap longer than max_gap (s). An exact
//! stamp match is always accepted.
bool interpolatePose(const Trajectory2d& truth, double t, double max_gap, StampedPose2d& out);

//! @brief Scores the estimate against the truth; both are sorted by time inside (copies).
TrajectoryScore scoreTrajectory(const Trajectory2d& estimate, const Trajectory2d& truth, const ScoreOptions& options = {});

//! @brief Counts right / wrong / missing labels and measures the lamp-centre error. Each
//! labelled image is paired with the truth image of the same stamp (within lamp_stamp_tolerance).
//! With pixel truth, detections are paired with true lamps by pixel distance (greedy, closest
//! first, within lamp_match_px); without it (NaN u, v) by id: a labelled id among the true ids
//! is right, another id is wrong, an empty id is not labelled.
LampScore scoreLamps(const std::vector<ImageLamps>& labelled, const std::vector<ImageLamps>& truth,
                     const ScoreOptions& options = {});

RunScore scoreRun(const RunData& data, const ScoreOptions& options = {});

//! @brief One message per violated bound, naming it, the measured value and the bound
//! ("max_rmse: position RMSE 0.0123 m > 0.0100 m"); empty when all bounds hold.
std::vector<std::string> checkBounds(const RunScore& score, const ScoreBounds& bounds);

//! @brief Human-readable report, every line starting with "[score] ".
std::string formatReport(const RunScore& score);

//! @brief The score as one JSON object (violations listed under "violations").
std::string toJson(const RunScore& score, const std::vector<std::string>& violations = {});

//! @brief One TUM trajectory line: "timestamp tx ty tz qx qy qz qw" (z = 0, rotation about z).
std::string tumLine(const StampedPose2d& pose);

//! @brief Writes a TUM trajectory file body (a "# timestamp tx ty tz qx qy qz qw" comment line,
//! then one line per pose) for evo (`evo_ape tum truth.tum estimate.tum`).
void writeTum(std::ostream& out, const Trajectory2d& trajectory);

}  // namespace ceiling_lamp_nav
