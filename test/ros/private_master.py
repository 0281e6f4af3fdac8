#!/usr/bin/python3
"""Runs a command against a private ROS master on a free port.

    private_master.py [--] CMD ARGS...   run CMD with ROS_MASTER_URI set to a
                                         fresh master, then stop that master
    private_master.py --selftest         check the harness itself

The master is started as its own process and stopped by its PID, never by
name, so parallel tests and a user's roscore are left alone.
"""
import contextlib
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import xmlrpc.client


# Set in the yielded environment to keep the ROS log folder after the run.
KEEP_LOGS = "E2VINS_KEEP_ROS_LOGS"


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def master_is_up(uri):
    try:
        code, _, _ = xmlrpc.client.ServerProxy(uri).getSystemState("/private_master")
        return code == 1
    except (OSError, xmlrpc.client.Error):
        return False


@contextlib.contextmanager
def private_master(timeout=20.0):
    """Yields an environment dict pointing at a fresh master."""
    port = free_port()
    uri = "http://127.0.0.1:%d" % port
    env = dict(os.environ)
    env["ROS_MASTER_URI"] = uri
    env["ROS_HOSTNAME"] = "127.0.0.1"
    env["ROS_LOG_DIR"] = tempfile.mkdtemp(prefix="e2vins_roslog_")
    env["PATH"] = "/usr/bin:" + env.get("PATH", "")
    log = open(os.path.join(env["ROS_LOG_DIR"], "master.log"), "w")
    # roscore = master + rosout + parameter server, needed by roslaunch/rostest.
    master = subprocess.Popen(["/usr/bin/roscore", "-p", str(port)], env=env, stdout=log,
                              stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.time() + timeout
        while not master_is_up(uri):
            if master.poll() is not None:
                raise RuntimeError("roscore exited early (code %s); see %s" % (master.returncode, log.name))
            if time.time() > deadline:
                raise RuntimeError("roscore did not come up on port %d within %.0f s" % (port, timeout))
            time.sleep(0.2)
        yield env
    finally:
        # Stop the master's own process group (roscore and the children it started).
        try:
            os.killpg(master.pid, 15)
            master.wait(timeout=10)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(master.pid, 9)
        log.close()
        # The node logs matter only when something failed (see main).
        if env.get(KEEP_LOGS) or sys.exc_info()[0] is not None:
            print("private master: ROS logs kept in %s" % env["ROS_LOG_DIR"], file=sys.stderr)
        else:
            shutil.rmtree(env["ROS_LOG_DIR"], ignore_errors=True)


def selftest():
    with private_master() as env:
        uri = env["ROS_MASTER_URI"]
        assert master_is_up(uri), "master not reachable"
        probe = subprocess.run(["/usr/bin/rosparam", "set", "/e2vins_probe", "42"], env=env)
        assert probe.returncode == 0, "rosparam set failed"
        out = subprocess.run(["/usr/bin/rosparam", "get", "/e2vins_probe"], env=env,
                             capture_output=True, text=True)
        assert out.stdout.strip() == "42", "parameter server gave %r" % out.stdout
    assert not master_is_up(uri), "master still running after the harness stopped it"
    print("private master harness: ok (%s)" % uri)
    return 0


def main(argv):
    if argv[:1] == ["--selftest"]:
        return selftest()
    if argv[:1] == ["--"]:
        argv = argv[1:]
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    with private_master() as env:
        code = subprocess.call(argv, env=env)
        if code != 0:
            env[KEEP_LOGS] = "1"
        return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
