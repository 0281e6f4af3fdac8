if(TARGET e2vins_estimator)
  e2vins_add_gtest(test_imu_preintegration SOURCES test_imu_preintegration.cpp LIBS e2vins_estimator)
  e2vins_add_gtest(test_estimator_factors SOURCES test_factors.cpp LIBS e2vins_estimator)
  e2vins_add_gtest(test_imu_noise_scale SOURCES test_imu_noise_scale.cpp LIBS e2vins_estimator)
  e2vins_add_gtest(test_standstill SOURCES test_standstill.cpp LIBS e2vins_estimator)
  e2vins_add_gtest(test_rest_initialization SOURCES test_rest_initialization.cpp LIBS e2vins_estimator)
  e2vins_add_gtest(test_marginalization SOURCES test_marginalization.cpp LIBS e2vins_estimator)
  e2vins_add_gtest(test_estimator SOURCES test_estimator.cpp LIBS e2vins_estimator LABELS integration slow)
  e2vins_add_gtest(test_estimator_calibration SOURCES test_estimator_calibration.cpp LIBS e2vins_estimator
                   LABELS integration slow)
  e2vins_add_gtest(test_estimator_stereo_vo SOURCES test_estimator_stereo_vo.cpp LIBS e2vins_estimator
                   LABELS integration slow)

  # bench: bench_estimator
  add_executable(bench_estimator bench_estimator.cpp)
  target_link_libraries(bench_estimator e2vins_estimator)
endif()
