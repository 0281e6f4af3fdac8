# The system layer: what the pipeline keeps about tracks, and the back end
# running beside the front ends.
e2vins_add_gtest(test_track_lifetimes SOURCES test_track_lifetimes.cpp LIBS e2vins_system)
e2vins_add_gtest(test_back_end_overlap SOURCES test_back_end_overlap.cpp LIBS e2vins_system)
