"""Shared by the launch checks: run a check's main(work_dir) in a fresh
temporary folder that is removed afterwards, whatever the outcome."""
import shutil
import tempfile


def run_in_temp_dir(main):
    work = tempfile.mkdtemp(prefix="e2vins_launch_test_")
    try:
        return main(work)
    finally:
        shutil.rmtree(work, ignore_errors=True)
