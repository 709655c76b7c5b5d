#pragma once
//! @file lamp_association.h
//! @brief Which map lamp each observed lamp is (ROS-free). Lamps all look alike, so identity
//! comes from the predicted pose, never from counting: each observed lamp is compared with every
//! map lamp near its predicted place, with a Mahalanobis gate on the predicted covariance; it is
//! rejected when two lamps pass (ambiguous), when no map lamp is near (not a map lamp), or when
//! its size does not fit (a skylight, an exit sign). The pi ambiguity of a lamp's axis is resolved
//! by the prediction. A tracker track once labelled keeps its label while it stays in the gate.
//! Two lamps of one image never take the same map lamp. Units: m, rad, px.

#include "ceiling_lamp_nav/geometry/pose2d.h"
#include "ceiling_lamp_nav/localization/lamp_geometry.h"
#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/map/topological_map.h"
#include "ceiling_lamp_nav/vision/lamp_detection.h"

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief What happened to one observed lamp.
enum class LabelOutcome
{
  Matched,         //!< labelled and used for correction
  LabelOnly,       //!< labelled, not used (partial unrecovered, low reliability, out-of-order image)
  TrackKept,       //!< label kept from its track, used
  Ambiguous,       //!< two map lamps pass the gate
  GateFailed,      //!< a map lamp is near but outside the gate
  NoCandidate,     //!< no map lamp near: not a lamp of the map
  ShapeMismatch,   //!< wrong size for a map lamp (skylight, exit sign)
  Conflict,        //!< another lamp of this image took the same map lamp with a smaller distance
  Invalid,         //!< the measurement cannot be computed (ray misses the plane, NaN)
  Withheld,        //!< not labelled: the pose is being searched for globally (no hypothesis won yet)
};
const char* toString(LabelOutcome o);

struct LampLabel
{
  int map_index = -1;          //!< into TopologicalMap::lamps, -1 when unidentified
  std::string id;              //!< map lamp id, empty when unidentified
  LabelOutcome outcome = LabelOutcome::NoCandidate;
  double mahalanobis2 = 0.0;   //!< squared Mahalanobis distance to the chosen / nearest lamp
};

//! @brief One image's lamps with its stamp and camera.
struct LampImage
{
  double stamp = 0.0;  //!< (s) the image's capture time
  CameraGeometry camera;
  std::vector<LampDetection> lamps;
};

//! @brief An observed lamp as a measurement in base_link.
struct LampObservation
{
  bool valid = false;  //!< the measurement could be computed
  LampInBase z;
  bool usable = true;  //!< may correct the state
  bool full = true;    //!< whole lamp seen (not partial)
  bool reliable = true;  //!< the detector's reliability is not below LocalizerParams::min_reliability
};

//! @brief A map lamp an observation may be: its innovation and squared Mahalanobis distance.
struct AssociationCandidate
{
  int index = -1;  //!< map lamp, -1 none
  double d2 = 0.0;
  Eigen::Vector3d innovation = Eigen::Vector3d::Zero();
  bool use_axis = true;  //!< the lamp's axis is measured (not a square lamp)
};

//! @brief The association's tunables (LocalizerParams::association).
struct AssociationParams
{
  double gate_probability = 0.99;             //!< chi-square quantile of the gate (3 dof; 2 without axis)
  double reacquire_gate_probability = 0.999;  //!< wider gate while lost
  double candidate_radius = 3.0;              //!< (m) map lamps farther than this (+ 3 sigma) are no candidates
  double shape_tolerance = 0.35;              //!< relative tolerance of a full lamp's size (px) to the map's
  double shape_tolerance_px = 2.5;            //!< (px) absolute allowance added to it
  double min_axis_ratio = 1.3;                //!< lamps with length/width below this give no axis measurement
  double track_timeout = 2.0;                 //!< (s) a track label is forgotten after this long unseen
  //! A partial lamp names its map lamp only when completed with its centre (measured and predicted)
  //! at least this far (fraction of the image width) inside the image.
  double id_border_margin = 0.1;
};

//! @brief Innovation nu = z - h(x) of observing map lamp `lamp` from pose x, and its Jacobian H
//! with respect to (x, y, yaw); without the axis the third row is zero.
void lampInnovation(const LampObservation& obs, const MapLamp& lamp, const Pose2d& x, bool use_axis,
                    Eigen::Vector3d* nu, Eigen::Matrix3d* H);

class LampAssociator
{
public:
  //! @brief `queries` (the map) must outlive the associator.
  LampAssociator(const MapQueries& queries, const AssociationParams& params);
  void setParams(const AssociationParams& params);

  //! @brief Labels the observations of `image` from the prediction (x, P). `lost` widens the
  //! gate and ignores the track labels. `labels` and `chosen` get one entry per observation
  //! (chosen[i].index = -1 when not identified).
  void associate(const LampImage& image, const std::vector<LampObservation>& obs, const Pose2d& x,
                 const Eigen::Matrix3d& P, bool lost, std::vector<LampLabel>* labels,
                 std::vector<AssociationCandidate>* chosen);

  //! @brief Forgets the labels of tracks unseen for track_timeout at `stamp`.
  void expireTracks(double stamp);
  //! @brief Forgets every track label (re-initialisation, lost).
  void clearTracks() { tracks_.clear(); }

  //! @brief Whether map lamp `index` gives an axis measurement (elongated enough).
  bool lampUsesAxis(int index) const;
  //! @brief Whether map lamp `index`'s centre, seen from pose x, falls inside the raw image, at
  //! least `margin` px from its border.
  bool centreInImage(const CameraGeometry& cam, const Pose2d& x, int index, double margin = 0.0) const;
  //! @brief Whether a whole lamp's measured size (px) fits map lamp `index` at the range of its
  //! measurement (always true for a partial lamp or one without a size).
  bool shapeFits(const LampDetection& d, const CameraGeometry& cam, const LampInBase& z, int index) const;

private:
  struct TrackLabel
  {
    int index = -1;
    double last_seen = 0.0;
  };

  bool evaluate(const LampObservation& o, int index, const Pose2d& x, const Eigen::Matrix3d& P, double g3,
                double g2, AssociationCandidate* cand) const;
  //! @brief The label from the track of the detection, if it is still consistent.
  bool keepTrackLabel(const LampImage& image, std::size_t i, const LampObservation& o, const Pose2d& x,
                      const Eigen::Matrix3d& P, double g3, double g2, LampLabel* lab, AssociationCandidate* chosen);
  //! @brief Searches the map lamps near the observation's predicted place.
  void searchMap(const LampImage& image, std::size_t i, const LampObservation& o, const Pose2d& x,
                 const Eigen::Matrix3d& P, double radius, double g3, double g2, LampLabel* lab,
                 AssociationCandidate* chosen) const;
  //! @brief Two lamps of one image cannot be the same map lamp; then ids and track labels.
  void resolveConflicts(const LampImage& image, const std::vector<LampObservation>& obs, const Pose2d& x,
                        std::vector<LampLabel>* labels, std::vector<AssociationCandidate>* chosen);
  //! @brief Whether detection i may carry map lamp `index`'s id: its centre is that lamp's centre.
  bool namesLamp(const LampImage& image, const LampObservation& o, std::size_t i, const Pose2d& x, int index) const;

  const MapQueries& queries_;
  const TopologicalMap& map_;
  AssociationParams params_;
  double gate_chi2_3_ = 0.0, gate_chi2_2_ = 0.0, reacq_chi2_3_ = 0.0, reacq_chi2_2_ = 0.0;
  std::map<uint32_t, TrackLabel> tracks_;
};

}  // namespace ceiling_lamp_nav
