e2vins_add_gtest(test_config SOURCES test_config.cpp LIBS e2vins_common)
e2vins_add_gtest(test_camera_model SOURCES test_camera_model.cpp LIBS e2vins_common)
e2vins_add_gtest(test_trajectory_alignment SOURCES test_trajectory_alignment.cpp LIBS e2vins_common)
e2vins_add_gtest(test_tum_trajectory SOURCES test_tum_trajectory.cpp LIBS e2vins_common)

# The header-only IMU message conversion shared by the nodes (common/nodes).
e2vins_add_gtest(test_imu_msg SOURCES test_imu_msg.cpp LIBS e2vins_common ${E2VINS_ROS_LIBRARIES})
target_include_directories(test_imu_msg SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
e2vins_add_gtest(test_config_writer SOURCES test_config_writer.cpp LIBS e2vins_common)
