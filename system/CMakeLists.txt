# The system layer: the pipeline that drives both front ends and the back
# end, the files a run writes, and the ROS adapters that run it (the node and
# the offline runner). ROS-free except nodes/.
file(GLOB E2VINS_SYSTEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(e2vins_system ${E2VINS_SYSTEM_SOURCES})
target_include_directories(e2vins_system PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(e2vins_system PUBLIC e2vins_estimator e2vins_feature_tracker e2vins_event_frontend
                      e2vins_common Threads::Threads)

foreach(exe e2vins_estimator_node e2vins_offline)
  add_executable(${exe} nodes/${exe}.cpp)
  target_include_directories(${exe} SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
  target_link_libraries(${exe} e2vins_system ${E2VINS_ROS_LIBRARIES})
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()
