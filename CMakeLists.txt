cmake_minimum_required(VERSION 3.16)
project(e2vins CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# CI builds with warnings as errors (make WERROR=ON); a user's newer compiler
# with new warnings still builds.
option(E2VINS_WERROR "Treat compiler warnings as errors" OFF)
if(E2VINS_WERROR)
  add_compile_options(-Werror)
endif()

option(E2VINS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
if(E2VINS_SANITIZE)
  # Without UBSan's null, alignment and object-size checks, which doubled the
  # compile time of the Eigen/Ceres files: ASan reports null dereferences and
  # out-of-bounds accesses itself, and x86 tolerates unaligned scalar loads.
  set(E2VINS_SANITIZERS -fsanitize=address,undefined -fno-sanitize=null,alignment,object-size)
  add_compile_options(${E2VINS_SANITIZERS} -fno-omit-frame-pointer)
  add_link_options(${E2VINS_SANITIZERS})
endif()

# Executables sit in lib/e2vins/ and the shared libraries in lib/, in the
# devel space as in the install space: one relative RPATH serves both, so
# installing copies the files as they are.
set(CMAKE_BUILD_WITH_INSTALL_RPATH ON)
set(CMAKE_INSTALL_RPATH "$ORIGIN:$ORIGIN/..")

find_package(catkin REQUIRED COMPONENTS
  roscpp rosbag std_msgs sensor_msgs nav_msgs geometry_msgs visualization_msgs
  cv_bridge image_transport tf2_ros topic_tools)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc video features2d calib3d imgcodecs highgui)
find_package(Ceres REQUIRED)

catkin_package()

include(${PROJECT_SOURCE_DIR}/cmake/precompiled_headers.cmake)

# Libraries under common/, feature_tracker/, event_frontend/, e2vins_estimator/, system/,
# simulator/ are ROS-free; only targets built from a nodes/ (or app/) folder or
# tools/ link ROS. Layers, each linking only those below it: common; the two
# front ends and the estimator (each on common alone); system (the pipeline
# joining them); simulator and tools on top. common/nodes holds the ROS
# message adapters every node shares.
set(E2VINS_ROS_INCLUDE_DIRS ${catkin_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/common/nodes)
set(E2VINS_ROS_LIBRARIES ${catkin_LIBRARIES})

add_subdirectory(common)
add_subdirectory(event_frontend)
add_subdirectory(feature_tracker)
add_subdirectory(e2vins_estimator)
add_subdirectory(system)
add_subdirectory(simulator)
add_subdirectory(tools)

# Install space (catkin_make install, or cmake --install): the nodes, the
# offline runner and the simulator with the shared libraries they load, the
# ground-truth node, launch files, rviz config and configs, where rosrun and
# roslaunch look for them.
install(TARGETS e2vins_common e2vins_feature_tracker e2vins_event_frontend e2vins_estimator e2vins_system
                e2vins_sim_core
        LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
        ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS feature_tracker_node event_frontend_node frames_to_events_node e2vins_estimator_node
                e2vins_offline e2vins_sim
        RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS scripts/groundtruth_node DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY tools/groundtruth/ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/tools/groundtruth
        FILES_MATCHING PATTERN "*.py")
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# The scripts under tools/ run from the source tree, where they find the
# build and each other by their own path: they are not installed.
#catkin_lint: ignore uninstalled_script

if(CATKIN_ENABLE_TESTING)
  enable_testing()
  add_subdirectory(test)
endif()

e2vins_use_precompiled_headers()
