// rostest node for test/ros/vision_error_map.test: VisionRos with ~error_map_url (a list, file://
// and plain paths) on rendered frames through a known lens; bad maps refuse the start; the
// LampArray's intrinsics as localization applies them (applyLampIntrinsics). Every wait is
// bounded and event-based.
#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/ros/conversions.h"
#include "ceiling_lamp_nav/ros/vision_ros.h"
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/error_map.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/image_encodings.h>

#include <boost/make_shared.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

//! Barrel k1 = -0.28 plus tangential terms, decentred; K is the frame E corrects to.
CameraModel lens(int width, int height)
{
  CameraModel m = referenceWideLens(width, height);
  m.p1 = 0.0012;
  m.p2 = -0.0007;
  m.cx += 0.02 * width;
  m.cy -= 0.015 * height;
  m.pcx = m.cx;
  m.pcy = m.cy;  // P keeps referenceWideLens's smaller focal length: camera_info's frame differs from K
  return m;
}

CameraModel withPEqualK(CameraModel m)
{
  m.pfx = m.fx;
  m.pfy = m.fy;
  m.pcx = m.cx;
  m.pcy = m.cy;
  return m;
}

std::string tempDir()
{
  char tmpl[] = "/tmp/test_vision_error_map_XXXXXX";
  return mkdtemp(tmpl);
}

struct Frame
{
  sensor_msgs::ImagePtr image;
  sensor_msgs::CameraInfoPtr info;
  LampTruth truth_k, truth_p;  //!< the lamp in K's frame and in camera_info's P frame
};

Frame render(const CameraModel& cam, uint32_t stamp_s)
{
  CeilingRenderer renderer(cam);
  CeilingScene scene;
  scene.lamps.push_back(CeilingLamp{});
  std::mt19937 rng(stamp_s);
  Frame f;
  f.image = boost::make_shared<sensor_msgs::Image>();
  f.image->header.stamp = ros::Time(stamp_s, 0);
  f.image->header.frame_id = "camera_optical_frame";
  f.image->width = static_cast<uint32_t>(cam.width);
  f.image->height = static_cast<uint32_t>(cam.height);
  f.image->step = f.image->width;
  f.image->encoding = sensor_msgs::image_encodings::MONO8;
  f.image->data.resize(static_cast<size_t>(cam.width) * cam.height);
  const Eigen::Isometry3d pose = upwardCameraPose(0.35, -0.2, 0.4, 0.4);
  renderer.render(scene, pose, RenderOptions(), rng, f.image->data.data(), static_cast<size_t>(cam.width));
  f.info = boost::make_shared<sensor_msgs::CameraInfo>();
  cameraModelToMsg(cam, *f.info);
  f.info->header = f.image->header;
  f.truth_k = projectLamp(withPEqualK(cam), pose, scene.lamps[0]);
  f.truth_p = projectLamp(cam, pose, scene.lamps[0]);
  return f;
}

class Lamps
{
public:
  explicit Lamps(const std::string& ns) { sub_ = nh_.subscribe(ns + "/vision/lamps", 10, &Lamps::cb, this); }
  //! The LampArray of this stamp, spinning until it comes (bounded).
  const ceiling_lamp_nav::LampArray* await(uint32_t stamp_s)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && ros::WallTime::now() < end && !got_.count(stamp_s))
    {
      ros::spinOnce();
      ros::WallDuration(0.005).sleep();
    }
    return got_.count(stamp_s) ? &got_[stamp_s] : nullptr;
  }
  bool connected() const { return sub_.getNumPublishers() > 0; }

private:
  void cb(const ceiling_lamp_nav::LampArrayConstPtr& m) { got_[m->header.stamp.sec] = *m; }
  ros::NodeHandle nh_;
  ros::Subscriber sub_;
  std::map<uint32_t, ceiling_lamp_nav::LampArray> got_;
};

bool waitConnected(const Lamps& l)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(20.0);
  while (ros::ok() && ros::WallTime::now() < end && !l.connected())
  {
    ros::spinOnce();
    ros::WallDuration(0.01).sleep();
  }
  return l.connected();
}

}  // namespace

TEST(VisionErrorMap, FramesOfTheMapsSizeAreMeasuredThroughEAndCarryItsIntrinsics)
{
  const std::string dir = tempDir();
  const CameraModel low = lens(176, 144), high = lens(352, 288);
  const ErrorMap e_low = errorMapFromCamera(low);
  saveErrorMap(e_low, dir + "/e_low.yaml");
  ros::NodeHandle pnh("~good");
  pnh.setParam("error_map_url", std::vector<std::string>{ "file://" + dir + "/e_low.yaml" });
  pnh.setParam("lamp_distance", 2.5);
  VisionRos vision(ros::NodeHandle("good"), pnh, "good");
  ASSERT_TRUE(vision.startupErrors().empty()) << vision.startupErrors().front();
  Lamps lamps("good");
  ASSERT_TRUE(waitConnected(lamps));

  // 176x144: through E, lamps in K's frame, intrinsics = the map's ideal ones
  const Frame a = render(low, 100);
  ASSERT_TRUE(a.truth_k.fully_visible);
  vision.imageCb(a.image, a.info);
  const ceiling_lamp_nav::LampArray* la = lamps.await(100);
  ASSERT_NE(la, nullptr);
  ASSERT_EQ(la->lamps.size(), 1u);
  ASSERT_EQ(la->intrinsics.size(), 4u);
  EXPECT_DOUBLE_EQ(la->intrinsics[0], e_low.fx);
  EXPECT_DOUBLE_EQ(la->intrinsics[1], e_low.fy);
  EXPECT_DOUBLE_EQ(la->intrinsics[2], e_low.cx);
  EXPECT_DOUBLE_EQ(la->intrinsics[3], e_low.cy);
  EXPECT_LT(std::hypot(la->lamps[0].u - a.truth_k.u, la->lamps[0].v - a.truth_k.v), 0.5);
  EXPECT_GT(std::hypot(a.truth_k.u - a.truth_p.u, a.truth_k.v - a.truth_p.v), 3.0) << "the frames differ";

  // 352x288: no map of that size, camera_info's P frame, no intrinsics
  const Frame b = render(high, 101);
  vision.imageCb(b.image, b.info);
  const ceiling_lamp_nav::LampArray* lb = lamps.await(101);
  ASSERT_NE(lb, nullptr);
  ASSERT_EQ(lb->lamps.size(), 1u);
  EXPECT_TRUE(lb->intrinsics.empty());
  EXPECT_LT(std::hypot(lb->lamps[0].u - b.truth_p.u, lb->lamps[0].v - b.truth_p.v), 0.5);

  // Localization reads the lamps with the intrinsics they carry, camera_info's P otherwise.
  CameraModel as_localization = low;
  std::string why;
  ASSERT_TRUE(applyLampIntrinsics(*la, as_localization, &why)) << why;
  EXPECT_DOUBLE_EQ(as_localization.pfx, e_low.fx);
  EXPECT_DOUBLE_EQ(as_localization.pcy, e_low.cy);
  EXPECT_DOUBLE_EQ(as_localization.k1, low.k1) << "K and D kept: they locate the raw border";
  CameraModel untouched = high;
  ASSERT_TRUE(applyLampIntrinsics(*lb, untouched, &why));
  EXPECT_EQ(untouched, high);
  ceiling_lamp_nav::LampArray broken = *la;
  broken.intrinsics.pop_back();
  EXPECT_FALSE(applyLampIntrinsics(broken, untouched, &why));
  EXPECT_NE(why.find("intrinsics has 3 values"), std::string::npos) << why;
  std::system(("rm -rf " + dir).c_str());
}

TEST(VisionErrorMap, AMapThatCannotBeUsedStopsTheStartNamingEveryProblem)
{
  const std::string dir = tempDir();
  ErrorMap m = errorMapFromCamera(lens(176, 144));
  saveErrorMap(m, dir + "/good.yaml");
  {
    std::ofstream(dir + "/bad.yaml") << "image_width: 4\nimage_height: 3\n";
  }
  ros::NodeHandle pnh("~bad");
  pnh.setParam("error_map_url",
               std::vector<std::string>{ dir + "/bad.yaml", "file://" + dir + "/absent.yaml", "http://x/e.yaml" });
  VisionRos vision(ros::NodeHandle("bad"), pnh, "bad");
  const std::vector<std::string>& e = vision.startupErrors();
  std::string all;
  for (const std::string& s : e)
    all += s + "\n";
  EXPECT_NE(all.find(dir + "/bad.yaml: camera_matrix: missing required key"), std::string::npos) << all;
  EXPECT_NE(all.find(dir + "/bad.yaml: error_u: missing required key"), std::string::npos) << all;
  EXPECT_NE(all.find(dir + "/absent.yaml: cannot open"), std::string::npos) << all;
  EXPECT_NE(all.find("'http://x/e.yaml': only file://, package:// or a plain path"), std::string::npos) << all;
  EXPECT_NE(all.find("parameter error_map_url"), std::string::npos) << all;
  Lamps lamps("bad");
  ros::WallDuration(0.2).sleep();
  ros::spinOnce();
  EXPECT_FALSE(lamps.connected()) << "a nodelet that refused to start publishes nothing";

  // Two maps of one size, and a value that is no URL.
  ros::NodeHandle pnh2("~twice");
  pnh2.setParam("error_map_url", std::vector<std::string>{ dir + "/good.yaml", dir + "/good.yaml" });
  VisionRos twice(ros::NodeHandle("twice"), pnh2, "twice");
  ASSERT_EQ(twice.startupErrors().size(), 1u);
  EXPECT_NE(twice.startupErrors()[0].find("two error maps for 176x144"), std::string::npos) << twice.startupErrors()[0];
  ros::NodeHandle pnh3("~number");
  pnh3.setParam("error_map_url", 3);
  VisionRos number(ros::NodeHandle("number"), pnh3, "number");
  ASSERT_EQ(number.startupErrors().size(), 1u);
  EXPECT_NE(number.startupErrors()[0].find("expected a URL or a list of URLs"), std::string::npos);
  // A plain string (one map) is fine.
  ros::NodeHandle pnh4("~one");
  pnh4.setParam("error_map_url", dir + "/good.yaml");
  VisionRos one(ros::NodeHandle("one"), pnh4, "one");
  EXPECT_TRUE(one.startupErrors().empty());
  std::system(("rm -rf " + dir).c_str());
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "vision_error_map_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
