file(GLOB E2VINS_event_frontend_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(E2VINS_event_frontend_SOURCES)
  add_library(e2vins_event_frontend ${E2VINS_event_frontend_SOURCES})
  target_include_directories(e2vins_event_frontend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(e2vins_event_frontend PUBLIC e2vins_common)
endif()

# Nodes (ROS adapters) go below, one add_executable each.
if(E2VINS_event_frontend_SOURCES)
  add_executable(event_frontend_node nodes/event_frontend_node.cpp)
  target_include_directories(event_frontend_node SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
  target_link_libraries(event_frontend_node e2vins_event_frontend ${E2VINS_ROS_LIBRARIES})

  add_executable(frames_to_events_node nodes/frames_to_events_node.cpp)
  target_include_directories(frames_to_events_node SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
  target_link_libraries(frames_to_events_node e2vins_event_frontend ${E2VINS_ROS_LIBRARIES})
  set_target_properties(frames_to_events_node PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
endif()
