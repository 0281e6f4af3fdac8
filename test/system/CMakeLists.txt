# The system layer: what the pipeline keeps about tracks, the back end
# running beside the front ends, and the state at IMU rate.
e2vins_add_gtest(test_track_lifetimes SOURCES test_track_lifetimes.cpp LIBS e2vins_system)
e2vins_add_gtest(test_back_end_overlap SOURCES test_back_end_overlap.cpp LIBS e2vins_system)
e2vins_add_gtest(test_imu_rate_state SOURCES test_imu_rate_state.cpp LIBS e2vins_system)
