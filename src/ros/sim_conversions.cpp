#include "ceiling_lamp_nav/ros/sim_conversions.h"

#include "ceiling_lamp_nav/ros/conversions.h"

#include <tf2/LinearMath/Quaternion.h>

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

sensor_msgs::ImagePtr newImageMsg(const CameraSim& camera, const std::string& frame_id)
{
  sensor_msgs::ImagePtr img(new sensor_msgs::Image);
  img->header.frame_id = frame_id;
  img->width = static_cast<uint32_t>(camera.mode().width);
  img->height = static_cast<uint32_t>(camera.mode().height);
  img->encoding = toEncoding(camera.config().encoding);
  img->is_bigendian = 0;
  img->step = static_cast<uint32_t>(camera.step());
  img->data.resize(static_cast<size_t>(img->step) * img->height);
  return img;
}

sensor_msgs::CameraInfoPtr cameraInfoMsg(const CameraModel& model, const std_msgs::Header& header)
{
  sensor_msgs::CameraInfoPtr info(new sensor_msgs::CameraInfo);
  cameraModelToMsg(model, *info);
  info->header = header;
  return info;
}

void frameTruthToMsg(const FrameInfo& frame, const std_msgs::Header& header, LampArray& msg)
{
  msg.header = header;
  msg.lamps.clear();
  msg.lamps.reserve(frame.lamps.size());
  for (const LampInFrame& l : frame.lamps)
  {
    Lamp m;
    m.id = l.id;
    m.u = m.cog_u = l.truth.u;
    m.v = m.cog_v = l.truth.v;
    m.theta = l.truth.theta;
    m.partial = !l.truth.fully_visible;
    m.recovered = false;
    m.length = l.truth.length_px;
    m.width = l.truth.width_px;
    m.reliability = 1.0;
    msg.lamps.push_back(m);
  }
}

void encoderToMsg(const EncoderSample& s, const ros::Time& stamp, const SimNames& names, sensor_msgs::JointState& msg)
{
  ++msg.header.seq;
  msg.header.stamp = stamp;
  msg.header.frame_id = names.base_frame;
  msg.name = { names.left_joint, names.right_joint };
  msg.position = { s.left, s.right };
  msg.velocity = { s.left_rate, s.right_rate };
  msg.effort.clear();
}

void poseToMsg(const Pose2d& p, geometry_msgs::Pose& msg)
{
  msg.position.x = p.x;
  msg.position.y = p.y;
  msg.position.z = 0.0;
  msg.orientation.x = 0.0;
  msg.orientation.y = 0.0;
  msg.orientation.z = std::sin(0.5 * p.yaw);
  msg.orientation.w = std::cos(0.5 * p.yaw);
}

geometry_msgs::TransformStamped isometryToTransform(const Eigen::Isometry3d& T, const ros::Time& stamp,
                                                    const std::string& parent, const std::string& child)
{
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = T.translation().x();
  t.transform.translation.y = T.translation().y();
  t.transform.translation.z = T.translation().z();
  const Eigen::Quaterniond q(T.linear());
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

void odometryToMsg(const WheelOdometry& odom, const ros::Time& stamp, const SimNames& names, nav_msgs::Odometry& msg)
{
  ++msg.header.seq;
  msg.header.stamp = stamp;
  msg.header.frame_id = names.odom_frame;
  msg.child_frame_id = names.base_frame;
  poseToMsg(odom.pose(), msg.pose.pose);
  // 6x6 row-major over (x, y, z, roll, pitch, yaw); a planar base knows z, roll and pitch.
  msg.pose.covariance.fill(0.0);
  const Eigen::Matrix3d& c = odom.covariance();
  const int idx[3] = { 0, 1, 5 };
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      msg.pose.covariance[idx[r] * 6 + idx[k]] = c(r, k);
  msg.pose.covariance[2 * 6 + 2] = msg.pose.covariance[3 * 6 + 3] = msg.pose.covariance[4 * 6 + 4] = 1e-9;
  msg.twist.twist.linear.x = odom.linearVelocity();
  msg.twist.twist.linear.y = msg.twist.twist.linear.z = 0.0;
  msg.twist.twist.angular.x = msg.twist.twist.angular.y = 0.0;
  msg.twist.twist.angular.z = odom.angularVelocity();
  msg.twist.covariance.fill(0.0);
  const Eigen::Matrix2d& vc = odom.velocityCovariance();
  msg.twist.covariance[0] = vc(0, 0);
  msg.twist.covariance[5] = vc(0, 1);
  msg.twist.covariance[30] = vc(1, 0);
  msg.twist.covariance[35] = vc(1, 1);
  msg.twist.covariance[7] = msg.twist.covariance[14] = msg.twist.covariance[21] = msg.twist.covariance[28] = 1e-9;
}

}  // namespace ceiling_lamp_nav
