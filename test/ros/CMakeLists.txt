# ROS integration tests: each runs under a private master (private_master.py).
add_test(NAME ros_private_master_harness COMMAND /usr/bin/python3 ${E2VINS_PRIVATE_MASTER} --selftest)
set_tests_properties(ros_private_master_harness PROPERTIES LABELS ros)

