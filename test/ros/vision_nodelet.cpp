// rostest node for test/ros/vision_nodelet.test: drives the vision nodelet (running in its own
// manager) with rendered ceiling frames in every accepted encoding and with malformed messages,
// and checks vision/lamps, /diagnostics and the lazy debug image. Every wait is bounded and
// event-based (a message or a counter), never a sleep deciding pass or fail.
#include "ceiling_lamp_nav/DroppedFrame.h"
#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"
#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/ros/conversions.h"
#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/rectifier.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

constexpr double kTimeout = 20.0;  // (s) per awaited event; generous for a loaded CI machine

struct Fixture
{
  ros::NodeHandle nh;
  ros::Publisher image_pub, info_pub;
  ros::Subscriber lamps_sub, diag_sub, dropped_sub;
  std::mutex mutex;
  std::map<uint64_t, ceiling_lamp_nav::LampArray> lamps;  // by stamp (ns)
  std::map<uint64_t, ceiling_lamp_nav::DroppedFrame> dropped;  // vision/dropped, by stamp (ns)
  std::map<std::string, std::string> diag;                // last "Lamp detection" status values
  //! last "Lamp detection" values of the tf test's nodelets, by namespace ("tfs", "tfd")
  std::map<std::string, std::map<std::string, std::string>> tf_diag;
  std::map<std::string, int> tf_diag_count;  // statuses received, by namespace
  int diag_count = 0;
  uint32_t next_stamp_s = 1000;

  Fixture()
  {
    image_pub = nh.advertise<sensor_msgs::Image>("camera/image_raw", 50);
    info_pub = nh.advertise<sensor_msgs::CameraInfo>("camera/camera_info", 50);
    lamps_sub = nh.subscribe("vision/lamps", 100, &Fixture::lampsCb, this);
    diag_sub = nh.subscribe("/diagnostics", 100, &Fixture::diagCb, this);
    dropped_sub = nh.subscribe("vision/dropped", 100, &Fixture::droppedCb, this);
  }

  void droppedCb(const ceiling_lamp_nav::DroppedFrameConstPtr& m)
  {
    std::lock_guard<std::mutex> l(mutex);
    dropped[m->header.stamp.toNSec()] = *m;
  }

  void lampsCb(const ceiling_lamp_nav::LampArrayConstPtr& m)
  {
    std::lock_guard<std::mutex> l(mutex);
    lamps[m->header.stamp.toNSec()] = *m;
  }

  void diagCb(const diagnostic_msgs::DiagnosticArrayConstPtr& m)
  {
    std::lock_guard<std::mutex> l(mutex);
    for (const auto& s : m->status)
    {
      const std::string suffix = "Lamp detection";
      // (the nodelets of the tf test, in tfs/ and tfd/, report too)
      const bool tf_test = s.name.find("tfs") != std::string::npos || s.name.find("tfd") != std::string::npos;
      const bool detection = s.name.size() >= suffix.size() &&
                             s.name.compare(s.name.size() - suffix.size(), suffix.size(), suffix) == 0;
      if (tf_test && detection)
      {
        const std::string ns = s.name.find("tfs") != std::string::npos ? "tfs" : "tfd";
        auto& values = tf_diag[ns];
        ++tf_diag_count[ns];
        values.clear();
        for (const auto& kv : s.values)
          values[kv.key] = kv.value;
      }
      if (!tf_test && detection)
      {
        diag.clear();
        for (const auto& kv : s.values)
          diag[kv.key] = kv.value;
        ++diag_count;
      }
    }
  }

  //! Spins until pred() holds or the timeout passes; returns pred().
  bool waitFor(const std::function<bool()>& pred, double timeout = kTimeout)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < end)
    {
      {
        std::lock_guard<std::mutex> l(mutex);
        if (pred())
          return true;
      }
      ros::WallDuration(0.005).sleep();
    }
    std::lock_guard<std::mutex> l(mutex);
    return pred();
  }

  uint64_t diagValue(const std::string& key)
  {
    auto it = diag.find(key);
    return it == diag.end() ? 0 : std::stoull(it->second);
  }

  bool connected()
  {
    return waitFor([&] {
      return image_pub.getNumSubscribers() > 0 && info_pub.getNumSubscribers() > 0 && lamps_sub.getNumPublishers() > 0 &&
             diag_count > 0;
    });
  }

  ros::Time nextStamp() { return ros::Time(next_stamp_s++, 250000000); }

  void publish(const sensor_msgs::ImagePtr& image, const sensor_msgs::CameraInfoPtr& info)
  {
    info->header = image->header;
    info_pub.publish(info);
    image_pub.publish(image);
  }
};

Fixture* g_fx = nullptr;

// The rendered scene: one lamp fully in view, with the simulator's reference wide lens.
struct Scene
{
  CameraModel camera = referenceWideLens();
  Eigen::Isometry3d pose = upwardCameraPose(0.0, 0.0, 0.0, 0.4);
  CeilingScene ceiling;
  CeilingLamp lamp;
  LampTruth truth;
  std::vector<uint8_t> grey;

  Scene()
  {
    lamp.x = 0.25;
    lamp.y = -0.15;
    lamp.yaw = 0.4;
    ceiling.lamps.push_back(lamp);
    truth = projectLamp(camera, pose, lamp);
    CeilingRenderer renderer(camera);
    std::mt19937 rng(3);
    grey.assign(static_cast<size_t>(camera.width) * camera.height, 0);
    renderer.render(ceiling, pose, RenderOptions(), rng, grey.data(), static_cast<size_t>(camera.width));
  }

  sensor_msgs::CameraInfoPtr info() const
  {
    auto i = boost::make_shared<sensor_msgs::CameraInfo>();
    cameraModelToMsg(camera, *i);
    return i;
  }

  //! The frame in `format`, rows padded by `padding` bytes; grey replicated / neutral chroma.
  sensor_msgs::ImagePtr image(PixelFormat format, uint32_t padding, const ros::Time& stamp) const
  {
    auto m = boost::make_shared<sensor_msgs::Image>();
    m->header.stamp = stamp;
    m->header.frame_id = "test_camera_optical";
    m->width = static_cast<uint32_t>(camera.width);
    m->height = static_cast<uint32_t>(camera.height);
    m->encoding = toEncoding(format);
    const int bpp = bytesPerPixel(format);
    m->step = m->width * static_cast<uint32_t>(bpp) + padding;
    m->data.assign(static_cast<size_t>(m->step) * m->height, 0xAB);
    for (uint32_t v = 0; v < m->height; ++v)
    {
      uint8_t* d = m->data.data() + static_cast<size_t>(v) * m->step;
      const uint8_t* s = grey.data() + static_cast<size_t>(v) * m->width;
      for (uint32_t u = 0; u < m->width; ++u)
      {
        switch (format)
        {
          case PixelFormat::Mono8:
            d[u] = s[u];
            break;
          case PixelFormat::Uyvy:
            d[2 * u] = static_cast<uint8_t>(u % 2 ? 200 : 30);  // chroma must not leak into luma
            d[2 * u + 1] = s[u];
            break;
          case PixelFormat::Yuyv:
            d[2 * u] = s[u];
            d[2 * u + 1] = static_cast<uint8_t>(u % 2 ? 200 : 30);
            break;
          case PixelFormat::Rgb8:
          case PixelFormat::Bgr8:
            d[3 * u] = d[3 * u + 1] = d[3 * u + 2] = s[u];
            break;
        }
      }
    }
    return m;
  }
};

const Scene& scene()
{
  static const Scene s;
  return s;
}

}  // namespace

TEST(VisionNodelet, LampsInEveryEncodingCarryTheImageHeader)
{
  Fixture& fx = *g_fx;
  ASSERT_TRUE(fx.connected()) << "vision nodelet did not connect to the test topics";
  const Scene& sc = scene();
  ASSERT_TRUE(sc.truth.fully_visible);

  struct Variant
  {
    PixelFormat format;
    uint32_t padding;
  };
  const Variant variants[] = { { PixelFormat::Mono8, 0 }, { PixelFormat::Mono8, 8 }, { PixelFormat::Uyvy, 0 },
                               { PixelFormat::Yuyv, 4 },  { PixelFormat::Rgb8, 0 },  { PixelFormat::Bgr8, 3 } };
  std::vector<ceiling_lamp_nav::LampArray> results;
  for (const Variant& var : variants)
  {
    const ros::Time stamp = fx.nextStamp();
    sensor_msgs::ImagePtr img = sc.image(var.format, var.padding, stamp);
    img->header.seq = 4242;
    fx.publish(img, sc.info());
    const uint64_t key = stamp.toNSec();
    ASSERT_TRUE(fx.waitFor([&] { return fx.lamps.count(key) > 0; }))
        << "no vision/lamps for a " << toEncoding(var.format) << " frame (padding " << var.padding << ")";
    std::lock_guard<std::mutex> l(fx.mutex);
    const ceiling_lamp_nav::LampArray& out = fx.lamps[key];
    EXPECT_EQ(out.header.stamp, stamp);
    EXPECT_EQ(out.header.frame_id, "test_camera_optical");
    ASSERT_EQ(out.lamps.size(), 1u) << toEncoding(var.format);
    const auto& lamp = out.lamps[0];
    EXPECT_TRUE(lamp.id.empty());
    EXPECT_FALSE(lamp.partial);
    EXPECT_NEAR(lamp.u, sc.truth.u, 1.5) << toEncoding(var.format);
    EXPECT_NEAR(lamp.v, sc.truth.v, 1.5) << toEncoding(var.format);
    EXPECT_NEAR(lamp.theta, sc.truth.theta, 0.03) << toEncoding(var.format);
    EXPECT_GT(lamp.area, 3000u);
    results.push_back(out);
  }
  // The luminance of every variant is the same bytes: the detector must see the same frame.
  for (size_t i = 1; i < results.size(); ++i)
  {
    EXPECT_DOUBLE_EQ(results[i].lamps[0].u, results[0].lamps[0].u) << "variant " << i;
    EXPECT_DOUBLE_EQ(results[i].lamps[0].v, results[0].lamps[0].v) << "variant " << i;
    EXPECT_EQ(results[i].lamps[0].area, results[0].lamps[0].area) << "variant " << i;
  }
  // The same lamp in consecutive frames keeps its track id.
  EXPECT_NE(results.back().lamps[0].track_id, 0u);
  EXPECT_EQ(results.back().lamps[0].track_id, results.front().lamps[0].track_id);
}

TEST(VisionNodelet, EmptyFramesStillGetALampArray)
{
  Fixture& fx = *g_fx;
  ASSERT_TRUE(fx.connected());
  const Scene& sc = scene();
  sensor_msgs::ImagePtr img = sc.image(PixelFormat::Mono8, 0, fx.nextStamp());
  std::fill(img->data.begin(), img->data.end(), 40);  // a dark ceiling, no lamp
  fx.publish(img, sc.info());
  const uint64_t key = img->header.stamp.toNSec();
  ASSERT_TRUE(fx.waitFor([&] { return fx.lamps.count(key) > 0; }));
  std::lock_guard<std::mutex> l(fx.mutex);
  EXPECT_TRUE(fx.lamps[key].lamps.empty());
  EXPECT_EQ(fx.lamps[key].header.stamp, img->header.stamp);
}

TEST(VisionNodelet, MalformedAndUnsupportedFramesAreDroppedAndCounted)
{
  Fixture& fx = *g_fx;
  ASSERT_TRUE(fx.connected());
  const Scene& sc = scene();

  struct Bad
  {
    std::string what, counter;
    std::function<void(sensor_msgs::Image&, sensor_msgs::CameraInfo&)> spoil;
  };
  const std::vector<Bad> bad = {
    { "data shorter than step*height", "Dropped: malformed image",
      [](sensor_msgs::Image& i, sensor_msgs::CameraInfo&) { i.data.resize(i.data.size() - 1); } },
    { "step smaller than a row", "Dropped: malformed image",
      [](sensor_msgs::Image& i, sensor_msgs::CameraInfo&) { i.step = i.width - 1; } },
    { "zero size", "Dropped: malformed image",
      [](sensor_msgs::Image& i, sensor_msgs::CameraInfo&) {
        i.width = 0;
        i.step = 0;
        i.data.clear();
      } },
    { "odd width for 4:2:2", "Dropped: malformed image",
      [](sensor_msgs::Image& i, sensor_msgs::CameraInfo& c) {
        i.encoding = "yuv422";
        i.width = 351;
        i.step = 702;
        i.data.assign(702u * i.height, 128);
        c.width = 351;
      } },
    { "size disagreeing with camera_info", "Dropped: size differs from camera_info",
      [](sensor_msgs::Image&, sensor_msgs::CameraInfo& c) { c.width = 640; } },
    { "degenerate intrinsics", "Dropped: bad camera_info",
      [](sensor_msgs::Image&, sensor_msgs::CameraInfo& c) { c.K[0] = 0.0; } },
    { "non-finite intrinsics", "Dropped: bad camera_info",
      [](sensor_msgs::Image&, sensor_msgs::CameraInfo& c) { c.P[5] = std::nan(""); } },
    { "all-zero camera_info intrinsics", "Dropped: bad camera_info",
      [](sensor_msgs::Image&, sensor_msgs::CameraInfo& c) {
        c.K.fill(0.0);
        c.P.fill(0.0);
        c.R.fill(0.0);
        c.D.assign(5, 0.0);
      } },
    { "non-finite distortion", "Dropped: bad camera_info",
      [](sensor_msgs::Image&, sensor_msgs::CameraInfo& c) { c.D.assign(5, 0.0); c.D[1] = std::nan(""); } },
    { "distortion model not plumb_bob", "Dropped: bad camera_info",
      [](sensor_msgs::Image&, sensor_msgs::CameraInfo& c) {
        c.distortion_model = "equidistant";
        c.D.assign(4, 0.01);
      } },
    { "unknown encoding", "Dropped: bad encoding",
      [](sensor_msgs::Image& i, sensor_msgs::CameraInfo&) { i.encoding = "bayer_rggb8"; } },
    { "16-bit encoding", "Dropped: bad encoding",
      [](sensor_msgs::Image& i, sensor_msgs::CameraInfo&) { i.encoding = "mono16"; } },
  };

  ASSERT_TRUE(fx.waitFor([&] { return fx.diag.count("Frames dropped") > 0; })) << "no diagnostics from vision";
  std::vector<uint64_t> bad_stamps;
  for (const Bad& b : bad)
  {
    uint64_t before_cause = 0, before_total = 0;
    {
      std::lock_guard<std::mutex> l(fx.mutex);
      before_cause = fx.diagValue(b.counter);
      before_total = fx.diagValue("Frames dropped");
    }
    sensor_msgs::ImagePtr img = sc.image(PixelFormat::Mono8, 0, fx.nextStamp());
    sensor_msgs::CameraInfoPtr info = sc.info();
    b.spoil(*img, *info);
    fx.publish(img, info);
    bad_stamps.push_back(img->header.stamp.toNSec());
    EXPECT_TRUE(fx.waitFor([&] { return fx.diagValue(b.counter) == before_cause + 1; }))
        << b.what << ": '" << b.counter << "' did not count it";
    // Announced at once on vision/dropped with the image's header and the cause.
    const uint64_t stamp = img->header.stamp.toNSec();
    EXPECT_TRUE(fx.waitFor([&] { return fx.dropped.count(stamp) > 0; })) << b.what << ": not announced on vision/dropped";
    std::lock_guard<std::mutex> l(fx.mutex);
    EXPECT_EQ(fx.diagValue("Frames dropped"), before_total + 1) << b.what;
    EXPECT_EQ(fx.diagValue(b.counter), before_cause + 1) << b.what;
    if (fx.dropped.count(stamp))
    {
      EXPECT_EQ(fx.dropped[stamp].header.frame_id, img->header.frame_id) << b.what;
      EXPECT_EQ("Dropped: " + fx.dropped[stamp].cause, b.counter) << b.what;
      EXPECT_FALSE(fx.dropped[stamp].reason.empty()) << b.what;
    }
  }
  // A good frame after the bad ones is processed (nothing was left in a bad state), and no bad
  // frame produced a LampArray.
  sensor_msgs::ImagePtr good = sc.image(PixelFormat::Mono8, 0, fx.nextStamp());
  fx.publish(good, sc.info());
  const uint64_t key = good->header.stamp.toNSec();
  ASSERT_TRUE(fx.waitFor([&] { return fx.lamps.count(key) > 0; }));
  std::lock_guard<std::mutex> l(fx.mutex);
  EXPECT_EQ(fx.lamps[key].lamps.size(), 1u);
  EXPECT_EQ(fx.dropped.count(key), 0u) << "a good frame was announced as dropped";
  for (uint64_t s : bad_stamps)
    EXPECT_EQ(fx.lamps.count(s), 0u) << "a dropped frame was published (stamp " << s << " ns)";
}

TEST(VisionNodelet, ImageRectOnlyWhileSubscribedWithTheRectifiersPixels)
{
  Fixture& fx = *g_fx;
  ASSERT_TRUE(fx.connected());
  const Scene& sc = scene();
  auto processOne = [&]() {
    sensor_msgs::ImagePtr img = sc.image(PixelFormat::Mono8, 0, fx.nextStamp());
    fx.publish(img, sc.info());
    const uint64_t key = img->header.stamp.toNSec();
    return fx.waitFor([&] { return fx.lamps.count(key) > 0; }) ? img : sensor_msgs::ImagePtr();
  };
  auto diagCaughtUp = [&] { return fx.diagValue("Frames processed") >= fx.lamps.size(); };
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(processOne());
  ASSERT_TRUE(fx.waitFor(diagCaughtUp));
  uint64_t before = 0;
  {
    std::lock_guard<std::mutex> l(fx.mutex);
    before = fx.diagValue("Rectified images published (camera/image_rect)");
  }
  EXPECT_EQ(before, 0u) << "image_rect made with nobody subscribed";

  std::vector<sensor_msgs::ImageConstPtr> rect;
  std::mutex rect_mutex;
  ros::Subscriber sub = fx.nh.subscribe<sensor_msgs::Image>("camera/image_rect", 10, [&](const sensor_msgs::ImageConstPtr& m) {
    std::lock_guard<std::mutex> l(rect_mutex);
    rect.push_back(m);
  });
  ASSERT_TRUE(fx.waitFor([&] { return sub.getNumPublishers() > 0; }));
  // The publisher side may see the connection a moment later: frames until one comes back.
  sensor_msgs::ImageConstPtr got, sent;
  for (int i = 0; i < 50 && !got; ++i)
  {
    sensor_msgs::ImagePtr img = processOne();
    ASSERT_TRUE(img);
    fx.waitFor([&] {
      std::lock_guard<std::mutex> l(rect_mutex);
      for (const auto& r : rect)
        if (r->header.stamp == img->header.stamp)
          got = r;
      return got != nullptr;
    }, 0.5);
    sent = img;
  }
  ASSERT_TRUE(got) << "no camera/image_rect while subscribed";
  EXPECT_EQ(got->header.frame_id, sent->header.frame_id);
  EXPECT_EQ(got->encoding, "mono8");
  EXPECT_EQ(got->width, sent->width);
  EXPECT_EQ(got->height, sent->height);
  ASSERT_EQ(got->step, got->width);
  // The pixels of ViSP's remap with the maps of the camera_info's lens.
  Rectifier r;
  r.build(sc.camera);
  std::vector<uint8_t> expected(static_cast<size_t>(sc.camera.width) * sc.camera.height);
  r.rectify(GrayView{ sc.grey.data(), sc.camera.width, sc.camera.height, static_cast<size_t>(sc.camera.width) },
            expected.data());
  EXPECT_TRUE(got->data == expected);

  sub.shutdown();
  ASSERT_TRUE(fx.waitFor([&] { return sub.getNumPublishers() == 0; }));
  ros::WallDuration(0.3).sleep();  // let the nodelet see the disconnection (not a verdict)
  ASSERT_TRUE(processOne());
  ASSERT_TRUE(fx.waitFor(diagCaughtUp));
  uint64_t after = 0;
  {
    std::lock_guard<std::mutex> l(fx.mutex);
    after = fx.diagValue("Rectified images published (camera/image_rect)");
  }
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(processOne());
  ASSERT_TRUE(fx.waitFor(diagCaughtUp));
  std::lock_guard<std::mutex> l(fx.mutex);
  EXPECT_EQ(fx.diagValue("Rectified images published (camera/image_rect)"), after);
}

TEST(VisionNodelet, TrackerPredictionComesFromOdometryWhenTfHasIt)
{
  // tf odom -> base_link at each image stamp and the mount base_link -> the image frame: the
  // nodelet predicts the tracker's image motion from odometry (counted in diagnostics); the
  // robot stands still, so the lamp keeps its track id.
  Fixture& fx = *g_fx;
  ASSERT_TRUE(fx.connected());
  const Scene& sc = scene();
  tf2_ros::TransformBroadcaster broadcaster;
  auto transform = [](const std::string& parent, const std::string& child, const ros::Time& stamp, double z) {
    geometry_msgs::TransformStamped t;
    t.header.frame_id = parent;
    t.header.stamp = stamp;
    t.child_frame_id = child;
    t.transform.translation.z = z;
    t.transform.rotation.w = 1.0;
    return t;
  };
  uint64_t predicted = 0;
  std::vector<uint32_t> ids;
  for (int i = 0; i < 60 && predicted < 3; ++i)
  {
    sensor_msgs::ImagePtr img = sc.image(PixelFormat::Mono8, 0, fx.nextStamp());
    broadcaster.sendTransform(transform("odom", "base_link", img->header.stamp, 0.0));
    broadcaster.sendTransform(transform("base_link", img->header.frame_id, img->header.stamp, 0.4));
    ros::WallDuration(0.05).sleep();  // tf before the image (a miss only costs a frame)
    fx.publish(img, sc.info());
    const uint64_t key = img->header.stamp.toNSec();
    ASSERT_TRUE(fx.waitFor([&] { return fx.lamps.count(key) > 0 && fx.diagValue("Frames processed") >= fx.lamps.size(); }));
    std::lock_guard<std::mutex> l(fx.mutex);
    predicted = fx.diagValue("Tracker predictions from odometry");
    if (!fx.lamps[key].lamps.empty())
      ids.push_back(fx.lamps[key].lamps.front().track_id);
  }
  EXPECT_GE(predicted, 3u) << "no tracker prediction from odometry although tf had it";
  ASSERT_GE(ids.size(), 3u);
  EXPECT_EQ(ids.back(), ids[ids.size() - 2]);
}

TEST(VisionNodelet, DebugImageOnlyWhileSubscribed)
{
  Fixture& fx = *g_fx;
  ASSERT_TRUE(fx.connected());
  const Scene& sc = scene();
  auto processOne = [&]() {
    sensor_msgs::ImagePtr img = sc.image(PixelFormat::Mono8, 0, fx.nextStamp());
    fx.publish(img, sc.info());
    const uint64_t key = img->header.stamp.toNSec();
    return fx.waitFor([&] { return fx.lamps.count(key) > 0; }) ? img : sensor_msgs::ImagePtr();
  };
  // Every frame of this test node yields one LampArray, so diagnostics that count as many
  // processed frames as LampArrays arrived describe the state after the last of them.
  auto diagCaughtUp = [&] { return fx.diagValue("Frames processed") >= fx.lamps.size(); };
  // Nobody listens: frames are processed, no debug image is made.
  ASSERT_TRUE(fx.waitFor([&] { return fx.diag["Debug image subscribed"] == "false"; }));
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(processOne());
  ASSERT_TRUE(fx.waitFor(diagCaughtUp));
  uint64_t debug_before = 0;
  {
    std::lock_guard<std::mutex> l(fx.mutex);
    debug_before = fx.diagValue("Debug images published");
    EXPECT_EQ(debug_before, 0u) << "debug images were made with nobody subscribed";
  }

  // Someone listens: each processed frame yields a rectified, annotated image with its header.
  std::vector<sensor_msgs::ImageConstPtr> debug;
  std::mutex debug_mutex;
  ros::Subscriber sub = fx.nh.subscribe<sensor_msgs::Image>(
      "vision/debug_image", 10, [&](const sensor_msgs::ImageConstPtr& m) {
        std::lock_guard<std::mutex> l(debug_mutex);
        debug.push_back(m);
      });
  ASSERT_TRUE(fx.waitFor([&] { return fx.diag["Debug image subscribed"] == "true"; }));
  sensor_msgs::ImagePtr img = processOne();
  ASSERT_TRUE(img);
  ASSERT_TRUE(fx.waitFor([&] {
    std::lock_guard<std::mutex> l(debug_mutex);
    for (const auto& d : debug)
      if (d->header.stamp == img->header.stamp)
        return true;
    return false;
  })) << "no debug image for a frame processed while subscribed";
  {
    std::lock_guard<std::mutex> l(debug_mutex);
    const auto& d = debug.back();
    EXPECT_EQ(d->header.frame_id, img->header.frame_id);
    EXPECT_EQ(d->width, img->width);
    EXPECT_EQ(d->height, img->height);
    EXPECT_EQ(d->encoding, "bgr8");
    ASSERT_EQ(d->data.size(), static_cast<size_t>(d->step) * d->height);
    // The detection is drawn: some pure-green (full lamp outline) pixels exist.
    size_t green = 0;
    for (size_t i = 0; i + 2 < d->data.size(); i += 3)
      if (d->data[i] < 40 && d->data[i + 1] > 200 && d->data[i + 2] < 40)
        ++green;
    EXPECT_GT(green, 20u);
  }

  // Unsubscribed again: no more debug images.
  sub.shutdown();
  ASSERT_TRUE(fx.waitFor([&] { return fx.diag["Debug image subscribed"] == "false"; }));
  ASSERT_TRUE(fx.waitFor(diagCaughtUp));
  uint64_t debug_after_unsub = 0;
  {
    std::lock_guard<std::mutex> l(fx.mutex);
    debug_after_unsub = fx.diagValue("Debug images published");
  }
  EXPECT_GT(debug_after_unsub, debug_before);
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(processOne());
  ASSERT_TRUE(fx.waitFor(diagCaughtUp));
  std::lock_guard<std::mutex> l(fx.mutex);
  EXPECT_EQ(fx.diagValue("Debug images published"), debug_after_unsub);
  // For the log only (speed is measured in bench/, never asserted here).
  std::printf("[info] vision nodelet per-frame time since start: mean %s us (last window max %s us), %s frames\n",
              fx.diag["Processing time mean since start (us)"].c_str(), fx.diag["Processing time max (us)"].c_str(),
              fx.diag["Frames processed"].c_str());
}

namespace
{
//! One vision nodelet with a map (tfs/ or tfd/ in vision_nodelet.test): its input and output.
struct MapVision
{
  ros::Publisher image_pub, info_pub;
  ros::Subscriber lamps_sub;
  std::map<uint64_t, ceiling_lamp_nav::LampArray> lamps;  // by stamp (ns), under g_fx->mutex

  MapVision(ros::NodeHandle& nh, const std::string& ns)
  {
    image_pub = nh.advertise<sensor_msgs::Image>(ns + "/camera/image_raw", 10);
    info_pub = nh.advertise<sensor_msgs::CameraInfo>(ns + "/camera/camera_info", 10);
    lamps_sub = nh.subscribe<ceiling_lamp_nav::LampArray>(ns + "/vision/lamps", 10, [this](const ceiling_lamp_nav::LampArrayConstPtr& m) {
      std::lock_guard<std::mutex> l(g_fx->mutex);
      lamps[m->header.stamp.toNSec()] = *m;
    });
  }
  bool connected() const
  {
    return image_pub.getNumSubscribers() > 0 && info_pub.getNumSubscribers() > 0 && lamps_sub.getNumPublishers() > 0;
  }

  void send(const CameraModel& camera, const std::vector<uint8_t>& grey, const std::string& frame,
            const ros::Time& stamp)
  {
    auto img = boost::make_shared<sensor_msgs::Image>();
    img->header.stamp = stamp;
    img->header.frame_id = frame;
    img->width = static_cast<uint32_t>(camera.width);
    img->height = static_cast<uint32_t>(camera.height);
    img->encoding = "mono8";
    img->step = img->width;
    img->data = grey;
    auto info = boost::make_shared<sensor_msgs::CameraInfo>();
    cameraModelToMsg(camera, *info);
    info->header = img->header;
    info_pub.publish(info);
    image_pub.publish(img);
  }

  //! A lamp of the frame with this stamp was recovered (call under g_fx->mutex).
  bool recoveredAt(uint64_t key) const
  {
    auto it = lamps.find(key);
    if (it == lamps.end())
      return false;
    for (const auto& l : it->second.lamps)
      if (l.recovered)
        return true;
    return false;
  }
};

//! The reference lens 2.5 m under a lamp of maps/l_corridor.yaml that the image border cuts.
std::vector<uint8_t> cutLampFrame(const CameraModel& camera, LampTruth& truth)
{
  CeilingScene ceiling;
  CeilingLamp lamp;
  lamp.z = 2.9;
  ceiling.lamps.push_back(lamp);
  const Eigen::Isometry3d pose = upwardCameraPose(-0.85, 0.0, 0.0, 0.4);
  truth = projectLamp(camera, pose, lamp);
  CeilingRenderer renderer(camera);
  std::mt19937 rng(9);
  std::vector<uint8_t> grey(static_cast<size_t>(camera.width) * camera.height);
  renderer.render(ceiling, pose, RenderOptions(), rng, grey.data(), static_cast<size_t>(camera.width));
  return grey;
}
}  // namespace

TEST(VisionNodelet, CameraMountOnTfAtALowRateRecoversLikeOnTfStatic)
{
  // The same frame, a lamp cut by the image border, goes to two nodelets that take the lamp
  // shape from maps/l_corridor.yaml and the camera height from tf: one camera frame is mounted on
  // /tf_static (launch file), the other on /tf at 5 Hz (here), as older bags and some robots
  // publish fixed joints. The image stamps are newer than the last /tf message.
  Fixture& fx = *g_fx;
  MapVision on_static(fx.nh, "tfs"), on_tf(fx.nh, "tfd");
  tf2_ros::TransformBroadcaster broadcaster;
  geometry_msgs::TransformStamped mount;
  mount.header.frame_id = "tf_test_base";
  mount.child_frame_id = "tf_test_camera_dynamic";
  mount.transform.translation.z = 0.4;
  mount.transform.rotation.w = 1.0;
  ros::WallTimer timer = fx.nh.createWallTimer(ros::WallDuration(0.2), [&](const ros::WallTimerEvent&) {
    mount.header.stamp = ros::Time::now();
    broadcaster.sendTransform(mount);
  });
  ASSERT_TRUE(fx.waitFor([&] { return on_static.connected() && on_tf.connected(); }));

  const CameraModel camera = referenceWideLens();
  LampTruth truth;
  const std::vector<uint8_t> grey = cutLampFrame(camera, truth);
  ASSERT_TRUE(truth.in_view && !truth.fully_visible);
  auto sendBoth = [&](const ros::Time& stamp) {
    on_static.send(camera, grey, "tf_test_camera_static", stamp);
    on_tf.send(camera, grey, "tf_test_camera_dynamic", stamp);
    return stamp.toNSec();
  };
  // Frames until both mounts have reached their nodelets' tf buffers (bounded).
  uint64_t key = 0;
  bool both = false;
  for (int i = 0; i < 100 && !both; ++i)
  {
    key = sendBoth(ros::Time::now());
    ASSERT_TRUE(fx.waitFor([&] { return on_static.lamps.count(key) && on_tf.lamps.count(key); }));
    {
      std::lock_guard<std::mutex> l(fx.mutex);
      both = on_static.recoveredAt(key) && on_tf.recoveredAt(key);
    }
    if (!both)
      ros::WallDuration(0.05).sleep();  // pace the retries: the first /tf message is due within 0.2 s
  }
  ASSERT_TRUE(both) << "the lamp was not recovered with the mount on /tf at 5 Hz";
  // From then on every frame gives the same lamps through either mount.
  for (int i = 0; i < 3; ++i)
  {
    key = sendBoth(ros::Time::now());
    ASSERT_TRUE(fx.waitFor([&] { return on_static.lamps.count(key) && on_tf.lamps.count(key); }));
    std::lock_guard<std::mutex> l(fx.mutex);
    const auto& a = on_static.lamps[key].lamps;
    const auto& b = on_tf.lamps[key].lamps;
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.size(), 1u);
    EXPECT_TRUE(a[0].recovered);
    EXPECT_EQ(a[0].recovered, b[0].recovered);
    EXPECT_DOUBLE_EQ(a[0].u, b[0].u);
    EXPECT_DOUBLE_EQ(a[0].v, b[0].v);
    EXPECT_DOUBLE_EQ(a[0].theta, b[0].theta);
    EXPECT_NEAR(a[0].u, truth.u, 2.0);
    EXPECT_NEAR(a[0].v, truth.v, 2.0);
  }
  timer.stop();
}

TEST(VisionNodelet, StampsGoingBackClearTfAndTheLatchedMountComesBack)
{
  // A bag played again in a loop: image stamps jump back by 10 s. The nodelet counts the jump,
  // clears its tf buffer (whose transforms belong to the later times) and re-subscribes, so the
  // latched /tf_static mount comes again and the border-cut lamp is recovered as before.
  Fixture& fx = *g_fx;
  MapVision on_static(fx.nh, "tfs");
  ASSERT_TRUE(fx.waitFor([&] { return on_static.connected(); }));
  const CameraModel camera = referenceWideLens();
  LampTruth truth;
  const std::vector<uint8_t> grey = cutLampFrame(camera, truth);
  auto jumps = [&] {
    auto it = fx.tf_diag["tfs"].find("Time went backwards (tf cleared)");
    return it == fx.tf_diag["tfs"].end() ? -1 : std::stoi(it->second);
  };
  // Frames at stamps that advance by 0.1 s from `t` until one is recovered (bounded); returns
  // the next stamp, or a zero time when none was recovered.
  auto recoverFrom = [&](ros::Time t) {
    for (int i = 0; i < 100; ++i, t += ros::Duration(0.1))
    {
      on_static.send(camera, grey, "tf_test_camera_static", t);
      const uint64_t key = t.toNSec();
      if (!fx.waitFor([&] { return on_static.lamps.count(key) > 0; }))
        return ros::Time();
      {
        std::lock_guard<std::mutex> l(fx.mutex);
        if (on_static.recoveredAt(key))
          return t + ros::Duration(0.1);
      }
      ros::WallDuration(0.05).sleep();
    }
    return ros::Time();
  };
  // Two statuses after now: the second one counts every frame sent before now.
  auto freshDiagnostics = [&] {
    int seen = 0;
    {
      std::lock_guard<std::mutex> l(fx.mutex);
      seen = fx.tf_diag_count["tfs"];
    }
    return fx.waitFor([&] { return fx.tf_diag_count["tfs"] >= seen + 2; });
  };
  const ros::Time after = recoverFrom(ros::Time::now());
  ASSERT_FALSE(after.isZero()) << "the lamp was never recovered with the mount on /tf_static";
  ASSERT_TRUE(freshDiagnostics()) << "no diagnostics from tfs/vision";
  int before = 0;
  {
    std::lock_guard<std::mutex> l(fx.mutex);
    before = jumps();
  }
  // Back by 10 s, as a bag played again.
  const ros::Time again = recoverFrom(after - ros::Duration(10.0));
  EXPECT_FALSE(again.isZero()) << "after the stamps went back the mount never came again";
  EXPECT_TRUE(fx.waitFor([&] { return jumps() == before + 1; }))
      << "time jumps counted: " << jumps() << ", expected " << before + 1;
  // Small steps back (reordering) are no jump.
  on_static.send(camera, grey, "tf_test_camera_static", again - ros::Duration(0.3));
  const ros::Time last = recoverFrom(again);
  EXPECT_FALSE(last.isZero());
  ASSERT_TRUE(freshDiagnostics());
  std::lock_guard<std::mutex> l(fx.mutex);
  EXPECT_EQ(jumps(), before + 1);
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "vision_nodelet_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  Fixture fx;
  g_fx = &fx;
  const int rc = RUN_ALL_TESTS();
  g_fx = nullptr;
  spinner.stop();
  return rc;
}
