"""Reading pose text files (TUM, ECMD gt.txt and similar) and writing TUM.

Accepted: fields separated by spaces, tabs, commas or semicolons; blank lines;
comment lines ('#', '%', '//'); header lines before the first data line. When
a header names the columns (e.g. 'timestamp,x,y,z,qw,qx,qy,qz' or EuRoC's
'#timestamp, p_RS_R_x [m], ..., q_RS_w []'), columns are taken by name,
otherwise positionally as 't x y z qx qy qz qw' (or with --quat-order wxyz,
't x y z qw qx qy qz'); extra trailing columns are ignored. Times are seconds,
or nanoseconds when given as integers beyond 1e15.
"""

import math
import os
import re

from poses import GroundTruthError, Pose, format_stamp, normalized, sorted_unique, stamp_from_text

_SEPARATORS = re.compile(r"[,;\s]+")
_ROLES = ("t", "px", "py", "pz", "qx", "qy", "qz", "qw")
_QUAT_WORDS = ("q", "quat", "quaternion", "orientation", "rot", "rotation")


def _column_role(name):
    """'t', 'px'..'pz', 'qx'..'qw' or None for one header field."""
    text = re.sub(r"\[.*?\]", "", name).strip().lower().lstrip("#%/ ")
    parts = [p for p in re.split(r"[^a-z0-9]+", text) if p]
    if not parts:
        return None
    last = parts[-1]
    if any(w in ("t", "time", "timestamp", "stamp", "sec", "secs") for w in parts) or "time" in text:
        return "t"
    if last in ("qx", "qy", "qz", "qw"):
        return last
    if last in ("x", "y", "z", "w") and any(p in _QUAT_WORDS for p in parts[:-1]):
        return "q" + last
    if last == "w":
        return "qw"
    if last in ("x", "y", "z", "tx", "ty", "tz", "px", "py", "pz"):
        return "p" + last[-1]
    return None


def _header_fields(text):
    """Column names; names may hold spaces ('p_x [m]') when commas, semicolons
    or tabs separate them."""
    text = text.lstrip("#%/ \t")
    if re.search(r"[,;\t]", text):
        return [x.strip() for x in re.split(r"[,;\t]", text) if x.strip()]
    return text.split()


def _columns_from_header(fields):
    """Index per role if the header names all eight columns, else None."""
    index = {}
    for i, name in enumerate(fields):
        role = _column_role(name)
        if role and role not in index:
            index[role] = i
    if all(r in index for r in _ROLES):
        return [index[r] for r in _ROLES]
    return None


def _positional_columns(quat_order):
    if quat_order == "xyzw":
        return [0, 1, 2, 3, 4, 5, 6, 7]
    if quat_order == "wxyz":
        return [0, 1, 2, 3, 5, 6, 7, 4]
    raise GroundTruthError("quaternion order must be xyzw or wxyz, got %r" % quat_order)


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


def read_pose_text(path, quat_order="xyzw"):
    """Poses of a TUM-like text file, sorted by time, duplicates dropped."""
    if not os.path.isfile(path):
        raise GroundTruthError("%s: ground-truth file not found" % path)
    columns = None
    default_columns = _positional_columns(quat_order)
    poses = []
    with open(path, "r", encoding="utf-8", errors="replace") as f:
        for lineno, line in enumerate(f, start=1):
            where = "%s:%d: " % (path, lineno)
            text = line.strip()
            if not text:
                continue
            fields = [x for x in _SEPARATORS.split(text) if x]
            is_comment = text[0] in "#%" or text.startswith("//")
            if is_comment or not _is_number(fields[0]):
                if poses and not is_comment:
                    raise GroundTruthError(where + "not a number in %r" % text[:60])
                if not poses:
                    columns = _columns_from_header(_header_fields(text)) or columns
                continue
            use = columns or default_columns
            if len(fields) <= max(use):
                raise GroundTruthError(where + "expected at least %d fields (t x y z + quaternion), got %d"
                                       % (max(use) + 1, len(fields)))
            stamp = stamp_from_text(fields[use[0]], where)
            try:
                values = [float(fields[i]) for i in use[1:]]
            except ValueError:
                raise GroundTruthError(where + "not a number in %r" % text[:60]) from None
            if not all(math.isfinite(v) for v in values):
                raise GroundTruthError(where + "NaN or infinite value")
            poses.append(Pose(stamp, tuple(values[0:3]), normalized(values[3:7], where)))
    if not poses:
        raise GroundTruthError("%s: no poses in file" % path)
    return sorted_unique(poses)


def format_tum_line(pose):
    return "%s %.9f %.9f %.9f %.9f %.9f %.9f %.9f" % ((format_stamp(pose.stamp_ns),) + tuple(pose.p) + tuple(pose.q))


def write_tum(path, poses):
    """TUM file 't tx ty tz qx qy qz qw'; raises GroundTruthError on I/O failure."""
    try:
        folder = os.path.dirname(os.path.abspath(path))
        os.makedirs(folder, exist_ok=True)
        with open(path, "w") as f:
            f.write("# t tx ty tz qx qy qz qw\n")
            for pose in poses:
                f.write(format_tum_line(pose) + "\n")
    except OSError as e:
        raise GroundTruthError("%s: cannot write: %s" % (path, e.strerror or e)) from None
