# The offline bag tool: converted events added to a copy of a bag. The
# converter is in e2vins_event_frontend, the message adapters beside the node
# (frames_to_events_node) in event_frontend/nodes and in common/nodes.
add_executable(e2vins_add_events_to_bag add_events_to_bag.cpp)
target_include_directories(e2vins_add_events_to_bag PRIVATE ${PROJECT_SOURCE_DIR}/event_frontend/nodes)
target_include_directories(e2vins_add_events_to_bag SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
target_link_libraries(e2vins_add_events_to_bag e2vins_event_frontend ${E2VINS_ROS_LIBRARIES})
set_target_properties(e2vins_add_events_to_bag PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS e2vins_add_events_to_bag RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
