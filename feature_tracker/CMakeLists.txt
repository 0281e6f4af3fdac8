file(GLOB E2VINS_feature_tracker_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(E2VINS_feature_tracker_SOURCES)
  add_library(e2vins_feature_tracker ${E2VINS_feature_tracker_SOURCES})
  target_include_directories(e2vins_feature_tracker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(e2vins_feature_tracker PUBLIC e2vins_common)
endif()

# ROS adapter; the message conversions it shares with the other nodes are in common/nodes.
add_executable(feature_tracker_node nodes/feature_tracker_node.cpp)
target_include_directories(feature_tracker_node SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
target_link_libraries(feature_tracker_node e2vins_feature_tracker ${E2VINS_ROS_LIBRARIES})
set_target_properties(feature_tracker_node PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
