// Data association, track labels, out-of-order images, lost detection and re-acquisition,
// initialisation and parameter validation.
#include "localization_test_support.h"

#include <gtest/gtest.h>

using namespace ceiling_lamp_nav;
using namespace ceiling_lamp_nav::test;

namespace
{
struct Bench
{
  MapQueries q{ makeLCorridor() };
  CameraGeometry cam = makeCamera(352, 288, 200.0);  // footprint about 4.4 x 3.6 m at 2.5 m
  std::mt19937 rng{ 31 };

  LampDetection see(const Pose2d& truth, const std::string& id, double sigma = 0.0)
  {
    const MapLamp* l = q.map().lamp(id);
    // .value() throws (failing the test) if the lamp is out of view
    return observe(cam, truth, { l->x, l->y, l->z, l->yaw, l->length, l->width, l->id }, sigma, rng).value();
  }
  LampImage image(double t, std::vector<LampDetection> lamps)
  {
    LampImage im;
    im.stamp = t;
    im.camera = cam;
    im.lamps = std::move(lamps);
    return im;
  }
};

Eigen::Matrix3d diag(double sxy, double syaw)
{
  return Eigen::Vector3d(sxy * sxy, sxy * sxy, syaw * syaw).asDiagonal();
}
}  // namespace

TEST(Association, LabelsByPredictedPositionNotByCounting)
{
  Bench b;
  LampLocalizer loc(b.q, LocalizerParams{});
  loc.addOdometry(0.0, { 0, 0, 0 });
  loc.addOdometry(10.0, { 0, 0, 0 });
  // Standing between L3 and L4 (L3 at 6.0, L4 at 8.4) with a 10 cm error in the prediction.
  const Pose2d truth{ 7.2, 0.0, 0.0 };
  loc.initialize(0.0, { 7.3, 0.05, 0.0 }, diag(0.1, 0.02));
  LocalizationResult r;
  ASSERT_TRUE(loc.processImage(b.image(1.0, { b.see(truth, "L4"), b.see(truth, "L3") }), &r));
  ASSERT_EQ(r.labels.size(), 2u);
  EXPECT_EQ(r.labels[0].id, "L4");
  EXPECT_EQ(r.labels[1].id, "L3");
  EXPECT_EQ(r.labels[0].outcome, LabelOutcome::Matched);
  EXPECT_TRUE(r.corrected);
  EXPECT_LT(std::hypot(r.pose.x - truth.x, r.pose.y - truth.y), 0.01);
  EXPECT_EQ(r.expected_in_view, 2);
}

TEST(Association, OnlyTheSecondOfTwoLampsSeenStillGetsItsOwnId)
{
  // L3 is predicted in view but dark: the one lamp seen is L4, not "the first lamp".
  Bench b;
  LampLocalizer loc(b.q, LocalizerParams{});
  loc.addOdometry(0.0, { 0, 0, 0 });
  loc.addOdometry(10.0, { 0, 0, 0 });
  const Pose2d truth{ 7.2, 0.0, 0.0 };
  loc.initialize(0.0, { 7.25, 0.0, 0.0 }, diag(0.1, 0.02));
  LocalizationResult r;
  ASSERT_TRUE(loc.processImage(b.image(1.0, { b.see(truth, "L4") }), &r));
  EXPECT_EQ(r.labels[0].id, "L4");
  EXPECT_EQ(r.expected_in_view, 2);
}

TEST(Association, AmbiguousWhenTheGateCannotSeparateNeighbours)
{
  Bench b;
  LampLocalizer loc(b.q, LocalizerParams{});
  loc.addOdometry(0.0, { 0, 0, 0 });
  loc.addOdometry(10.0, { 0, 0, 0 });
  const Pose2d truth{ 8.4, 0.0, 0.0 };
  // 1.5 m of uncertainty along the corridor: L3, L4 and L5 all fit.
  loc.initialize(0.0, { 8.4, 0.0, 0.0 }, Eigen::Vector3d(1.5 * 1.5, 0.05 * 0.05, 0.01 * 0.01).asDiagonal());
  LocalizationResult r;
  ASSERT_TRUE(loc.processImage(b.image(1.0, { b.see(truth, "L4") }), &r));
  EXPECT_EQ(r.labels[0].outcome, LabelOutcome::Ambiguous);
  EXPECT_TRUE(r.labels[0].id.empty());
  EXPECT_FALSE(r.corrected);
}

TEST(Association, NeighboursTwoPointFourMetresApartAreSeparatedByTheGate)
{
  Bench b;
  LampLocalizer loc(b.q, LocalizerParams{});
  loc.addOdometry(0.0, { 0, 0, 0 });
  loc.addOdometry(10.0, { 0, 0, 0 });
  // 0.4 m of 1-sigma uncertainty along x is still unambiguous for lamps 2.4 m apart.
  const Pose2d truth{ 8.4, 0.0, 0.0 };
  loc.initialize(0.0, { 8.0, 0.0, 0.0 }, Eigen::Vector3d(0.4 * 0.4, 0.05 * 0.05, 0.01 * 0.01).asDiagonal());
  LocalizationResult r;
  ASSERT_TRUE(loc.processImage(b.image(1.0, { b.see(truth, "L4") }), &r));
  EXPECT_EQ(r.labels[0].id, "L4");
  EXPECT_NEAR(r.pose.x, truth.x, 0.01);
}

TEST(Association, WrongShapeAndFarThingsAreRejected)
{
  Bench b;
  LampLocalizer loc(b.q, LocalizerParams{});
  loc.addOdometry(0.0, { 0, 0, 0 });
  loc.addOdometry(10.0, { 0, 0, 0 });
  const Pose2d truth{ 8.4, 0.0, 0.0 };
  loc.initialize(0.0, truth, diag(0.02, 0.01));
  auto skylight = *observe(b.cam, truth, { 8.4, 0.5, 2.9, 0.0, 1.6, 0.9, "" }, 0.0, b.rng);
  auto off_map = *observe(b.cam, truth, { 8.4, 0.9, 2.9, M_PI / 2, 1.2, 0.3, "" }, 0.0, b.rng);
  LocalizationResult r;
  ASSERT_TRUE(loc.processImage(b.image(1.0, { skylight, off_map }), &r));
  EXPECT_EQ(r.labels[0].outcome, LabelOutcome::ShapeMismatch);
  EXPECT_EQ(r.labels[1].outcome, LabelOutcome::GateFailed);
  EXPECT_FALSE(r.corrected);
  // Far from every map lamp: no candidate at all.
  LampLocalizer loc2(b.q, LocalizerParams{});
  loc2.addOdometry(0.0, { 0, 0, 0 });
  loc2.addOdometry(10.0, { 0, 0, 0 });
  loc2.initialize(0.0, { 10.0, 8.0, 0.0 }, diag(0.02, 0.01));
  auto lone = *observe(b.cam, { 10.0, 8.0, 0.0 }, { 10.0, 8.0, 2.9, 0.0, 1.2, 0.3, "" }, 0.0, b.rng);
  ASSERT_TRUE(loc2.processImage(b.image(1.0, { lone }), &r));
  EXPECT_EQ(r.labels[0].outcome, LabelOutcome::NoCandidate);
}

TEST(Association, TwoDetectionsCannotBeTheSameLamp)
{
  Bench b;
  LampLocalizer loc(b.q, LocalizerParams{});
  loc.addOdometry(0.0, { 0, 0, 0 });
  loc.addOdometry(10.0, { 0, 0, 0 });
  const Pose2d truth{ 8.4, 0.0, 0.0 };
  loc.initialize(0.0, truth, diag(0.05, 0.02));
  auto d1 = b.see(truth, "L4");
  auto d2 = d1;
  d2.u += 3.0;  // a duplicate a little off (a lamp split in two)
  LocalizationResult r;
  ASSERT_TRUE(loc.processImage(b.image(1.0, { d2, d1 }), &r));
  EXPECT_EQ(r.labels[0].outcome, LabelOutcome::Conflict);
  EXPECT_EQ(r.labels[1].id, "L4");
}

TEST(Association, TrackKeepsItsLabelUntilInconsistent)
{
  Bench b;
  LampLocalizer loc(b.q, LocalizerParams{});
  for (int i = 0; i <= 100; ++i)
    loc.addOdometry(0.1 * i, { 0, 0, 0 });
  const Pose2d truth{ 8.4, 0.0, 0.0 };
  loc.initialize(0.0, truth, diag(0.05, 0.02));
  auto d = b.see(truth, "L4");
  d.track_id = 7;
  LocalizationResult r;
  ASSERT_TRUE(loc.processImage(b.image(1.0, { d }), &r));
  EXPECT_EQ(r.labels[0].outcome, LabelOutcome::Matched);
  ASSERT_TRUE(loc.processImage(b.image(1.1, { d }), &r));
  EXPECT_EQ(r.labels[0].outcome, LabelOutcome::TrackKept);
  EXPECT_EQ(r.labels[0].id, "L4");
  // The same track now shows the lamp 0.5 m off (inconsistent): not kept, not labelled ...
  auto off = b.see({ 8.4, 0.5, 0.0 }, "L4");
  off.track_id = 7;
  ASSERT_TRUE(loc.processImage(b.image(1.2, { off }), &r));
  EXPECT_EQ(r.labels[0].outcome, LabelOutcome::GateFailed);
  EXPECT_TRUE(r.labels[0].id.empty());
  // ... and its old label is forgotten: the next consistent view is associated afresh.
  ASSERT_TRUE(loc.processImage(b.image(1.3, { d }), &r));
  EXPECT_EQ(r.labels[0].outcome, LabelOutcome::Matched);
  EXPECT_EQ(r.labels[0].id, "L4");
}

TEST(Association, OutOfOrderImageIsLabelledButNotApplied)
{
  Bench b;
  LampLocalizer loc(b.q, LocalizerParams{});
  for (int i = 0; i <= 100; ++i)
    loc.addOdometry(0.1 * i, { 0.1 * i, 0, 0 });  // 1 m/s along x
  loc.initialize(0.0, { 0.0, 0.0, 0.0 }, diag(0.02, 0.01));
  LocalizationResult r;
  ASSERT_TRUE(loc.processImage(b.image(6.0, { b.see({ 6.0, 0, 0 }, "L3") }), &r));
  EXPECT_TRUE(r.corrected);
  const Pose2d before = loc.pose();
  ASSERT_TRUE(loc.processImage(b.image(5.5, { b.see({ 5.5, 0, 0 }, "L3") }), &r));
  EXPECT_TRUE(r.out_of_order);
  EXPECT_FALSE(r.corrected);
  EXPECT_EQ(r.labels[0].id, "L3");
  EXPECT_EQ(r.labels[0].outcome, LabelOutcome::LabelOnly);
  EXPECT_NEAR(r.pose.x, 5.5, 0.02);
  EXPECT_EQ(loc.stats().out_of_order_images, 1u);
  EXPECT_DOUBLE_EQ(loc.pose().x, before.x);
}

TEST(Association, WaitsForOdometryUnlessForced)
{
  Bench b;
  LampLocalizer loc(b.q, LocalizerParams{});
  LocalizationResult r;
  loc.initialize(0.0, { 8.4, 0.0, 0.0 }, diag(0.02, 0.01));
  EXPECT_FALSE(loc.processImage(b.image(1.0, {}), &r)) << "no odometry yet";
  loc.addOdometry(0.0, { 0, 0, 0 });
  loc.addOdometry(0.5, { 0, 0, 0 });
  EXPECT_FALSE(loc.canProcess(1.0));
  EXPECT_FALSE(loc.processImage(b.image(1.0, {}), &r));
  EXPECT_TRUE(loc.processImage(b.image(1.0, {}), &r, true));
}

TEST(Association, InitializeBeforeOdometryAnchorsAtTheFirstSample)
{
  Bench b;
  LampLocalizer loc(b.q, LocalizerParams{});
  loc.initialize(0.0, { 1.0, 2.0, 0.5 }, diag(0.02, 0.01));
  EXPECT_FALSE(loc.canProcess(0.0));
  loc.addOdometry(0.2, { 5.0, -1.0, 1.0 });  // odom frame arbitrary
  loc.addOdometry(0.3, { 5.0, -1.0, 1.0 });
  EXPECT_TRUE(loc.canProcess(0.3));
  LocalizationResult r;
  ASSERT_TRUE(loc.processImage(b.image(0.3, {}), &r));
  EXPECT_NEAR(r.pose.x, 1.0, 1e-9);
  EXPECT_NEAR(r.pose.y, 2.0, 1e-9);
  const Pose2d check = composePose(r.map_T_odom, { 5.0, -1.0, 1.0 });
  EXPECT_NEAR(check.x, 1.0, 1e-9);
  EXPECT_NEAR(check.yaw, 0.5, 1e-9);
}

TEST(LostDetection, KidnappedRobotBecomesLostWithInflatedCovariance)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(37);
  DriveSim sim;
  sim.start = { 0.0, 0.0, 0.0 };
  sim.segments = { { 0.5, 0.0, 30.0 } };
  sim.run(q.map(), rng);
  // Kidnap: from t = 8 s the odometry claims 1.1 m more than the truth (a wheel slipping on a
  // rug for a moment): the lamps then fall between their predictions.
  for (auto& o : sim.odom)
    if (o.t > 8.0)
      o.odom.x += 1.1;
  LampLocalizer loc(q, LocalizerParams{});
  const RunScore sc = replay(loc, sim, diag(0.02, 0.01));
  bool lost = false;
  double lost_sigma = 0.0;
  std::string reason;
  for (const auto& r : sc.results)
  {
    if (r.stamp < 8.0)
    {
      EXPECT_EQ(r.state, LocalizationState::Ok) << r.stamp << " " << r.reason;
    }
    if (r.state == LocalizationState::Lost && !lost)
    {
      lost = true;
      lost_sigma = std::sqrt(r.covariance(0, 0));
      reason = r.reason;
      EXPECT_LT(r.stamp, 9.5) << "lost should be declared within a few frames";
    }
  }
  ASSERT_TRUE(lost);
  EXPECT_NE(reason.find("gate"), std::string::npos) << reason;
  EXPECT_GE(lost_sigma, 0.34);
  EXPECT_EQ(sc.wrong, 0) << "never a wrong label, even while lost";
  // Never a confident wrong pose: a single failed gate changes nothing, but once the gate has
  // failed in degraded_gate_failures images in a row the state is not OK while the error is large,
  // and once LOST the covariance says so.
  int ok_with_large_error = 0;
  for (std::size_t i = 0; i < sc.results.size(); ++i)
  {
    const auto& r = sc.results[i];
    if (sc.errors[i] > 0.2 && r.state == LocalizationState::Ok)
      ++ok_with_large_error;
    if (sc.errors[i] > 0.2 && r.state == LocalizationState::Lost)
    {
      EXPECT_GT(std::sqrt(r.covariance.topLeftCorner<2, 2>().trace()), sc.errors[i] / 3.0) << r.stamp;
    }
  }
  EXPECT_LT(ok_with_large_error, LocalizerParams{}.health.degraded_gate_failures);
  EXPECT_GE(loc.stats().lost_events, 1u);
}

// Without global localization on LOST (global_on_lost false): the local re-acquisition.
TEST(LostDetection, ReacquiresLocallyWhenUnambiguous)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(41);
  DriveSim sim;
  sim.start = { 0.0, 0.0, 0.0 };
  sim.segments = { { 0.5, 0.0, 30.0 } };
  sim.run(q.map(), rng);
  // A 0.4 m odometry jump: outside the tight gate (LOST), but with the widened gate and the
  // inflated covariance the true lamp is the only candidate, so the estimate recovers.
  for (auto& o : sim.odom)
    if (o.t > 8.0)
      o.odom.x += 0.4;
  LocalizerParams p;
  p.global.on_lost = false;
  LampLocalizer loc(q, p);
  const RunScore sc = replay(loc, sim, diag(0.02, 0.01));
  bool lost = false, recovered = false;
  for (const auto& r : sc.results)
  {
    lost |= r.state == LocalizationState::Lost;
    if (lost && r.state == LocalizationState::Ok)
      recovered = true;
  }
  EXPECT_TRUE(lost);
  EXPECT_TRUE(recovered);
  EXPECT_EQ(sc.wrong, 0);
  EXPECT_LT(sc.errors.back(), 0.01);
  EXPECT_EQ(sc.results.back().state, LocalizationState::Ok);
}

// With it (the default): the same jump in a corridor of evenly spaced lamps is, as far as the
// lamps can tell, a carried robot; no lamp is labelled until the corner tells where it is.
TEST(LostDetection, AfterAJumpRelocalizesGloballyAtTheCorner)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(41);
  DriveSim sim;
  sim.start = { 0.0, 0.0, 0.0 };
  sim.segments = { { 0.5, 0.0, 47.0 }, { 0.0, 0.5, M_PI }, { 0.5, 0.0, 12.0 } };
  sim.run(q.map(), rng);
  for (auto& o : sim.odom)
    if (o.t > 8.0)
      o.odom.x += 0.4;
  LampLocalizer loc(q, LocalizerParams{});
  const RunScore sc = replay(loc, sim, diag(0.02, 0.01));
  bool lost = false, recovered = false;
  for (std::size_t i = 0; i < sc.results.size(); ++i)
  {
    const auto& r = sc.results[i];
    lost |= r.state == LocalizationState::Lost;
    if (lost && r.state == LocalizationState::Ok)
      recovered = true;
  }
  EXPECT_TRUE(lost);
  EXPECT_TRUE(recovered);
  EXPECT_EQ(sc.wrong, 0);
  EXPECT_GE(loc.stats().global_commits, 1u);
  EXPECT_LT(sc.errors.back(), 0.01);
  EXPECT_EQ(sc.results.back().state, LocalizationState::Ok);
}

TEST(LostDetection, NoLampsForTooLongIsLost)
{
  const MapQueries q(makeLCorridor());
  std::mt19937 rng(43);
  DriveSim sim;
  sim.start = { 0.0, 0.0, 0.0 };
  sim.segments = { { 0.5, 0.0, 30.0 } };
  for (const auto& l : q.map().lamps)
    if (l.x > 4.0)
      sim.dark.insert(l.id);  // the power fails after L2: 11 m with dark lamps in view
  sim.run(q.map(), rng);
  LampLocalizer loc(q, LocalizerParams{});
  const RunScore sc = replay(loc, sim, diag(0.02, 0.01));
  const auto& last = sc.results.back();
  EXPECT_EQ(last.state, LocalizationState::Lost);
  // The reason is the one LOST was entered with (the uncertainty grows past lost_sigma or the
  // distance without a match passes lost_distance, whichever first), then the global search.
  EXPECT_TRUE(last.reason.find("no lamp matched") != std::string::npos ||
              last.reason.find("position uncertainty") != std::string::npos)
      << last.reason;
  EXPECT_NE(last.reason.find("global localization"), std::string::npos) << last.reason;
  EXPECT_EQ(last.last_lamp, "L2");
  EXPECT_GT(last.since_last_lamp, 10.0);
  EXPECT_GE(std::sqrt(last.covariance(0, 0)), 0.34);
}

TEST(LocalizerParams, ValidationNamesEveryBadParameter)
{
  LocalizerParams p;
  EXPECT_TRUE(LampLocalizer::validate(p).empty());
  p.association.gate_probability = 1.5;
  p.health.lost_distance = -1;
  p.iterations = 0;
  const auto e = LampLocalizer::validate(p);
  ASSERT_GE(e.size(), 3u);
  auto has = [&](const std::string& k) {
    for (const auto& s : e)
      if (s.rfind(k, 0) == 0)
        return true;
    return false;
  };
  EXPECT_TRUE(has("gate_probability"));
  EXPECT_TRUE(has("lost_distance"));
  EXPECT_TRUE(has("iterations"));
  CorrectionMode m;
  EXPECT_TRUE(parseCorrectionMode("reset", &m));
  EXPECT_EQ(m, CorrectionMode::Reset);
  EXPECT_FALSE(parseCorrectionMode("magic", &m));
}
