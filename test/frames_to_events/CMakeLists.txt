e2vins_add_gtest(test_frames_to_events SOURCES test_frames_to_events.cpp LIBS e2vins_event_frontend)
# Converted frames vs the simulator's own events on a short sequence.
if(TARGET e2vins_sim_core)
  e2vins_add_gtest(test_frames_to_events_sim SOURCES test_frames_to_events_sim.cpp LIBS e2vins_sim_core e2vins_event_frontend
                   LABELS integration slow)
endif()
# The offline bag tool, run as a user would (no roscore needed).
if(TARGET e2vins_add_events_to_bag)
  e2vins_add_gtest(test_add_events_to_bag SOURCES test_add_events_to_bag.cpp
                   LIBS e2vins_event_frontend ${E2VINS_ROS_LIBRARIES})
  if(TARGET test_add_events_to_bag)
    target_include_directories(test_add_events_to_bag SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
    target_compile_definitions(test_add_events_to_bag PRIVATE
      E2VINS_ADD_EVENTS_TOOL="$<TARGET_FILE:e2vins_add_events_to_bag>")
    add_dependencies(test_add_events_to_bag e2vins_add_events_to_bag)
  endif()
endif()
# The node under a private master: bad config exits, frames in -> packets out.
if(TARGET frames_to_events_node)
  add_test(NAME test_frames_to_events_node
           COMMAND /usr/bin/python3 ${E2VINS_PRIVATE_MASTER} --
                   /bin/bash -c "source ${CATKIN_DEVEL_PREFIX}/setup.bash && /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_frames_to_events_node.py $<TARGET_FILE:frames_to_events_node> ${PROJECT_SOURCE_DIR}/config/viode/viode_mono_imu.yaml")
  set_tests_properties(test_frames_to_events_node PROPERTIES LABELS "ros;integration")
endif()
# One-core throughput at 752x480, 20 Hz.
if(TARGET e2vins_sim_core)
  # bench: bench_frames_to_events
  add_executable(bench_frames_to_events bench_frames_to_events.cpp)
  target_link_libraries(bench_frames_to_events e2vins_sim_core e2vins_event_frontend)
endif()
