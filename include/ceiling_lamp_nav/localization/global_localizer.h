#pragma once
//! @file global_localizer.h
//! @brief Global localization from the ceiling alone (ROS-free): several pose hypotheses over
//! the whole map, kept while the ceiling is ambiguous, committed only when one wins clearly.
//!
//! Used when the pose is unknown: at start without a start pose (the `global_localization`
//! service or launch argument), and after a kidnap (entering LOST). How it works
//! (doc/localization.md#global-localization):
//!  - Seeding: the first whole lamp seen is each map lamp of its shape, in both directions of
//!    its axis (a lamp gives yaw up to pi; lamps too square for an axis give `free_yaw_samples`
//!    headings): one hypothesis per (lamp, heading), with the covariance that lamp measurement has.
//!  - Each hypothesis is a small EKF on (x, y, yaw), propagated by the odometry between images
//!    (the localizer's process noise times `process_inflation`: the odometry's systematic errors
//!    are not known yet) and updated by every lamp it can explain. Its score is the log
//!    likelihood of the images: each lamp matched adds -1/2 (d2 + log det 2 pi S); each whole lamp
//!    of a map lamp's shape that no map lamp explains costs `clutter_penalty`; each map lamp
//!    predicted well inside the image and not seen costs `miss_penalty` (a dark lamp, a missed
//!    detection: information, but weak). So the sequence of lamps and their spacing, their sizes
//!    and orientations, dark lamps, twin rows and junction geometry all separate hypotheses, and
//!    odometry between sightings carries them.
//!  - Hypotheses far below the best (`prune_margin`) are dropped; two that come to the same pose
//!    are merged. When none explains the lamps for `reseed_images` images, it starts again.
//!  - Commit: the best leads the runner-up by `commit_margin` and has matched at least
//!    `commit_min_lamps` distinct map lamps, one of them in this image. Until then no lamp is
//!    labelled; the pose published is the dead-reckoned one (or, with no pose before, the best
//!    hypothesis), with a covariance that covers every hypothesis still in the running around it.

#include "ceiling_lamp_nav/geometry/pose2d.h"
#include "ceiling_lamp_nav/localization/lamp_association.h"
#include "ceiling_lamp_nav/map/map_queries.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

struct GlobalLocalizationParams
{
  bool on_lost = true;            //!< entering LOST (a kidnap) starts global localization
  double gate_probability = 0.999;  //!< chi-square quantile for a hypothesis to explain a lamp
  double process_inflation = 4.0;   //!< (1) factor on the localizer's odometry noise variance
  double miss_penalty = 0.5;        //!< (log likelihood) per image and expected lamp not seen
  double clutter_penalty = 3.0;     //!< (log likelihood) per image and lamp no map lamp explains
  double prune_margin = 25.0;       //!< (log likelihood) hypotheses this far below the best are dropped
  double commit_margin = 12.0;      //!< (log likelihood) lead over the runner-up needed to commit
  int commit_min_lamps = 2;         //!< distinct map lamps the winner must have matched
  int max_hypotheses = 5000;        //!< the worst are dropped beyond this
  double merge_distance = 0.2;      //!< (m) hypotheses closer than this (and merge_yaw) are one
  double merge_yaw = 0.2;           //!< (rad)
  int free_yaw_samples = 12;        //!< headings seeded for a lamp that gives no axis
  double miss_margin = 0.15;        //!< fraction of the image a lamp must be inside to be missed
  int reseed_images = 5;            //!< images with lamps that no hypothesis explains -> seed again
};

//! @brief One pose hypothesis.
struct PoseHypothesis
{
  Pose2d x;
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
  double score = 0.0;            //!< log likelihood of the images since seeding
  std::vector<int> lamps;        //!< distinct map lamps matched
  bool matched_now = false;      //!< matched a lamp in the last image
  double driven = 0.0;           //!< (m) since its last match (the systematic errors grow with it)
  double turned = 0.0;           //!< (rad) likewise
};

//! @brief What one image did to the hypotheses.
struct GlobalStep
{
  bool committed = false;     //!< a hypothesis won: `pose`, `covariance` are its
  Pose2d pose;                //!< the winner, else the dead-reckoned pose (or the best hypothesis)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  //!< of the winner / the mixture
  std::size_t hypotheses = 0;
  std::string reason;         //!< the state of the search, for localization/status
};

class GlobalLocalizer
{
public:
  //! @brief The map and the associator (shape tests, axis use) must outlive this object.
  GlobalLocalizer(const MapQueries& queries, const LampAssociator& associator);
  //! @brief The odometry's noise for the hypotheses: random walk (1-sigma per sqrt(m) or
  //! sqrt(rad)) and the prior 1-sigma of its systematic errors (heading drift per metre, distance
  //! scale, rotation scale), which grow linearly with the motion since a hypothesis last matched.
  struct OdometryNoise
  {
    double along = 0.02, cross = 0.005, yaw_per_m = 0.02, yaw_per_rad = 0.03;
    double drift_per_m = 0.03, scale = 0.02, rot_scale = 0.03;
  };
  void setParams(const GlobalLocalizationParams& p, const OdometryNoise& noise);

  //! @brief Forgets every hypothesis (the next lamp seeds them again). `prior_known`: there was a
  //! pose before (kidnap, long dark stretch): until a hypothesis wins, the pose published is the
  //! dead-reckoned one, else the best hypothesis.
  void reset(bool prior_known = false);
  //! @brief Map lamps known to be dark (learnt while localized: expected in view many times,
  //! never seen), per map lamp. A dark lamp explains no lamp and is not missed, so a lit lamp
  //! where a hypothesis puts a dark one counts against it: a missing lamp is information.
  void setDarkLamps(const std::vector<char>& dark) { dark_ = dark; }
  //! @brief One image: observations in base_link (LampLocalizer::observe), the odometry pose at
  //! its stamp, the image (for shapes and the camera), and the dead-reckoned pose and covariance
  //! (the answer while nothing is known, and the tie-break among plausible hypotheses).
  GlobalStep update(const LampImage& image, const std::vector<LampObservation>& obs, const Pose2d& odom,
                    const Pose2d& fallback, const Eigen::Matrix3d& fallback_cov);

  const std::vector<PoseHypothesis>& hypotheses() const { return hyps_; }

private:
  //! The map lamp that best explains one observation from a hypothesis (lamp -1: none in the gate).
  struct Match
  {
    int lamp = -1;
    double d2 = 0.0, logdet = 0.0;
    Eigen::Vector3d nu = Eigen::Vector3d::Zero();
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    bool axis = true;
  };
  Match bestMatch(const LampImage& image, const LampObservation& o, std::size_t i, const PoseHypothesis& h,
                  const std::vector<int>& taken) const;
  //! EKF update of the hypothesis with the match, and its log likelihood.
  void applyMatch(const LampObservation& o, const Match& m, PoseHypothesis* h) const;
  //! miss_penalty for each map lamp put well inside the image that nothing was seen of.
  void penalizeMisses(const LampImage& image, const std::vector<LampObservation>& obs, const std::vector<int>& taken,
                      PoseHypothesis* h) const;
  void seed(const LampImage& image, const std::vector<LampObservation>& obs);
  void propagate(const Pose2d& odom);
  //! Updates and scores one hypothesis; `skip`: the observation that seeded it (-1: none).
  void score(const LampImage& image, const std::vector<LampObservation>& obs, const std::vector<char>& lamp_shaped,
             int skip, PoseHypothesis* h) const;
  void pruneAndMerge();
  GlobalStep answer(const Pose2d& fallback, const Eigen::Matrix3d& fallback_cov, bool any_usable);

  const MapQueries& queries_;
  const TopologicalMap& map_;
  const LampAssociator& associator_;
  GlobalLocalizationParams params_;
  double q_along_ = 0.0, q_cross_ = 0.0, q_yaw_m_ = 0.0, q_yaw_rad_ = 0.0;  // variances per m / rad
  OdometryNoise noise_;
  double gate3_ = 0.0, gate2_ = 0.0;
  std::vector<PoseHypothesis> hyps_;
  bool have_odom_ = false;
  Pose2d last_odom_;
  int unexplained_streak_ = 0;
  int seed_obs_ = -1;  // observation of the last seed
  bool prior_known_ = false;
  std::vector<char> dark_;
  bool dark(int j) const { return j >= 0 && static_cast<std::size_t>(j) < dark_.size() && dark_[j]; }
};

//! @brief The base_link pose that observation `o` of map lamp `lamp` implies with heading `yaw`
//! (from the lamp's axis when `use_axis`, else given with variance `yaw_var`), and its covariance.
void poseFromLamp(const LampObservation& o, const MapLamp& lamp, double yaw, bool use_axis, double yaw_var,
                  Pose2d* pose, Eigen::Matrix3d* cov);

}  // namespace ceiling_lamp_nav
