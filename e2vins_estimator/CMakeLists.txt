file(GLOB E2VINS_estimator_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(E2VINS_estimator_SOURCES)
  add_library(e2vins_estimator ${E2VINS_estimator_SOURCES})
  target_include_directories(e2vins_estimator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  find_package(Threads REQUIRED)
  target_link_libraries(e2vins_estimator PUBLIC e2vins_common e2vins_feature_tracker e2vins_event_frontend Ceres::ceres
                        Threads::Threads)
endif()

# Nodes and the offline runner (ROS adapters), built once the pipeline is in.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/pipeline.cpp)
  foreach(exe e2vins_estimator_node e2vins_offline)
    add_executable(${exe} nodes/${exe}.cpp)
    target_include_directories(${exe} SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
    target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/feature_tracker/nodes)
    target_link_libraries(${exe} e2vins_estimator ${E2VINS_ROS_LIBRARIES})
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
  endforeach()
endif()
