// An estimator pose as nav_msgs/Odometry, the way REP 105 and the message's
// own definition have it: the pose of child_frame_id in header.frame_id, the
// twist expressed in child_frame_id. Our odometry names the body frame as the
// child, so its linear twist is the body-frame velocity R_wb^T v_w; with the
// world frame as child (how VINS-Fusion's own odometry is labelled) it is
// the world-frame velocity. The estimator gives no angular rate: zero.
// Header-only (message types only, no node handle) so that it is tested
// without a master.
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>

#include "e2vins/common/types.h"

namespace e2vins {
namespace odometry_msg {

// v_w (world frame) expressed in the body frame of q_wb.
inline Eigen::Vector3d velocityInBody(const Eigen::Quaterniond& q_wb, const Eigen::Vector3d& v_w) {
  return q_wb.normalized().conjugate() * v_w;
}

// The extrinsic as a pose (of the camera in the body frame).
inline TimedPose extrinsicPose(double t, const Eigen::Matrix4d& body_T_cam) {
  TimedPose pose;
  pose.t = t;
  pose.q = Eigen::Quaterniond(Eigen::Matrix3d(body_T_cam.block<3, 3>(0, 0))).normalized();
  pose.p = body_T_cam.block<3, 1>(0, 3);
  return pose;
}

// The camera's pose in the world from the body's and the body <- camera
// extrinsic: T_wc = T_wb T_bc.
inline TimedPose cameraPose(const TimedPose& body, const Eigen::Matrix4d& body_T_cam) {
  const TimedPose extrinsic = extrinsicPose(body.t, body_T_cam);
  const Eigen::Quaterniond q_wb = body.q.normalized();
  TimedPose cam;
  cam.t = body.t;
  cam.q = (q_wb * extrinsic.q).normalized();
  cam.p = body.p + q_wb * extrinsic.p;
  return cam;
}

inline nav_msgs::Odometry toMsg(const TimedPose& pose, const Eigen::Vector3d& velocity_world, const ros::Time& stamp,
                                const std::string& world_frame, const std::string& child_frame) {
  nav_msgs::Odometry msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = world_frame;
  msg.child_frame_id = child_frame;
  const Eigen::Quaterniond q = pose.q.normalized();
  msg.pose.pose.position.x = pose.p.x();
  msg.pose.pose.position.y = pose.p.y();
  msg.pose.pose.position.z = pose.p.z();
  msg.pose.pose.orientation.x = q.x();
  msg.pose.pose.orientation.y = q.y();
  msg.pose.pose.orientation.z = q.z();
  msg.pose.pose.orientation.w = q.w();
  const Eigen::Vector3d v = child_frame == world_frame ? velocity_world : velocityInBody(q, velocity_world);
  msg.twist.twist.linear.x = v.x();
  msg.twist.twist.linear.y = v.y();
  msg.twist.twist.linear.z = v.z();
  return msg;
}

}  // namespace odometry_msg
}  // namespace e2vins
