# Per-stage CPU profile of the event front end on a recorded sequence
# (doc/performance.md); event_frontend_profile.sh runs it.
add_executable(e2vins_profile_event_frontend profile_event_frontend.cpp)
target_include_directories(e2vins_profile_event_frontend SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
target_link_libraries(e2vins_profile_event_frontend e2vins_event_frontend ${E2VINS_ROS_LIBRARIES})
set_target_properties(e2vins_profile_event_frontend PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
