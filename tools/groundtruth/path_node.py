"""ROS node: the ground truth as a nav_msgs/Path (~path, latched) for rviz.

Private parameters:
  ~gt_file         TUM or ECMD gt.txt file (read once), or
  ~gt_topic        live nav_msgs/Odometry, geometry_msgs/PoseStamped,
                   PoseWithCovarianceStamped or TransformStamped topic
  ~quat_order      xyzw (default) | wxyz, for a headerless ~gt_file
  ~frame_id        frame of the path (default world)
  ~align_to_first  true (default): overlay on the estimator's world (see
                   alignment.py): first GT pose at the origin with zero yaw,
                   then, once ~odometry_topic publishes, the GT at the
                   estimator's first stamp onto the estimator's first pose
  ~odometry_topic  estimator odometry (default /e2vins_estimator/odometry)
  ~min_interval    s between kept path poses (default 0.05)
  ~reveal          false (default): whole file path at once; true: only the
                   poses up to the current (bag) time
  ~tum_out         optional TUM file written at shutdown with every pose received
"""

import sys
import threading

import rospy
import roslib.message
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path

from alignment import YawTranslation, alignment_onto
from pose_messages import POSE_TYPES, pose_from_message
from pose_text import read_pose_text, write_tum
from poses import GroundTruthError, interpolate, yaw_of


def to_pose_stamped(pose, frame_id):
    msg = PoseStamped()
    msg.header.frame_id = frame_id
    msg.header.stamp.secs, msg.header.stamp.nsecs = divmod(pose.stamp_ns, 1000000000)
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = pose.p
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = pose.q
    return msg


class GroundTruthPath:
    def __init__(self):
        self.frame_id = rospy.get_param("~frame_id", "world")
        self.align = bool(rospy.get_param("~align_to_first", True))
        self.min_interval_ns = int(float(rospy.get_param("~min_interval", 0.05)) * 1e9)
        self.reveal = bool(rospy.get_param("~reveal", False))
        self.tum_out = rospy.get_param("~tum_out", "")
        gt_file = rospy.get_param("~gt_file", "")
        gt_topic = rospy.get_param("~gt_topic", "")
        if bool(gt_file) == bool(gt_topic):
            raise GroundTruthError("set exactly one of ~gt_file and ~gt_topic (got gt_file=%r, gt_topic=%r)"
                                   % (gt_file, gt_topic))
        self.lock = threading.Lock()
        self.poses = []          # raw ground truth, time-sorted
        self.estimate0 = None    # estimator's first pose, once seen
        self.fixed = None        # alignment fixed on the estimator's first pose
        self.dirty = True
        self.pub = rospy.Publisher("~path", Path, queue_size=1, latch=True)
        if gt_file:
            self.poses = read_pose_text(gt_file, rospy.get_param("~quat_order", "xyzw"))
            rospy.loginfo("groundtruth: %d poses from %s", len(self.poses), gt_file)
        else:
            self.gt_type_warned = False
            self.gt_sub = rospy.Subscriber(gt_topic, rospy.AnyMsg, self.on_ground_truth, queue_size=200)
            rospy.loginfo("groundtruth: listening on %s", gt_topic)
        if self.align:
            self.odom_sub = rospy.Subscriber(rospy.get_param("~odometry_topic", "/e2vins_estimator/odometry"),
                                             Odometry, self.on_estimate, queue_size=5)
        self.timer = rospy.Timer(rospy.Duration(0.5), self.publish)

    def on_ground_truth(self, raw):
        type_name = raw._connection_header["type"]
        if type_name not in POSE_TYPES:
            if not self.gt_type_warned:
                rospy.logerr("groundtruth: topic type %s is not one of %s; ignored", type_name, ", ".join(POSE_TYPES))
                self.gt_type_warned = True
            return
        msg = roslib.message.get_message_class(type_name)().deserialize(raw._buff)
        try:
            pose = pose_from_message(type_name, msg)
        except GroundTruthError as e:
            rospy.logwarn_throttle(5.0, "groundtruth: %s" % e)
            return
        with self.lock:
            if self.poses and pose.stamp_ns <= self.poses[-1].stamp_ns:
                return  # replayed or repeated stamps: keep the path monotonic
            self.poses.append(pose)
            self.dirty = True

    def on_estimate(self, msg):
        with self.lock:
            if self.estimate0 is not None:
                return
            self.estimate0 = pose_from_message("nav_msgs/Odometry", msg)
            self.dirty = True
        rospy.loginfo("groundtruth: aligning on the estimator's first pose at %.3f s", self.estimate0.stamp_ns * 1e-9)

    def alignment(self):
        """world_est <- world_gt for the path (identity without alignment).
        Fixed for good once the ground truth reaches the estimator's first stamp."""
        if not self.align or not self.poses:
            return YawTranslation()
        if self.fixed is not None:
            return self.fixed
        e = self.estimate0
        if e is not None and self.poses[-1].stamp_ns >= e.stamp_ns:
            self.fixed = alignment_onto(interpolate(self.poses, e.stamp_ns), e.p, yaw_of(e.q))
            return self.fixed
        return alignment_onto(self.poses[0])

    def publish(self, _event=None):
        with self.lock:
            if not self.dirty and not self.reveal:
                return
            self.dirty = False
            poses = list(self.poses)
            align = self.alignment()
        now_ns = rospy.Time.now().to_nsec() if self.reveal else None
        path = Path()
        path.header.frame_id = self.frame_id
        path.header.stamp = rospy.Time.now()
        last_ns = None
        for pose in poses:
            if now_ns is not None and pose.stamp_ns > now_ns:
                break
            if last_ns is not None and pose.stamp_ns - last_ns < self.min_interval_ns:
                continue
            last_ns = pose.stamp_ns
            path.poses.append(to_pose_stamped(align.apply(pose), self.frame_id))
        self.pub.publish(path)

    def shutdown(self):
        if not (self.tum_out and self.poses):
            return
        try:
            write_tum(self.tum_out, self.poses)
            rospy.loginfo("groundtruth: wrote %d poses to %s", len(self.poses), self.tum_out)
        except GroundTruthError as e:
            rospy.logerr("groundtruth: %s", e)


def main():
    rospy.init_node("groundtruth")
    try:
        node = GroundTruthPath()
    except GroundTruthError as e:
        rospy.logfatal("groundtruth: %s", e)
        return 1
    rospy.on_shutdown(node.shutdown)
    rospy.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
