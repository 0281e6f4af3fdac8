if(TARGET e2vins_estimator AND TARGET e2vins_sim_core)
  e2vins_add_gtest(test_estimator_init_sim
    SOURCES test_init_sim.cpp init_sim_run.cpp initializer_replay.cpp exact_pose_alignment.cpp
            window_imu.cpp window_metrics.cpp
    LIBS e2vins_estimator e2vins_feature_tracker e2vins_sim_core
    LABELS integration slow)
endif()
