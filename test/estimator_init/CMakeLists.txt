if(TARGET e2vins_estimator)
  e2vins_add_gtest(test_estimator_init
    SOURCES test_alignment.cpp test_sfm.cpp test_initialization.cpp synthetic_window.cpp
    LIBS e2vins_estimator)

  # bench: bench_initialization
  add_executable(bench_initialization bench_initialization.cpp synthetic_window.cpp)
  target_link_libraries(bench_initialization e2vins_estimator)
endif()
