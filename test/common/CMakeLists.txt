e2vins_add_gtest(test_config SOURCES test_config.cpp LIBS e2vins_common)
e2vins_add_gtest(test_camera_model SOURCES test_camera_model.cpp LIBS e2vins_common)
