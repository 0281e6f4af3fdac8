#!/usr/bin/python3
"""Every launch file loads with its documented arguments (roslaunch's own XML
loader, no master needed), starts the right nodes with the right parameters,
and refers only to executables and files that exist; the rviz config shows
the topics of the node graph.

    check_launch_files.py [--skip-executables]

--skip-executables: do not require the built nodes (for a tree not built yet).
Needs the package on ROS_PACKAGE_PATH (source devel/setup.bash); the source
tree is added when it is missing.
"""

import os
import sys
import tempfile

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
if REPO not in os.environ.get("ROS_PACKAGE_PATH", "").split(":"):
    os.environ["ROS_PACKAGE_PATH"] = ":".join(p for p in (REPO, os.environ.get("ROS_PACKAGE_PATH")) if p)

import rospkg  # noqa: E402
import roslaunch.config  # noqa: E402
import roslaunch.core  # noqa: E402
import roslaunch.xmlloader  # noqa: E402
import roslib.packages  # noqa: E402
import yaml  # noqa: E402

LAUNCH = os.path.join(REPO, "launch")
ECMD_CONFIG = os.path.join(REPO, "config", "ecmd", "ecmd_left_mono_imu.yaml")
VIODE_CONFIG = os.path.join(REPO, "config", "viode", "viode_mono_imu.yaml")
CORE = {"feature_tracker", "event_frontend", "e2vins_estimator"}
EXECUTABLES = {"feature_tracker": "feature_tracker_node", "event_frontend": "event_frontend_node",
               "e2vins_estimator": "e2vins_estimator_node", "frames_to_events": "frames_to_events_node",
               "groundtruth": "groundtruth_node"}


class Failures:
    def __init__(self):
        self.items = []
        self.notes = []
        self.executables = {}  # package/type -> found, each looked up (and reported) once

    def check(self, ok, what):
        if not ok:
            self.items.append(what)
        return ok


def load(launch_file, argv):
    config = roslaunch.config.ROSLaunchConfig()
    loader = roslaunch.xmlloader.XmlLoader(resolve_anon=False)
    loader.ignore_unset_args = False  # set by the roslaunch CLI, read by load() on errors
    loader.load(os.path.join(LAUNCH, launch_file), config, argv=["roslaunch"] + argv, verbose=False)
    return config


def param(config, name, default=None):
    p = config.params.get(name)
    return default if p is None else p.value


def check_nodes(f, where, config, rospack, skip_executables):
    """Every node: package and executable found, config file exists."""
    for node in config.nodes:
        name = node.name
        try:
            rospack.get_path(node.package)
        except rospkg.ResourceNotFound:
            if node.package == "rviz":
                note = "rviz is not installed here; the rviz node was not checked"
                if note not in f.notes:
                    f.notes.append(note)
                continue
            f.check(False, "%s: package %s of node %s not found" % (where, node.package, name))
            continue
        if node.package == "e2vins":
            f.check(EXECUTABLES.get(name) == node.type, "%s: node %s runs %s" % (where, name, node.type))
        if not (skip_executables and node.package == "e2vins" and node.type != "groundtruth_node"):
            exe = "%s/%s" % (node.package, node.type)
            if exe not in f.executables:
                f.executables[exe] = bool(roslib.packages.find_node(node.package, node.type, rospack=rospack))
                f.check(f.executables[exe], "executable %s not found (not built yet?), first used by %s"
                        % (exe, where))
        config_file = param(config, "/%s/config_file" % name)
        if node.package == "e2vins" and name != "groundtruth":
            f.check(config_file and os.path.isfile(config_file),
                    "%s: node %s: ~config_file %r is not a file" % (where, name, config_file))
        if node.type == "play":
            args = node.args.split()
            f.check("--clock" in args, "%s: rosbag play without --clock" % where)
            f.check(node.required, "%s: rosbag play is not required (launch would not end with the bag)" % where)
            bags = [a for a in args if a.endswith(".bag")]
            f.check(len(bags) == 1 and os.path.isfile(bags[0]), "%s: bag argument %r" % (where, bags))
            f.check(param(config, "/use_sim_time") is True, "%s: bag played but use_sim_time is not true" % where)


def remaps(node):
    return dict(node.remap_args)


def nodes_by_name(config):
    return {n.name: n for n in config.nodes}


def check_graph(f, where, config):
    """The fixed topic wiring between the three core nodes."""
    nodes = nodes_by_name(config)
    if "feature_tracker" in nodes:
        r = remaps(nodes["feature_tracker"])
        f.check(r.get("~dynamicity") == "/event_frontend/dynamicity" or r.get("dynamicity") == "/event_frontend/dynamicity",
                "%s: feature_tracker dynamicity not remapped to /event_frontend/dynamicity" % where)
    if "e2vins_estimator" in nodes:
        r = remaps(nodes["e2vins_estimator"])
        f.check(r.get("feature") == "/feature_tracker/feature", "%s: estimator feature remap %r" % (where, r))
        f.check(r.get("dynamicity") == "/event_frontend/dynamicity", "%s: estimator dynamicity remap %r" % (where, r))


def expect_error(f, where, launch_file, argv, needle):
    try:
        load(launch_file, argv)
    except roslaunch.core.RLException as e:
        f.check(needle in str(e), "%s: error %r does not mention %r" % (where, str(e), needle))
        return
    f.check(False, "%s: loaded although it should fail (%s)" % (where, needle))


def check_rviz(f):
    path = os.path.join(LAUNCH, "e2vins.rviz")
    with open(path) as fh:
        doc = yaml.safe_load(fh)
    manager = doc["Visualization Manager"]
    f.check(manager["Global Options"]["Fixed Frame"] == "world", "rviz: fixed frame is not world")
    shown = {}
    for d in manager["Displays"]:
        topic = d.get("Topic") or d.get("Image Topic")
        if topic:
            shown[topic] = d["Class"]
            f.check(d.get("Enabled", False), "rviz: display of %s disabled" % topic)
    wanted = {
        "/e2vins_estimator/path": "rviz/Path", "/groundtruth/path": "rviz/Path",
        "/e2vins_estimator/odometry": "rviz/Odometry", "/e2vins_estimator/point_cloud": "rviz/PointCloud",
        "/feature_tracker/feature_img": "rviz/Image", "/event_frontend/event_count": "rviz/Image",
        "/event_frontend/dynamicity": "rviz/Image", "/e2vins_estimator/feature_weights": "rviz/Image",
    }
    for topic, cls in wanted.items():
        f.check(shown.get(topic) == cls, "rviz: %s shown as %s, want %s" % (topic, shown.get(topic), cls))
    f.check(set(shown) == set(wanted), "rviz: unexpected topics %s" % sorted(set(shown) - set(wanted)))


def run(skip_executables):
    f = Failures()
    rospack = rospkg.RosPack()
    tmp = tempfile.TemporaryDirectory()
    seq = os.path.join(tmp.name, "seq")
    os.makedirs(os.path.join(seq, "config"))
    for name, text in (("config/e2vins.yaml", "%YAML:1.0\n"), ("sequence.bag", ""), ("groundtruth.txt", "")):
        with open(os.path.join(seq, name), "w") as fh:
            fh.write(text)
    bag, gt = os.path.join(seq, "sequence.bag"), os.path.join(seq, "groundtruth.txt")
    seq_config = os.path.join(seq, "config", "e2vins.yaml")

    # (launch file, args, nodes expected, nodes absent, {param: value})
    cases = [
        ("e2vins.launch", ["config:=" + ECMD_CONFIG], CORE, {"player", "rviz", "groundtruth"},
         {"/use_sim_time": False, "/e2vins_estimator/config_file": ECMD_CONFIG, "/e2vins_estimator/mode": None}),
        ("e2vins.launch", ["config:=" + ECMD_CONFIG, "with_events:=false"], CORE - {"event_frontend"},
         {"event_frontend"}, {}),
        ("e2vins.launch", ["config:=" + ECMD_CONFIG, "bag:=" + bag, "rviz:=true"], CORE | {"player", "rviz"},
         set(), {"/use_sim_time": True}),
        ("ecmd.launch", [], CORE | {"rviz"}, {"player"},
         {"/feature_tracker/config_file": ECMD_CONFIG, "/use_sim_time": True}),
        ("ecmd.launch", ["bag:=" + bag, "gt_file:=" + gt, "rviz:=false"], CORE | {"player", "groundtruth"},
         {"rviz"}, {"/groundtruth/gt_file": gt, "/groundtruth/gt_topic": ""}),
        ("viode.launch", ["bag:=" + bag, "rviz:=false"], CORE | {"frames_to_events", "player", "groundtruth"},
         {"rviz"}, {"/groundtruth/gt_topic": "/odometry", "/frames_to_events/config_file": VIODE_CONFIG}),
        ("viode.launch", ["events_from_frames:=false", "gt_file:=" + gt, "rviz:=false"], CORE | {"groundtruth"},
         {"frames_to_events", "player"}, {"/groundtruth/gt_topic": "", "/groundtruth/gt_file": gt}),
        ("viode.launch", ["with_events:=false", "rviz:=false"], CORE - {"event_frontend"},
         {"event_frontend", "frames_to_events"}, {}),
        ("sim.launch", ["sequence:=" + seq, "rviz:=false"], CORE | {"player", "groundtruth"}, {"rviz"},
         {"/e2vins_estimator/config_file": seq_config, "/groundtruth/gt_file": gt, "/use_sim_time": True}),
        ("sim.launch", ["sequence:=" + seq, "mode:=residual", "rviz:=false"], CORE | {"player"}, {"rviz"},
         {"/e2vins_estimator/mode": "residual"}),
        ("sim.launch", ["config:=" + seq_config, "rviz:=false"], CORE, {"player", "groundtruth"},
         {"/use_sim_time": True}),
        ("sim.launch", ["config:=" + seq_config, "use_sim_time:=false", "rviz:=false"], CORE, {"player"},
         {"/use_sim_time": False}),
        # config_file:= as VINS-Fusion's launch files spell it; vins_topics:= and frame names to the estimator
        ("e2vins.launch", ["config_file:=" + ECMD_CONFIG], CORE, {"player"},
         {"/e2vins_estimator/config_file": ECMD_CONFIG, "/feature_tracker/config_file": ECMD_CONFIG,
          "/event_frontend/config_file": ECMD_CONFIG, "/e2vins_estimator/vins_topics": False,
          "/e2vins_estimator/world_frame": "world", "/e2vins_estimator/body_frame": "body"}),
        ("e2vins.launch", ["config:=" + ECMD_CONFIG, "config_file:=" + ECMD_CONFIG, "vins_topics:=true",
                           "world_frame:=odom", "body_frame:=imu_link"], CORE, set(),
         {"/e2vins_estimator/vins_topics": True, "/e2vins_estimator/world_frame": "odom",
          "/e2vins_estimator/body_frame": "imu_link"}),
        ("ecmd.launch", ["config_file:=" + VIODE_CONFIG, "vins_topics:=true", "rviz:=false"], CORE, {"rviz"},
         {"/e2vins_estimator/config_file": VIODE_CONFIG, "/e2vins_estimator/vins_topics": True}),
        ("viode.launch", ["config_file:=" + ECMD_CONFIG, "rviz:=false"], CORE | {"frames_to_events"}, {"rviz"},
         {"/frames_to_events/config_file": ECMD_CONFIG, "/e2vins_estimator/config_file": ECMD_CONFIG,
          "/e2vins_estimator/vins_topics": False}),
        ("sim.launch", ["config_file:=" + seq_config, "vins_topics:=true", "rviz:=false"], CORE,
         {"player", "groundtruth"}, {"/e2vins_estimator/config_file": seq_config,
                                     "/e2vins_estimator/vins_topics": True}),
        ("rviz.launch", ["config_file:=" + ECMD_CONFIG], {"rviz"}, CORE, {}),
        ("rviz.launch", [], {"rviz"}, CORE, {}),
        ("rviz.launch", ["bag:=" + bag], {"rviz", "player"}, CORE, {"/use_sim_time": True}),
    ]
    for launch_file, argv, present, absent, params in cases:
        failures_before = len(f.items)
        where = "%s %s" % (launch_file, " ".join(a.replace(tmp.name, "$TMP") for a in argv))
        try:
            config = load(launch_file, argv)
        except roslaunch.core.RLException as e:
            f.check(False, "%s: does not load: %s" % (where, str(e).splitlines()[0]))
            continue
        names = set(nodes_by_name(config))
        f.check(present <= names, "%s: missing nodes %s" % (where, sorted(present - names)))
        f.check(not (absent & names), "%s: unexpected nodes %s" % (where, sorted(absent & names)))
        for name, value in params.items():
            f.check(param(config, name) == value, "%s: %s = %r, want %r" % (where, name, param(config, name), value))
        check_nodes(f, where, config, rospack, skip_executables)
        check_graph(f, where, config)
        if "player" in names and launch_file == "ecmd.launch":
            f.check("--topics /DAVIS346_left/image /DAVIS346_left/events /DAVIS346_left/imu"
                    in nodes_by_name(config)["player"].args, "%s: player topics" % where)
        if "rviz" in names:
            rviz_args = nodes_by_name(config)["rviz"].args.split()
            f.check(len(rviz_args) == 2 and rviz_args[0] == "-d" and os.path.isfile(rviz_args[1]),
                    "%s: rviz args %r" % (where, rviz_args))
        print("%s %s: %d nodes" % ("ok  " if len(f.items) == failures_before else "FAIL", where, len(names)))

    expect_error(f, "e2vins.launch without config", "e2vins.launch", [], "config_or_config_file_is_required")
    for launch_file in ("e2vins.launch", "ecmd.launch", "viode.launch"):
        expect_error(f, "%s with config and config_file different" % launch_file, launch_file,
                     ["config:=" + ECMD_CONFIG, "config_file:=" + VIODE_CONFIG],
                     "config_and_config_file_differ_give_one")
    expect_error(f, "sim.launch without sequence or config", "sim.launch", [], "config_or_sequence_is_required")
    check_rviz(f)
    tmp.cleanup()

    for note in f.notes:
        print("note: " + note)
    for item in f.items:
        print("FAIL " + item)
    print("launch files: %d failures" % len(f.items))
    return 1 if f.items else 0


if __name__ == "__main__":
    sys.exit(run("--skip-executables" in sys.argv[1:]))
