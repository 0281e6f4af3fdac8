# Launch files, rviz config and the ground-truth tools (tools/groundtruth).
# Debian's python3 has roslaunch/rosbag/rospy; sourcing the devel space puts
# this package and its built nodes on the ROS paths.
set(E2VINS_LAUNCH_TEST_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(E2VINS_DEVEL_SETUP ${CATKIN_DEVEL_PREFIX}/setup.bash)
set(E2VINS_LAUNCH_TEST_ENV "ROS_HOME=${CMAKE_CURRENT_BINARY_DIR}/ros_home;ROS_LOG_DIR=${CMAKE_CURRENT_BINARY_DIR}/ros_log")

# Every launch file loads with its arguments and names existing nodes/files.
add_test(NAME launch_files
         COMMAND /bin/bash -c "source ${E2VINS_DEVEL_SETUP} && /usr/bin/python3 ${E2VINS_LAUNCH_TEST_DIR}/check_launch_files.py")

# Bag / gt.txt to TUM conversion and the rviz overlay alignment (no master).
add_test(NAME groundtruth_tools
         COMMAND /usr/bin/python3 -m unittest discover -s ${E2VINS_LAUNCH_TEST_DIR} -p "test_*.py" -v)

# groundtruth_node via rosrun against a private master.
add_test(NAME groundtruth_node
         COMMAND /usr/bin/python3 ${E2VINS_PRIVATE_MASTER} --
                 /bin/bash -c "source ${E2VINS_DEVEL_SETUP} && /usr/bin/python3 ${E2VINS_LAUNCH_TEST_DIR}/groundtruth_node_check.py")

set_tests_properties(launch_files groundtruth_tools groundtruth_node PROPERTIES
  ENVIRONMENT "${E2VINS_LAUNCH_TEST_ENV}" TIMEOUT 120 LABELS ros)

# Bag playback started by a launch file ends the launch; GT node on sim time.
add_test(NAME launch_playback
         COMMAND /usr/bin/python3 ${E2VINS_PRIVATE_MASTER} --
                 /bin/bash -c "source ${E2VINS_DEVEL_SETUP} && /usr/bin/python3 ${E2VINS_LAUNCH_TEST_DIR}/playback_check.py")
set_tests_properties(launch_playback PROPERTIES ENVIRONMENT "${E2VINS_LAUNCH_TEST_ENV}" TIMEOUT 180 LABELS "ros;integration")

# The install space: nodes, libraries, launch files and configs found there alone.
add_test(NAME install_space
         COMMAND /bin/bash ${E2VINS_LAUNCH_TEST_DIR}/run_install_space.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(install_space PROPERTIES TIMEOUT 300 LABELS "ros;integration")

# catkin_lint finds no error in the package.
add_test(NAME catkin_lint COMMAND /bin/bash ${E2VINS_LAUNCH_TEST_DIR}/run_catkin_lint.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(catkin_lint PROPERTIES TIMEOUT 120 LABELS "ros")
