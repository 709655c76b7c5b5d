// LampAssociator on its own: labels from a predicted pose and covariance, ambiguity, conflicts,
// shapes, track labels, the wider gate while lost.
#include "ceiling_lamp_nav/localization/lamp_association.h"

#include "ceiling_lamp_nav/localization/chi_square.h"
#include "localization_test_support.h"

#include <gtest/gtest.h>

using namespace ceiling_lamp_nav;
using namespace ceiling_lamp_nav::test;

namespace
{
struct Scene
{
  MapQueries queries{ makeLCorridor() };
  CameraGeometry camera = makeCamera();
  LampAssociator associator{ queries, AssociationParams{} };

  //! The image of the lamps a robot at `truth` sees, as observations.
  std::pair<LampImage, std::vector<LampObservation>> observe(const Pose2d& truth, double stamp = 1.0,
                                                             uint32_t first_track = 0)
  {
    LampImage im;
    im.stamp = stamp;
    im.camera = camera;
    std::mt19937 rng(3);
    for (const MapLamp& l : queries.map().lamps)
      if (auto d = test::observe(camera, truth, CeilingThing{ l.x, l.y, l.z, l.yaw, l.length, l.width, l.id }, 0.05, rng))
      {
        d->track_id = first_track ? first_track + static_cast<uint32_t>(im.lamps.size()) : 0;
        im.lamps.push_back(*d);
      }
    std::vector<LampObservation> obs(im.lamps.size());
    for (std::size_t i = 0; i < im.lamps.size(); ++i)
    {
      const auto z = measureLamp(im.lamps[i], camera, queries.map().ceiling_height, LampNoiseParams{});
      obs[i].valid = z.has_value();
      if (z)
        obs[i].z = *z;
      obs[i].full = !im.lamps[i].partial;
    }
    return { im, obs };
  }
};

Eigen::Matrix3d covariance(double sxy, double syaw)
{
  return Eigen::Vector3d(sxy * sxy, sxy * sxy, syaw * syaw).asDiagonal();
}
}  // namespace

TEST(LampAssociator, ATightPredictionNamesTheLampsInView)
{
  Scene s;
  const Pose2d truth{ 3.6, 0.0, 0.0 };  // under L2
  auto [image, obs] = s.observe(truth);
  ASSERT_FALSE(obs.empty());
  std::vector<LampLabel> labels;
  std::vector<AssociationCandidate> chosen;
  s.associator.associate(image, obs, Pose2d{ 3.62, 0.01, 0.005 }, covariance(0.05, 0.02), false, &labels, &chosen);
  for (std::size_t i = 0; i < labels.size(); ++i)
  {
    EXPECT_EQ(labels[i].outcome, LabelOutcome::Matched) << i << ": " << toString(labels[i].outcome);
    EXPECT_FALSE(labels[i].id.empty());
    EXPECT_GE(chosen[i].index, 0);
    EXPECT_LT(labels[i].mahalanobis2, 11.3) << "inside the 99 % gate";
  }
}

TEST(LampAssociator, APredictionAsWideAsTheLampSpacingIsAmbiguousNotWrong)
{
  Scene s;
  auto [image, obs] = s.observe(Pose2d{ 3.6, 0.0, 0.0 });
  std::vector<LampLabel> labels;
  std::vector<AssociationCandidate> chosen;
  // One spacing (2.4 m) off with a sigma that covers both neighbours.
  s.associator.associate(image, obs, Pose2d{ 4.8, 0.0, 0.0 }, covariance(1.5, 0.05), false, &labels, &chosen);
  for (std::size_t i = 0; i < labels.size(); ++i)
  {
    EXPECT_TRUE(labels[i].id.empty()) << "lamp " << i << " labelled " << labels[i].id << " from an ambiguous prediction";
    EXPECT_TRUE(labels[i].outcome == LabelOutcome::Ambiguous || labels[i].outcome == LabelOutcome::GateFailed)
        << toString(labels[i].outcome);
    EXPECT_EQ(chosen[i].index, -1);
  }
}

TEST(LampAssociator, FarFromEveryMapLampIsNoCandidateAndAWrongSizeIsNoMatch)
{
  Scene s;
  auto [image, obs] = s.observe(Pose2d{ 3.6, 0.0, 0.0 });
  ASSERT_FALSE(obs.empty());
  std::vector<LampLabel> labels;
  std::vector<AssociationCandidate> chosen;
  s.associator.associate(image, obs, Pose2d{ 3.6, 8.0, 0.0 }, covariance(0.05, 0.02), false, &labels, &chosen);
  EXPECT_EQ(labels[0].outcome, LabelOutcome::NoCandidate);
  image.lamps[0].length *= 2.0;  // a skylight twice as long as the map's lamps
  s.associator.associate(image, obs, Pose2d{ 3.6, 0.0, 0.0 }, covariance(0.05, 0.02), false, &labels, &chosen);
  EXPECT_EQ(labels[0].outcome, LabelOutcome::ShapeMismatch);
}

TEST(LampAssociator, TwoObservationsOfOneLampConflictTheCloserKeepsIt)
{
  Scene s;
  auto [image, obs] = s.observe(Pose2d{ 3.6, 0.0, 0.0 });
  ASSERT_FALSE(obs.empty());
  image.lamps.push_back(image.lamps[0]);
  image.lamps.back().u += 1.0;  // the same lamp again, a pixel off
  LampObservation copy = obs[0];
  copy.z.position.x() += 0.01;
  obs.push_back(copy);
  std::vector<LampLabel> labels;
  std::vector<AssociationCandidate> chosen;
  s.associator.associate(image, obs, Pose2d{ 3.6, 0.0, 0.0 }, covariance(0.05, 0.02), false, &labels, &chosen);
  EXPECT_EQ(labels[0].outcome, LabelOutcome::Matched);
  EXPECT_EQ(labels.back().outcome, LabelOutcome::Conflict);
  EXPECT_EQ(chosen.back().index, -1);
}

TEST(LampAssociator, ATrackKeepsItsLabelUntilCleared)
{
  Scene s;
  auto [image, obs] = s.observe(Pose2d{ 3.6, 0.0, 0.0 }, 1.0, 7);
  std::vector<LampLabel> labels;
  std::vector<AssociationCandidate> chosen;
  s.associator.associate(image, obs, Pose2d{ 3.6, 0.0, 0.0 }, covariance(0.05, 0.02), false, &labels, &chosen);
  ASSERT_EQ(labels[0].outcome, LabelOutcome::Matched);
  auto [image2, obs2] = s.observe(Pose2d{ 3.65, 0.0, 0.0 }, 1.1, 7);
  s.associator.associate(image2, obs2, Pose2d{ 3.65, 0.0, 0.0 }, covariance(0.05, 0.02), false, &labels, &chosen);
  EXPECT_EQ(labels[0].outcome, LabelOutcome::TrackKept);
  s.associator.clearTracks();
  s.associator.associate(image2, obs2, Pose2d{ 3.65, 0.0, 0.0 }, covariance(0.05, 0.02), false, &labels, &chosen);
  EXPECT_EQ(labels[0].outcome, LabelOutcome::Matched);
}

TEST(LampAssociator, WhileLostTheGateIsWider)
{
  Scene s;
  auto [image, obs] = s.observe(Pose2d{ 3.6, 0.0, 0.0 });
  ASSERT_FALSE(obs.empty());
  std::vector<LampLabel> labels;
  std::vector<AssociationCandidate> chosen;
  // Move the prediction away until the first lamp just leaves the 99 % gate.
  Pose2d off{ 3.6, 0.0, 0.0 };
  for (int k = 0; k < 400; ++k)
  {
    off.x = 3.6 + 0.0002 * k;
    s.associator.clearTracks();
    s.associator.associate(image, obs, off, covariance(0.01, 0.05), false, &labels, &chosen);
    if (labels[0].outcome != LabelOutcome::Matched)
      break;
  }
  ASSERT_EQ(labels[0].outcome, LabelOutcome::GateFailed) << "d2 " << labels[0].mahalanobis2;
  const double g_lost = chiSquareQuantileWilsonHilferty(0.999, 3);
  ASSERT_LT(labels[0].mahalanobis2, g_lost) << "step too coarse";
  s.associator.associate(image, obs, off, covariance(0.01, 0.05), true, &labels, &chosen);
  EXPECT_EQ(labels[0].outcome, LabelOutcome::Matched) << "the wider gate (99.9 %) takes it while lost";
}

TEST(LampAssociator, OnlyADetectionWhoseCentreIsTheLampsNamesIt)
{
  Scene s;
  const Pose2d truth{ 3.6, 0.0, 0.0 };  // under L2
  auto [image, obs] = s.observe(truth);
  ASSERT_FALSE(obs.empty());
  std::size_t centre = 0;  // the detection nearest the image centre
  const double cu = 0.5 * s.camera.intrinsics.width, cv = 0.5 * s.camera.intrinsics.height;
  for (std::size_t i = 0; i < image.lamps.size(); ++i)
    if (std::hypot(image.lamps[i].u - cu, image.lamps[i].v - cv) <
        std::hypot(image.lamps[centre].u - cu, image.lamps[centre].v - cv))
      centre = i;
  std::vector<LampLabel> labels;
  std::vector<AssociationCandidate> chosen;
  // A piece the detector did not complete: associated (its map lamp known), but it names nothing,
  // its centre being the piece's.
  image.lamps[centre].partial = true;
  obs[centre].full = false;
  s.associator.associate(image, obs, Pose2d{ 3.62, 0.01, 0.005 }, covariance(0.05, 0.02), false, &labels, &chosen);
  EXPECT_GE(labels[centre].map_index, 0);
  EXPECT_TRUE(labels[centre].id.empty());
  // Completed from the known rectangle, its centre well inside the image: it names its lamp.
  image.lamps[centre].recovered = true;
  s.associator.clearTracks();
  s.associator.associate(image, obs, Pose2d{ 3.62, 0.01, 0.005 }, covariance(0.05, 0.02), false, &labels, &chosen);
  EXPECT_FALSE(labels[centre].id.empty());
  // Completed, but within the border margin: the completion is an extrapolation there.
  image.lamps[centre].u = 0.02 * s.camera.intrinsics.width;
  s.associator.clearTracks();
  s.associator.associate(image, obs, Pose2d{ 3.62, 0.01, 0.005 }, covariance(0.05, 0.02), false, &labels, &chosen);
  EXPECT_TRUE(labels[centre].id.empty());
}
