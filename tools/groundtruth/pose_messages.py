"""Poses out of ROS messages (from a bag or a live topic), by message type.

Only fields are read, never imports of the message packages: the bag carries
its own message definitions, so no package needs to be installed.
"""

import os

from poses import GroundTruthError, Pose, normalized, sorted_unique, stamp_from_ros

POSE_TYPES = (
    "nav_msgs/Odometry",
    "geometry_msgs/PoseStamped",
    "geometry_msgs/PoseWithCovarianceStamped",
    "geometry_msgs/TransformStamped",
)


def pose_from_message(type_name, msg, fallback_ns=None):
    """Pose of one message of a POSE_TYPES type. A zero header stamp falls
    back to fallback_ns (the bag's record time) when given."""
    if type_name in ("nav_msgs/Odometry", "geometry_msgs/PoseWithCovarianceStamped"):
        position, orientation = msg.pose.pose.position, msg.pose.pose.orientation
    elif type_name == "geometry_msgs/PoseStamped":
        position, orientation = msg.pose.position, msg.pose.orientation
    elif type_name == "geometry_msgs/TransformStamped":
        position, orientation = msg.transform.translation, msg.transform.rotation
    else:
        raise GroundTruthError("unsupported ground-truth message type %s (supported: %s)"
                               % (type_name, ", ".join(POSE_TYPES)))
    stamp = stamp_from_ros(msg.header.stamp.secs, msg.header.stamp.nsecs)
    if stamp == 0 and fallback_ns is not None:
        stamp = fallback_ns
    q = normalized((orientation.x, orientation.y, orientation.z, orientation.w),
                   "%s at %d ns: " % (type_name, stamp))
    return Pose(stamp, (position.x, position.y, position.z), q)


def pose_topics(topics_info):
    """{topic: type} of the pose-like topics in a bag's topic table."""
    return {t: info.msg_type for t, info in topics_info.items() if info.msg_type in POSE_TYPES}


def read_bag_poses(bag_path, topic=None):
    """(topic, poses) of a bag's ground-truth topic. Without a topic, the one
    pose-like topic of the bag is used; several or none is an error."""
    import rosbag  # Debian's python3-rosbag; imported late so text-only use needs no ROS

    if not os.path.isfile(bag_path):
        raise GroundTruthError("%s: bag not found" % bag_path)
    try:
        bag = rosbag.Bag(bag_path, "r")
    except Exception as e:  # rosbag raises several unrelated types for broken files
        raise GroundTruthError("%s: cannot open bag: %s" % (bag_path, e)) from None
    with bag:
        topics = bag.get_type_and_topic_info().topics
        candidates = pose_topics(topics)
        if topic is None:
            if len(candidates) != 1:
                raise GroundTruthError("%s: %s; pass --topic (pose-like topics: %s)" % (
                    bag_path, "no pose-like topic" if not candidates else "several pose-like topics",
                    ", ".join("%s [%s]" % kv for kv in sorted(candidates.items())) or "none"))
            topic = next(iter(candidates))
        if topic not in topics:
            raise GroundTruthError("%s: no topic %s in the bag (pose-like topics: %s)" % (
                bag_path, topic, ", ".join(sorted(candidates)) or "none"))
        type_name = topics[topic].msg_type
        if type_name not in POSE_TYPES:
            raise GroundTruthError("%s: topic %s has type %s, not one of %s" % (
                bag_path, topic, type_name, ", ".join(POSE_TYPES)))
        poses = []
        for _, msg, t in bag.read_messages(topics=[topic]):
            poses.append(pose_from_message(type_name, msg, stamp_from_ros(t.secs, t.nsecs)))
    if not poses:
        raise GroundTruthError("%s: topic %s has no messages" % (bag_path, topic))
    return topic, sorted_unique(poses)
