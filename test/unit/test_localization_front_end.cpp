// LocalizationFrontEnd: images wait for the odometry at their stamp, one answer per image in
// order, the start pose and initial poses; time is passed in, never read from a clock.
#include "ceiling_lamp_nav/localization/localization_front_end.h"

#include "localization_test_support.h"

#include <gtest/gtest.h>

using namespace ceiling_lamp_nav;
using namespace ceiling_lamp_nav::test;

namespace
{
struct Fixture
{
  MapQueries queries{ makeLCorridor() };
  CameraGeometry camera = makeCamera();
  LocalizationFrontEndParams fe;
  std::vector<FrontEndOutput> outputs;
  std::vector<double> output_stamps;

  std::unique_ptr<LocalizationFrontEnd> make(const Pose2d& start = Pose2d{ 0.0, 0.0, 0.0 })
  {
    auto f = std::make_unique<LocalizationFrontEnd>(queries, LocalizerParams{}, fe, start);
    f->setSink([this](const LampImage& image, const FrontEndOutput& out) {
      outputs.push_back(out);
      output_stamps.push_back(image.stamp);
    });
    return f;
  }
  //! The lamps a robot standing at `robot` sees (no noise).
  LampImage image(double stamp, const Pose2d& robot)
  {
    LampImage im;
    im.stamp = stamp;
    im.camera = camera;
    std::mt19937 rng(1);
    for (const MapLamp& l : queries.map().lamps)
      if (auto d = observe(camera, robot, CeilingThing{ l.x, l.y, l.z, l.yaw, l.length, l.width, l.id }, 0.0, rng))
        im.lamps.push_back(*d);
    return im;
  }
};
}  // namespace

TEST(LocalizationFrontEnd, AnImageWaitsForTheOdometryThatCoversItsStamp)
{
  Fixture f;
  auto fe = f.make();
  fe->addOdometry(10.00, Pose2d{ 0.0, 0.0, 0.0 }, 10.00);
  fe->addOdometry(10.02, Pose2d{ 0.01, 0.0, 0.0 }, 10.02);
  // The image at 10.03 is within odom_max_extrapolation of the newest odometry but not covered:
  // it waits rather than extrapolate.
  fe->addImage(f.image(10.03, Pose2d{ 0.015, 0.0, 0.0 }), 10.025);
  EXPECT_TRUE(f.outputs.empty());
  EXPECT_EQ(fe->pending(), 1u);
  fe->addOdometry(10.04, Pose2d{ 0.02, 0.0, 0.0 }, 10.04);
  ASSERT_EQ(f.outputs.size(), 1u);
  EXPECT_EQ(f.outputs[0].sequence, 0u);
  EXPECT_FALSE(f.outputs[0].forced);
  EXPECT_TRUE(f.outputs[0].processed);
  EXPECT_NEAR(f.outputs[0].result.pose.x, 0.015, 1e-3);  // interpolated odometry, lamps agree
  EXPECT_EQ(fe->stats().images, 1u);
}

TEST(LocalizationFrontEnd, ALaterImageMovesTheStreamOnInOrder)
{
  Fixture f;
  auto fe = f.make();
  fe->addOdometry(10.00, Pose2d{}, 10.00);
  fe->addImage(f.image(10.01, Pose2d{}), 10.01);
  EXPECT_TRUE(f.outputs.empty());
  fe->addImage(f.image(10.02, Pose2d{}), 10.02);  // the first one goes, extrapolated
  ASSERT_EQ(f.outputs.size(), 1u);
  EXPECT_EQ(f.output_stamps[0], 10.01);
  fe->addOdometry(10.03, Pose2d{}, 10.03);
  ASSERT_EQ(f.outputs.size(), 2u);
  EXPECT_EQ(f.outputs[1].sequence, 1u);
  EXPECT_EQ(f.output_stamps[1], 10.02);
}

TEST(LocalizationFrontEnd, WaitIsBoundedByOdomWaitInTheCallersTime)
{
  Fixture f;
  f.fe.odom_wait = 0.3;
  auto fe = f.make();
  fe->addOdometry(10.00, Pose2d{}, 10.00);
  fe->addImage(f.image(10.02, Pose2d{}), 10.02);  // extrapolation would reach it
  fe->poll(10.2);
  EXPECT_TRUE(f.outputs.empty()) << "processed before odom_wait";
  fe->poll(10.33);
  ASSERT_EQ(f.outputs.size(), 1u);
  EXPECT_FALSE(f.outputs[0].forced);  // extrapolated, not forced

  // Newer than odometry + extrapolation: forced by poll once it has waited, never before.
  fe->addImage(f.image(11.0, Pose2d{}), 10.4);
  fe->poll(10.5);
  EXPECT_EQ(f.outputs.size(), 1u);
  fe->addOdometry(10.05, Pose2d{}, 10.6);  // odometry that does not reach the image: still waits
  EXPECT_EQ(f.outputs.size(), 1u);
  fe->poll(10.8);
  ASSERT_EQ(f.outputs.size(), 2u);
  EXPECT_TRUE(f.outputs[1].forced);
  EXPECT_EQ(fe->stats().forced, 1u);
}

TEST(LocalizationFrontEnd, WithoutOdometryTheImageIsAnsweredWithTheCurrentEstimate)
{
  Fixture f;
  auto fe = f.make(Pose2d{ 1.0, 2.0, 0.5 });
  LampImage im = f.image(5.0, Pose2d{});
  const std::size_t n = im.lamps.size();
  fe->addImage(std::move(im), 5.0);
  fe->poll(5.5);
  ASSERT_EQ(f.outputs.size(), 1u);
  EXPECT_FALSE(f.outputs[0].processed);
  EXPECT_EQ(f.outputs[0].result.reason, "no odometry received yet");
  EXPECT_EQ(f.outputs[0].result.labels.size(), n);
  EXPECT_EQ(f.outputs[0].result.pose.x, 1.0);  // the start pose, initialized at the image's stamp
  EXPECT_EQ(f.outputs[0].result.pose.yaw, 0.5);
  EXPECT_EQ(fe->stats().unprocessed, 1u);
}

TEST(LocalizationFrontEnd, StartPoseAndInitialPoseWithTheCovarianceFloor)
{
  Fixture f;
  f.fe.initial_sigma_xy = 0.02;
  f.fe.initial_sigma_yaw = 0.01;
  auto fe = f.make(Pose2d{ 0.0, 0.0, 0.0 });
  fe->addOdometry(10.0, Pose2d{}, 10.0);
  EXPECT_TRUE(fe->localizer().initialized());
  EXPECT_DOUBLE_EQ(fe->localizer().covariance()(0, 0), 0.02 * 0.02);

  fe->initialPose(5.0, Pose2d{ 2.4, 0.0, 0.0 }, Eigen::Matrix3d::Zero());  // older than the state: moved up
  EXPECT_EQ(fe->localizer().stamp(), 10.0);
  EXPECT_EQ(fe->localizer().pose().x, 2.4);
  EXPECT_EQ(fe->localizer().covariance()(0, 0), 0.02 * 0.02);
  EXPECT_EQ(fe->localizer().covariance()(2, 2), 0.01 * 0.01);
  fe->initialPose(10.0, Pose2d{ 2.4, 0.0, 0.0 }, Eigen::Vector3d(0.25, 0.25, 0.07).asDiagonal());
  EXPECT_EQ(fe->localizer().covariance()(1, 1), 0.25);
}

TEST(LocalizationFrontEnd, FlushAnswersEveryWaitingImageAndTheLookupSeesEachStamp)
{
  Fixture f;
  auto fe = f.make();
  std::vector<double> looked_up;
  fe->setOdometryLookup([&](double stamp) { looked_up.push_back(stamp); });
  fe->addOdometrySample(10.0, Pose2d{});
  fe->addImage(f.image(10.5, Pose2d{}), 10.5);
  EXPECT_TRUE(f.outputs.empty());
  ASSERT_FALSE(looked_up.empty());
  EXPECT_EQ(looked_up.back(), 10.5);
  fe->flush();
  ASSERT_EQ(f.outputs.size(), 1u);
  EXPECT_TRUE(f.outputs[0].forced);
  EXPECT_EQ(fe->pending(), 0u);
}

TEST(LocalizationFrontEnd, OlderOdometryIsRefusedAndCounted)
{
  Fixture f;
  auto fe = f.make();
  EXPECT_TRUE(fe->addOdometry(10.0, Pose2d{}, 10.0));
  EXPECT_FALSE(fe->addOdometry(9.0, Pose2d{}, 10.0));
  EXPECT_EQ(fe->stats().odom_refused, 1u);
}
