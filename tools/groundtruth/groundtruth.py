#!/usr/bin/python3
"""Ground truth to a TUM file ('t tx ty tz qx qy qz qw', t in s with 9 decimals).

  groundtruth.py --bag B [--topic T] --out groundtruth.txt
      a bag's nav_msgs/Odometry, geometry_msgs/PoseStamped,
      PoseWithCovarianceStamped or TransformStamped topic (header stamps;
      without --topic, the bag's only pose-like topic)
  groundtruth.py --gt-txt gt.txt --out groundtruth.txt
      an ECMD gt.txt or any TUM-like text file: comma/space separated,
      header lines allowed (named columns are honoured), normalized to TUM

Run it with Debian's /usr/bin/python3 (rosbag lives there); tools/bag_to_tum
does that. The rviz path of the same ground truth comes from
scripts/groundtruth_node (see launch/README.md).
"""

import argparse
import math
import sys

from poses import GroundTruthError, format_stamp
from alignment import align_to_first
from pose_text import read_pose_text, write_tum


def path_length(poses):
    return sum(math.dist(a.p, b.p) for a, b in zip(poses, poses[1:]))


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="bag_to_tum", description=__doc__.split("\n\n")[0],
                                     epilog=__doc__.split("\n\n", 1)[1],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--bag", help="bag holding the ground-truth topic")
    source.add_argument("--gt-txt", help="TUM-like text file (ECMD gt.txt)")
    parser.add_argument("--topic", help="ground-truth topic in --bag (default: its only pose-like topic)")
    parser.add_argument("--out", required=True, help="TUM file to write")
    parser.add_argument("--quat-order", choices=("xyzw", "wxyz"), default="xyzw",
                        help="quaternion column order of a headerless --gt-txt (default xyzw, as TUM)")
    parser.add_argument("--align-to-first", action="store_true",
                        help="move the trajectory so its first pose is at the origin with zero yaw")
    args = parser.parse_args(argv)
    if args.topic and not args.bag:
        parser.error("--topic needs --bag")
    return args


def main(argv):
    args = parse_args(argv)
    try:
        if args.bag:
            from pose_messages import read_bag_poses
            topic, poses = read_bag_poses(args.bag, args.topic)
            source = "%s %s" % (args.bag, topic)
        else:
            poses = read_pose_text(args.gt_txt, args.quat_order)
            source = args.gt_txt
        if args.align_to_first:
            poses = align_to_first(poses)
        write_tum(args.out, poses)
    except GroundTruthError as e:
        print("bag_to_tum: error: %s" % e, file=sys.stderr)
        return 1
    print("bag_to_tum: %d poses from %s, t %s .. %s, path %.2f m -> %s" % (
        len(poses), source, format_stamp(poses[0].stamp_ns), format_stamp(poses[-1].stamp_ns),
        path_length(poses), args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
