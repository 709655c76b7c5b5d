#pragma once
//! @file lamp_localizer.h
//! @brief The localization estimator (ROS-free): base_link pose in the map from wheel odometry
//! and ceiling lamps that all look alike. Units: seconds, metres, radians.
//!
//! How it works (see doc/localization.md):
//!  - State: pose (x, y, yaw) of base_link in the map, augmented with three systematic odometry
//!    errors (heading drift per metre driven, distance scale error, rotation scale error), with
//!    the 6x6 covariance, held at the stamp of the last processed image together with the
//!    odom-frame pose at that stamp. Lamps seen in a row make the drift observable, so a stretch
//!    without lamps (a dark one) is bridged by odometry corrected for its own drift.
//!  - Prediction: the odometry increments between two image stamps (from an OdometryBuffer, so each
//!    image is paired with the odometry at its own stamp, however late it arrives) are integrated
//!    step by step, with process noise whose variance grows linearly with distance and rotation
//!    (a random walk, independent of the odometry rate): along and across the direction of travel
//!    separately (wheel slip lengthens or shortens the distance driven; a sideways error builds up
//!    through the heading), and in yaw per metre driven and per radian turned.
//!  - Measurement: each lamp gives its centre and long axis in base_link (lamp_geometry.h);
//!    h(x) = R(yaw)^T (p_lamp - p_robot), axis = lamp_yaw - yaw (mod pi).
//!  - Association: LampAssociator (lamp_association.h), by predicted position, never by counting.
//!  - Correction: `filter` (iterated EKF, all matched lamps of an image in one stacked update,
//!    Joseph form) or the paper's `reset` (pose set to the one derived from the most reliable lamp
//!    whose reliability exceeds a threshold, covariance set to that measurement's).
//!  - map->odom = pose(t_image) ⊕ odom(t_image)^-1, so later odometry carries the correction forward.
//!  - Health: LocalizationHealth (localization_health.h): OK / DEGRADED / LOST with a reason;
//!    entering LOST inflates the covariance; re-acquisition uses a wider gate and only
//!    unambiguous matches.
//!  - An image older than the last processed one is not used for correction (its lamps are
//!    labelled from the pose predicted at its stamp, counted in `out_of_order_images`).

#include "ceiling_lamp_nav/geometry/pose2d.h"
#include "ceiling_lamp_nav/localization/global_localizer.h"
#include "ceiling_lamp_nav/localization/lamp_association.h"
#include "ceiling_lamp_nav/localization/lamp_bias_states.h"
#include "ceiling_lamp_nav/localization/lamp_geometry.h"
#include "ceiling_lamp_nav/localization/localization_health.h"
#include "ceiling_lamp_nav/localization/odometry_buffer.h"
#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/map/topological_map.h"
#include "ceiling_lamp_nav/vision/lamp_detection.h"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

enum class CorrectionMode
{
  Filter,  //!< iterated EKF fusing odometry and lamps
  Reset,   //!< the paper: odometry reset to the lamp-derived pose
};
//! @brief "filter" / "reset"; false for any other text.
bool parseCorrectionMode(const std::string& s, CorrectionMode* mode);
const char* toString(CorrectionMode m);

struct LocalizerParams
{
  CorrectionMode mode = CorrectionMode::Filter;
  LampNoiseParams noise;
  AssociationParams association;
  HealthParams health;
  GlobalLocalizationParams global;  //!< global localization (unknown start, kidnap)

  // --- process noise: variance grows linearly with motion (random walk) -------------------------
  //! (m/sqrt(m)) position noise along the direction of travel (wheel slip in the distance driven)
  double odom_sigma_along_per_sqrt_m = 0.02;
  //! (m/sqrt(m)) position noise across it (side slip; a differential drive's lateral error comes
  //! mostly from its heading error, which odom_sigma_yaw_per_sqrt_m models)
  double odom_sigma_cross_per_sqrt_m = 0.005;
  double odom_sigma_yaw_per_sqrt_m = 0.02;    //!< (rad/sqrt(m)) heading noise per distance driven
  double odom_sigma_yaw_per_sqrt_rad = 0.03;  //!< (rad/sqrt(rad)) heading noise per rotation
  double odom_sigma_xy_per_sqrt_s = 0.0;      //!< (m/sqrt(s)) creep while standing (0 = none)
  double odom_max_extrapolation = 0.05;       //!< (s) an image this much newer than the odometry uses its newest pose

  // --- systematic odometry errors, estimated (augmented state) ----------------------------------
  bool estimate_odometry_bias = true;         //!< false: pose-only filter
  double bias_yaw_per_m_sigma = 0.03;         //!< (rad/m) prior 1-sigma of the heading drift per metre
  double bias_scale_sigma = 0.02;             //!< (1) prior 1-sigma of the distance scale error
  double bias_rot_scale_sigma = 0.03;         //!< (1) prior 1-sigma of the rotation scale error
  double bias_yaw_per_m_walk = 0.002;         //!< (rad/m/sqrt(m)) random walk of the drift per metre driven
  double bias_scale_walk = 0.001;             //!< (1/sqrt(m)) random walk of the scale error per metre
  double bias_rot_scale_walk = 0.001;         //!< (1/sqrt(rad)) random walk of the rotation scale per radian

  // --- noise that adapts to the innovations (covariance matching, bounded) ------------------------
  //! (images) forgetting window of the innovation statistics the two scales are estimated from
  //! (0 = no adaptation: the configured noise is used as it is)
  double adapt_window = 40.0;
  //! (lamps) forgetting window of the process noise scale, estimated from lamps associated afresh
  double adapt_lamp_window = 10.0;
  double adapt_max_process_scale = 16.0;  //!< (1) largest factor on the odometry process noise variance
  double adapt_max_noise_scale = 25.0;    //!< (1) largest factor on the lamp measurement variance
  //! (1) when every usable lamp of an image fails the gate, a whole one among them, association is
  //! retried once with the predicted pose covariance times this (the odometry was worse than
  //! modelled; a recovered lamp failing alone says nothing of the odometry); 1 = no retry
  double gate_retry_inflation = 9.0;

  // --- correlated lamp errors (doc/localization.md#correlated-lamp-errors) ------------------------
  // A lamp's measurement error persists over the images it is seen in (detector bias from halo,
  // vignetting and lens residuals, map, height, tilt), so fusing each image as independent
  // overcounts its information. The innovations of one lamp track say by how much: their whitened
  // sum over the track has variance tau (its integrated autocorrelation time) times the number of
  // rows, 1 when they are white. The lamp variance is scaled by the tau so learnt (covariance
  // matching on tracks, used once white is rejected at 97.5 %, never below 1), so a track counts
  // as its independent stretches. With bias_states the persisting error is modelled instead
  // (LampBiasStates, its covariance scaled by what the lamps associated afresh show, adaptNoise)
  // and the variance is not scaled.
  double correlation_window = 10.0;      //!< (tracks) forgetting window of the scale (0 = model off)
  double correlation_max_scale = 400.0;  //!< (1) largest factor on the lamp variance from it
  //! Lamp biases as states (LampBiasStates): at most this many lamps have one (0 = off: every
  //! image's error counts as independent), their correlation length as a fraction of the image
  //! width, and the time (s) a lamp unseen keeps its state.
  int bias_states = 0;
  double bias_length = 0.25;
  double bias_timeout = 2.0;
  //! (1) smallest factor the fresh lamps' innovations may scale the bias covariance by (the
  //! largest is correlation_max_scale)
  double bias_min_scale = 0.04;
  //! The published covariance from the error budget (ErrorBudget: the error the filter's gains
  //! leave, per noise source, each source's size fitted to the innovations) instead of the
  //! filter's own covariance; the estimate, the gate and the health are unchanged.
  bool error_budget = false;
  ErrorBudget::Params budget;

  // --- measurements -----------------------------------------------------------------------------
  bool use_partial_unrecovered = false;  //!< partial lamps not completed by the detector: label only (paper)
  double min_reliability = 0.2;          //!< detections below this (and > 0; 0 = not given) are labelled only
  int iterations = 3;                    //!< iterated-EKF iterations (1 = plain EKF)
  //! Floors on the posterior pose: (m) position and (rad) yaw 1-sigma. The lamp map's own error
  //! is the same every time a lamp is seen, so no number of sightings beats it (0 = no floor).
  double pose_floor_sigma_xy = 0.0;
  double pose_floor_sigma_yaw = 0.0;

  // --- reset mode -------------------------------------------------------------------------------
  double reset_reliability = 0.5;        //!< paper: reset only when the lamp's reliability exceeds this

  // --- health -----------------------------------------------------------------------------------------
  double image_margin = 0.08;            //!< fraction of the image size a predicted lamp centre must be inside to count as expected in view
  //! (m) position sigma at least this on entering LOST. Small enough that neighbours one lamp
  //! spacing (2.4 m) apart stay separable by the widened gate, so an unambiguous lamp re-acquires;
  //! an error of half a spacing stays ambiguous and is never locked onto the wrong lamp.
  double lost_inflate_sigma_xy = 0.35;
  double lost_inflate_sigma_yaw = 0.10;  //!< (rad) yaw sigma at least this on entering LOST
  double history = 10.0;                 //!< (s) odometry kept for late images
};

//! @brief Estimator output for one processed image.
struct LocalizationResult
{
  double stamp = 0.0;
  Pose2d pose;                                          //!< base_link in map at `stamp`
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero(); //!< of (x, y, yaw)
  Pose2d map_T_odom;                                    //!< odom frame in map
  Pose2d odom_pose;                                     //!< base_link in odom at `stamp`
  std::vector<LampLabel> labels;                        //!< one per input lamp, same order
  int expected_in_view = 0;                             //!< map lamps predicted inside the image
  int used = 0;                                         //!< lamps used for correction
  bool corrected = false;
  bool out_of_order = false;                            //!< older than the last processed image
  LocalizationState state = LocalizationState::Ok;
  std::string reason;                                   //!< why the state is not OK
  std::string last_lamp;                                //!< id of the last lamp used for correction
  double since_last_lamp = 0.0;                         //!< (s)
  double nis = 0.0;                                     //!< normalised innovation squared of the update
  int nis_dof = 0;
};

//! @brief Counters for diagnostics.
struct LocalizerStats
{
  uint64_t images = 0, corrections = 0, matched = 0, ambiguous = 0, gate_failed = 0, no_candidate = 0,
           shape_mismatch = 0, conflicts = 0, out_of_order_images = 0, lost_events = 0, resets = 0;
  uint64_t state_changes = 0;
  uint64_t global_starts = 0;   //!< global localizations started (service, start without pose, kidnap)
  uint64_t global_commits = 0;  //!< of which a hypothesis won
  uint64_t gate_retries = 0;   //!< images matched only with the retry's inflated prediction  //!< changes of the health state (OK / DEGRADED / LOST), resets not counted
};

class LampLocalizer
{
public:
  //! @brief `queries` (the map) must outlive the localizer (a reference is kept).
  LampLocalizer(const MapQueries& queries, const LocalizerParams& params);

  //! @brief Validation of the parameters: empty when fine, else every problem, "name: why"
  //! (the names of config/localization.yaml; localization_params.h).
  static std::vector<std::string> validate(const LocalizerParams& p);

  //! @brief Sets the pose at time `t` (start node, initialpose). The odom pose at `t` comes from
  //! the buffer; when the buffer does not cover `t` yet, the next odometry sample is the anchor.
  void initialize(double t, const Pose2d& pose, const Eigen::Matrix3d& covariance);
  bool initialized() const { return initialized_; }

  //! @brief Forgets the pose and localizes globally from the ceiling (GlobalLocalizer) from time
  //! `t`: LOST, no lamp labelled, the pose published with the hypotheses' covariance, until one
  //! hypothesis wins. Works before any initialize() too (start without a start pose).
  void startGlobalLocalization(double t);
  //! @brief Map lamps learnt to be dark (1 per lamp; see learnDarkLamps).
  const std::vector<char>& darkLamps() const { return dark_; }
  //! @brief Whether a global localization is running, and its hypotheses.
  bool globalActive() const { return global_active_; }
  std::size_t hypotheses() const { return global_active_ ? global_.hypotheses().size() : 0; }

  //! @brief Odometry: base_link in odom at `t`. False when refused (older than the newest).
  bool addOdometry(double t, const Pose2d& odom_pose);

  //! @brief Whether the odometry covers `stamp` so the image can be processed now (possibly
  //! extrapolating up to odom_max_extrapolation past the newest odometry).
  bool canProcess(double stamp) const;
  //! @brief Whether odometry at or after `stamp` has arrived (no extrapolation needed).
  bool odometryCovers(double stamp) const { return !odom_.empty() && stamp <= odom_.newest(); }

  //! @brief Processes one image. `force` allows holding the newest odometry pose when the image
  //! is newer than it (end of a bag). False (and `out` untouched) when not initialized, or the
  //! odometry does not cover the stamp (and not forced), or there is no odometry at all.
  bool processImage(const LampImage& image, LocalizationResult* out, bool force = false);

  //! @brief Current estimate at the last processed stamp.
  const Pose2d& pose() const { return x_; }
  //! @brief The published pose covariance (the error budget's when on and fitted, else the
  //! filter's) and the filter's own.
  Eigen::Matrix3d covariance() const;
  Eigen::Matrix3d filterCovariance() const { return P_.topLeftCorner<3, 3>(); }
  //! @brief The error budget (ErrorBudget; active only with error_budget on).
  const ErrorBudget& errorBudget() const { return budget_; }
  //! @brief Estimated odometry errors: heading drift (rad/m), distance scale, rotation scale.
  const Eigen::Vector3d& odometryBias() const { return bias_; }
  //! @brief Their covariance.
  Eigen::Matrix3d odometryBiasCovariance() const { return P_.bottomRightCorner<3, 3>(); }
  //! @brief The adapted factors on the process noise and on the measurement variance (>= 1).
  double processNoiseScale() const { return q_scale_; }
  double measurementNoiseScale() const { return r_scale_; }
  //! @brief The learnt factor on the lamp variance for errors correlated along a track (>= 1).
  double correlationScale() const { return c_scale_; }
  //! Factor on the lamp bias covariance learnt from the lamps associated afresh (bias_states > 0).
  double biasScale() const { return b_scale_; }
  double stamp() const { return t_; }
  //! @brief map->odom from the last processed image (identity-anchored at initialization).
  const Pose2d& mapToOdom() const { return map_T_odom_; }
  LocalizationState state() const { return health_.state(); }
  const std::string& reason() const { return health_.reason(); }
  const LocalizerStats& stats() const { return stats_; }
  const LocalizerParams& params() const { return params_; }
  //! @brief Swap in new tunables (dynamic reconfigure); the state is kept.
  void setParams(const LocalizerParams& p);
  //! @brief Pose predicted at `t` (>= stamp()) from odometry, with its covariance; false when
  //! not initialized or not covered.
  bool predict(double t, Pose2d* pose, Eigen::Matrix3d* cov) const;

private:
  using StateCov = Eigen::Matrix<double, 6, 6>;
  //! The prediction at an image's stamp.
  struct Prediction
  {
    Pose2d x;
    StateCov P;
    Eigen::MatrixXd cross;  //!< cov(pose state, lamp biases) at the stamp (LampBiasStates::cross)
    Pose2d odom;            //!< base_link in odom at the stamp
    double distance = 0.0;  //!< (m) driven since the state's stamp
    bool old = false;       //!< the image is older than the state: label only
    //! The propagation's Jacobian and its process noise at configured size (error budget on)
    StateCov F = StateCov::Identity(), Q_unit = StateCov::Zero();
  };
  //! Outcome counts of one image's labels.
  struct LabelCounts
  {
    int used_full = 0, used_partial = 0, gate_failures = 0, ambiguous = 0;
    //! (m) of the usable lamps that failed the gate, the smallest distance between where the
    //! predicted pose puts one and the nearest map lamp (HealthEvidence::gate_offset)
    double gate_offset = std::numeric_limits<double>::infinity();
  };
  //! What one stacked update says about the noise: NIS and its parts expected from the
  //! prediction (tr S^-1 H P Hᵀ) and from the measurements (tr S^-1 R).
  struct UpdateInfo
  {
    double nis = 0.0, predicted = 0.0, measured = 0.0;
    int dof = 0;
    double inflation = 1.0;  //!< factor the prediction's pose covariance was inflated by (gate retry)
    //! The same for the lamps associated afresh (not used in the previous update) only.
    double fresh_nis = 0.0, fresh_predicted = 0.0, fresh_measured = 0.0;
    double fresh_bias = 0.0;  //!< the part of fresh_predicted from the lamps' bias states (tr S⁻¹ B)
    std::vector<char> fresh;  //!< input: per observation, whether it was associated afresh
    //! Per observation used: its innovation whitened by its own S block (L⁻¹ν, S = L Lᵀ) and rows.
    std::vector<Eigen::Vector3d> white;
    std::vector<int> rows;
  };

  //! `F` (optional): the Jacobian of the whole propagation (the product of the steps').
  bool propagate(double t0, const Pose2d& x0, const StateCov& P0, double t1, bool force, Pose2d* x1, StateCov* P1,
                 Pose2d* odom1, double* distance, StateCov* F = nullptr, StateCov* Q_unit = nullptr) const;
  bool predictAt(const LampImage& image, bool force, Prediction* pred) const;
  std::vector<LampObservation> observe(const LampImage& image, bool old, double plane_z) const;
  void remeasureAtLampHeight(const LampImage& image, const std::vector<AssociationCandidate>& chosen, double plane_z,
                             std::vector<LampObservation>* obs) const;
  LabelCounts countOutcomes(const std::vector<LampLabel>& labels, const std::vector<LampObservation>& obs,
                            const Pose2d& x);
  bool correct(const LampImage& image, const std::vector<LampObservation>& obs, const std::vector<LampLabel>& labels,
               const std::vector<AssociationCandidate>& chosen, double inflation, Prediction* pred,
               LocalizationResult* res);
  //! @brief One iterated-EKF update stacking every used lamp (n = 2 or 3 rows a lamp). The n x n
  //! S = H P Hᵀ + R is never formed (inverting it was O(n³)): R is block diagonal and H has 6
  //! columns, so with G = Hᵀ R⁻¹ H and X = (I + P G)⁻¹ P (6 x 6) the push-through identity gives the
  //! same gain K = P Hᵀ S⁻¹ = X Hᵀ R⁻¹, and Woodbury S⁻¹ = R⁻¹ - R⁻¹ H X Hᵀ R⁻¹: K ν = X Hᵀ R⁻¹ ν,
  //! K H = X G, K R Kᵀ = X G Xᵀ, νᵀ S⁻¹ ν = νᵀ R⁻¹ ν - (Hᵀ R⁻¹ ν)ᵀ X (Hᵀ R⁻¹ ν), tr S⁻¹ H P Hᵀ = tr X G,
  //! tr S⁻¹ R = n - tr X G. I + P G is invertible for any P >= 0, a zero bias block included (its
  //! eigenvalues are those of I + G^½ P G^½).
  //! With lamp bias states (`slot_of[i]` >= 0: observation i's bias is state slot_of[i] of
  //! `states`) the same over the 6 + 3n augmented state; `cross` is cov(pose state, biases).
  bool filterUpdate(const std::vector<LampObservation>& obs, const std::vector<LampLabel>& labels,
                    const std::vector<AssociationCandidate>& chosen, const std::vector<int>& slot_of, Pose2d* x,
                    Eigen::Vector3d* bias, StateCov* P, LampBiasStates* states, Eigen::MatrixXd* cross,
                    UpdateInfo* info, ErrorBudget* budget) const;
  //! @brief The observations to fuse and, per observation, its bias state (-1: none,
  //! kBiasCountedWhite: none and its bias covariance added to its R): the used lamps get their
  //! states (LampBiasStates::prepare); a used lamp without one counts its bias as white, and the
  //! correlation scale applies (withCorrelationScale).
  static constexpr int kBiasCountedWhite = -2;
  const std::vector<LampObservation>& prepareBiasStates(const LampImage& image, const std::vector<LampObservation>& obs,
                                                        const std::vector<LampLabel>& labels,
                                                        const std::vector<AssociationCandidate>& chosen,
                                                        Prediction* pred, std::vector<int>* slot_of);
  //! @brief Adds one lamp associated afresh to info's fresh_* sums: its innovation r, H_i P H_iᵀ,
  //! R_i and its bias state's covariance B (zero without one; the top-left m x m of each, m = 3
  //! with an axis, 2 without).
  void freshLampStatistics(const Eigen::Vector3d& r, const Eigen::Matrix3d& HPH, const Eigen::Matrix3d& R,
                           const Eigen::Matrix3d& B, int m, UpdateInfo* info) const;
  //! @brief The observations to fuse: `obs` itself while correlationScale() is 1, else a copy
  //! (scaled_obs_) with the used lamps' covariance times it.
  const std::vector<LampObservation>& withCorrelationScale(const std::vector<LampObservation>& obs,
                                                           const std::vector<LampLabel>& labels);
  //! @brief Adds the whitened innovations of the used lamps to their tracks (a track is a map lamp
  //! used in consecutive updates, its first image left out: its innovation carries the state's
  //! error, not the track's); a finished track updates the correlation scale.
  void learnCorrelation(bool corrected, const std::vector<LampLabel>& labels,
                        const std::vector<AssociationCandidate>& chosen, const UpdateInfo& info);
  //! @brief Covariance matching: the process and measurement noise scales from one update.
  void adaptNoise(const UpdateInfo& info);
  //! @brief Association, retried with an inflated prediction when every usable lamp failed the gate.
  void associateWithRetry(const LampImage& image, const std::vector<LampObservation>& obs, Prediction* pred,
                          std::vector<LampLabel>* labels, std::vector<AssociationCandidate>* chosen,
                          double* inflation);
  bool resetUpdate(const LampImage& image, const std::vector<LampObservation>& obs,
                   const std::vector<LampLabel>& labels, const std::vector<AssociationCandidate>& chosen, Pose2d* x,
                   StateCov* P) const;
  StateCov biasPrior() const;
  //! @brief Fills the pose, covariance, frames and health of a result (both processing paths).
  void finishResult(const Pose2d& pose, const StateCov& P, const Pose2d& odom_pose, LocalizationResult* res) const;
  //! @brief The error budget restarts from the filter's covariance (pose reset, global, lost).
  void resetBudget();
  //! @brief Whether the published covariance is the error budget's (on and fitted).
  bool budgetPublished() const { return params_.error_budget && budget_.ready(); }
  //! @brief One used lamp's part of the error budget's update: adds H' W R W H of its white noise
  //! to Mw and of its bias counted as white to Mb (configured sizes, W the filter's R⁻¹, bias
  //! columns c) and, with `sample`, its innovation nu at the prediction (covariance Pp).
  void budgetRows(const LampObservation& o, int c, const Eigen::Matrix3d& Hi, const Eigen::Matrix3d& W,
                  bool bias_added, Eigen::MatrixXd* Mw, Eigen::MatrixXd* Mb, ErrorBudget* sample,
                  const Eigen::Vector3d& nu, const Eigen::MatrixXd& Pp, int m) const;
  int expectedInView(const CameraGeometry& cam, const Pose2d& x) const;
  //! @brief Health from this image; on entering LOST the covariance is inflated and tracks forgotten.
  void updateHealth(double t, double distance, int expected, const LabelCounts& counts);
  //! @brief processImage while localizing globally.
  void processGlobal(const LampImage& image, const std::vector<LampObservation>& obs, const Prediction& pred,
                     LocalizationResult* res);
  //! @brief While OK: counts, per map lamp predicted well inside the image, whether it was
  //! matched; a lamp expected often and never seen is dark (GlobalLocalizer::setDarkLamps).
  void learnDarkLamps(const CameraGeometry& cam, const std::vector<LampLabel>& labels);
  //! @brief Covariance of "anywhere on the map, any heading".
  Eigen::Matrix3d mapWideCovariance() const;
  //! Applies pose_floor_sigma_xy / _yaw to P.
  void applyPoseFloor(StateCov* P) const;

  const MapQueries& queries_;
  const TopologicalMap& map_;
  LocalizerParams params_;
  LampAssociator associator_;
  LocalizationHealth health_;
  GlobalLocalizer global_;
  bool global_active_ = false;
  std::string global_cause_;  // why the search started (the LOST reason of a kidnap; empty: asked)
  std::vector<uint16_t> lamp_seen_, lamp_missed_;  // per map lamp, images while OK (dark lamps)
  std::vector<char> dark_;

  OdometryBuffer odom_;
  bool initialized_ = false;
  bool anchor_pending_ = false;  // initialized, waiting for odometry at the init stamp
  double t_ = 0.0;
  Pose2d x_;
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  StateCov P_ = StateCov::Zero();
  bool bias_initialized_ = false;
  double q_scale_ = 1.0, r_scale_ = 1.0;  // adapted noise factors
  std::vector<int> last_used_;            // map lamps of the last update (the others are fresh)
  double c_scale_ = 1.0, c_num_ = 0.0, c_den_ = 0.0;  // correlation scale and its forgetting sums
  double b_scale_ = 1.0;  // factor on the lamp bias covariance (bias states on)
  double fs_qq_ = 0.0, fs_qb_ = 0.0, fs_bb_ = 0.0, fs_qy_ = 0.0, fs_by_ = 0.0;  // fresh lamps' least squares (bias states)
  std::vector<uint16_t> track_run_;          // per map lamp: consecutive updates it was used in
  std::vector<Eigen::Vector3d> track_white_;  // per map lamp: sum of its whitened innovations
  std::vector<int> track_rows_;               // per map lamp: their rows
  std::vector<int> tracks_, tracks_now_;      // map lamps with a running track (before / after this update)
  std::vector<LampObservation> scaled_obs_;   // scratch of withCorrelationScale()
  std::vector<LampObservation> fused_obs_;    // scratch of prepareBiasStates()
  LampBiasStates bias_states_;                // lamp biases (bias_states > 0); cross at t_
  ErrorBudget budget_;                        // the published covariance (error_budget), at t_
  double q_num_ = 0.0, q_den_ = 0.0, q_n_ = 0.0, r_num_ = 0.0, r_den_ = 0.0, r_n_ = 0.0;  // their forgetting sums
  Pose2d odom_at_t_;
  Pose2d map_T_odom_;
  std::string last_lamp_;
  LocalizerStats stats_;
};

}  // namespace ceiling_lamp_nav
