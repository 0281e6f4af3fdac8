# What VINS-Fusion users rely on, unit-tested: vio.csv and the output-folder
# fallback (RunOutputs, ROS-free), the odometry message (twist in the child
# frame) and the choice of the config file of a node (header-only ROS adapters).
if(TARGET e2vins_system)
  e2vins_add_gtest(test_run_outputs SOURCES test_run_outputs.cpp LIBS e2vins_system)

  e2vins_add_gtest(test_node_adapters SOURCES test_node_adapters.cpp LIBS e2vins_common ${E2VINS_ROS_LIBRARIES})
  if(TARGET test_node_adapters)
    target_include_directories(test_node_adapters PRIVATE ${PROJECT_SOURCE_DIR}/system/nodes)
    target_include_directories(test_node_adapters SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
  endif()
endif()
