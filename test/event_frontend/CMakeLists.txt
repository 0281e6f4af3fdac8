e2vins_add_gtest(test_event_frontend
  SOURCES test_event_text_reader.cpp test_event_buffer.cpp test_gyro_history.cpp
          test_motion_compensation.cpp test_dynamicity.cpp test_dynamicity_support.cpp
          test_feature_dynamicity.cpp test_accumulation_reference.cpp
  LIBS e2vins_event_frontend)

# bench: bench_event_frontend
add_executable(bench_event_frontend bench_event_frontend.cpp)
target_link_libraries(bench_event_frontend e2vins_event_frontend)
target_include_directories(bench_event_frontend PRIVATE ${PROJECT_SOURCE_DIR}/test/support)
