e2vins_add_gtest(test_feature_tracker
  SOURCES test_feature_tracker.cpp
  LIBS e2vins_feature_tracker)
e2vins_add_gtest(test_corner_detector
  SOURCES test_corner_detector.cpp
  LIBS e2vins_feature_tracker)
e2vins_add_gtest(test_affine_refinement
  SOURCES test_affine_refinement.cpp
  LIBS e2vins_feature_tracker)
e2vins_add_gtest(test_grayscale
  SOURCES test_grayscale.cpp
  LIBS e2vins_feature_tracker)
e2vins_add_gtest(test_publish_gate
  SOURCES test_publish_gate.cpp
  LIBS e2vins_feature_tracker)

# The header-only ROS message conversion shared by the nodes.
e2vins_add_gtest(test_feature_msg
  SOURCES test_feature_msg.cpp
  LIBS e2vins_common ${E2VINS_ROS_LIBRARIES})
target_include_directories(test_feature_msg SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})

# bench: bench_feature_tracker
add_executable(bench_feature_tracker bench_feature_tracker.cpp)
target_link_libraries(bench_feature_tracker e2vins_feature_tracker)

# Stereo: the cam0 -> cam1 matcher, the stamp pairing, and both through the pipeline.
e2vins_add_gtest(test_stereo_matcher
  SOURCES test_stereo_matcher.cpp
  LIBS e2vins_feature_tracker)
e2vins_add_gtest(test_stereo_image_buffer
  SOURCES test_stereo_image_buffer.cpp
  LIBS e2vins_feature_tracker)
e2vins_add_gtest(test_stereo_pipeline
  SOURCES test_stereo_pipeline.cpp
  LIBS e2vins_system)

e2vins_add_gtest(test_ego_motion_check
  SOURCES test_ego_motion_check.cpp
  LIBS e2vins_feature_tracker)
