if(TARGET e2vins_estimator AND TARGET e2vins_sim_core)
  e2vins_add_gtest(test_estimator_init_sim
    SOURCES test_init_sim.cpp
    LIBS e2vins_estimator e2vins_sim_core)
endif()
