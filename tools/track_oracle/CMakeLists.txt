# The estimator on the simulator with KLT or ground-truth tracks, no bag in
# between: what the tracker's error costs. ROS-free.
add_library(e2vins_track_oracle_core oracle_tracks.cpp track_oracle_run.cpp)
target_include_directories(e2vins_track_oracle_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(e2vins_track_oracle_core PUBLIC e2vins_sim_core e2vins_system)

add_executable(e2vins_track_oracle e2vins_track_oracle.cpp)
target_link_libraries(e2vins_track_oracle e2vins_track_oracle_core)
set_target_properties(e2vins_track_oracle PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
