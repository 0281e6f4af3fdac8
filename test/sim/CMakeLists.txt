e2vins_add_gtest(test_sim_kinematics SOURCES test_sim_kinematics.cpp LIBS e2vins_sim_core)
e2vins_add_gtest(test_sim_sequence SOURCES test_sim_sequence.cpp LIBS e2vins_sim_core)
e2vins_add_gtest(test_sim_stereo SOURCES test_sim_stereo.cpp LIBS e2vins_sim_core)
# The handheld profile: clock faults, misstated IMU noise, rolling shutter, its options and outputs.
e2vins_add_gtest(test_sim_handheld SOURCES test_sim_handheld.cpp LIBS e2vins_sim_core)
# The stop_and_go scenario: its stops, the lead vehicle, junction_stop unchanged.
e2vins_add_gtest(test_sim_stop_and_go SOURCES test_sim_stop_and_go.cpp LIBS e2vins_sim_core)
# e2vins_sim --stereo run as a user would (no roscore): bag topics and the written config.
if(TARGET e2vins_sim)
  e2vins_add_gtest(test_sim_stereo_bag SOURCES test_sim_stereo_bag.cpp LIBS e2vins_sim_core ${E2VINS_ROS_LIBRARIES})
  if(TARGET test_sim_stereo_bag)
    target_include_directories(test_sim_stereo_bag SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
    target_compile_definitions(test_sim_stereo_bag PRIVATE E2VINS_SIM_TOOL="$<TARGET_FILE:e2vins_sim>")
    add_dependencies(test_sim_stereo_bag e2vins_sim)
  endif()
endif()
# The stereo matcher on rendered pairs (sim core + feature tracker, no ROS).
if(TARGET e2vins_feature_tracker)
  e2vins_add_gtest(test_stereo_matcher_sim SOURCES test_stereo_matcher_sim.cpp LIBS e2vins_sim_core e2vins_feature_tracker)
endif()
# The estimator with ground-truth tracks (tools/track_oracle).
if(TARGET e2vins_track_oracle_core)
  e2vins_add_gtest(test_track_oracle SOURCES test_track_oracle.cpp LIBS e2vins_track_oracle_core
                   LABELS integration slow)
endif()
# bench: bench_sim, the simulator's speed (run by make bench).
if(TARGET e2vins_sim)
  add_executable(bench_sim bench_sim.cpp)
  target_compile_definitions(bench_sim PRIVATE
    E2VINS_SIM_BINARY="${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}/e2vins_sim")
  add_dependencies(bench_sim e2vins_sim)
endif()
