# Frames-to-events ROS adapters: the node (source in event_frontend/nodes/)
# and the offline bag tool. The converter itself is in e2vins_event_frontend.
set(E2VINS_F2E_BIN_DIR ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

add_executable(frames_to_events_node ${PROJECT_SOURCE_DIR}/event_frontend/nodes/frames_to_events_node.cpp)
target_include_directories(frames_to_events_node PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(frames_to_events_node SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
target_link_libraries(frames_to_events_node e2vins_event_frontend ${E2VINS_ROS_LIBRARIES})
set_target_properties(frames_to_events_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${E2VINS_F2E_BIN_DIR})

add_executable(e2vins_add_events_to_bag add_events_to_bag.cpp)
target_include_directories(e2vins_add_events_to_bag PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(e2vins_add_events_to_bag SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
target_link_libraries(e2vins_add_events_to_bag e2vins_event_frontend ${E2VINS_ROS_LIBRARIES})
set_target_properties(e2vins_add_events_to_bag PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${E2VINS_F2E_BIN_DIR})
