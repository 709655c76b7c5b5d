// lamp_printer: prints one line per LampArray on vision/lamps (or any remapped LampArray topic):
// stamp, frame, and per lamp centre, orientation, area and flags. Used by the vision demo.
//   rosrun ceiling_lamp_nav lamp_printer [_max_frames:=N] [vision/lamps:=/other/topic]
// Exits 0 after ~max_frames arrays (0 = run until shut down).
#include "ceiling_lamp_nav/LampArray.h"

#include <ros/ros.h>

#include <cmath>
#include <cstdio>

namespace
{

int g_max_frames = 0;
int g_frames = 0;
int g_lamps = 0;

void lampsCb(const ceiling_lamp_nav::LampArrayConstPtr& msg)
{
  ++g_frames;
  g_lamps += static_cast<int>(msg->lamps.size());
  std::printf("frame %4d  stamp %.6f  %s  %zu lamp(s)", g_frames, msg->header.stamp.toSec(),
              msg->header.frame_id.c_str(), msg->lamps.size());
  for (const auto& l : msg->lamps)
  {
    std::printf("  [u %.2f v %.2f theta %.2f deg area %u%s%s%s]", l.u, l.v, l.theta * 180.0 / M_PI, l.area,
                l.partial ? " partial" : "", l.recovered ? " recovered" : "",
                l.track_id ? (" track " + std::to_string(l.track_id)).c_str() : "");
  }
  std::printf("\n");
  std::fflush(stdout);
  if (g_max_frames > 0 && g_frames >= g_max_frames)
  {
    std::printf("lamp_printer: %d frames, %d lamps\n", g_frames, g_lamps);
    std::fflush(stdout);
    ros::shutdown();
  }
}

}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "lamp_printer");
  ros::NodeHandle nh, pnh("~");
  g_max_frames = pnh.param("max_frames", 0);
  ros::Subscriber sub = nh.subscribe("vision/lamps", 100, lampsCb);
  ros::spin();
  return 0;
}
