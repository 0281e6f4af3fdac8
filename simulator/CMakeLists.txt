# Dataset simulator: ROS-free core library + the bag-writing executable.
file(GLOB E2VINS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(e2vins_sim_core ${E2VINS_SIM_SOURCES})
target_include_directories(e2vins_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(e2vins_sim_core PUBLIC e2vins_event_frontend e2vins_common)
find_package(Threads REQUIRED)
target_link_libraries(e2vins_sim_core PUBLIC Threads::Threads)

add_executable(e2vins_sim app/e2vins_sim.cpp)
target_include_directories(e2vins_sim SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
target_link_libraries(e2vins_sim e2vins_sim_core ${E2VINS_ROS_LIBRARIES})
set_target_properties(e2vins_sim PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
