# Reliability: faulty bags through the offline runner, bad configs
# into the runner and the three nodes. Simulator base bags are made once per
# build tree and cached in reliability_bags/ (remade when the simulator is rebuilt).
set(E2VINS_RELIABILITY_ENV
  "E2VINS_OFFLINE=$<TARGET_FILE:e2vins_offline>"
  "E2VINS_SIM_BIN=$<TARGET_FILE:e2vins_sim>"
  "E2VINS_FAULT_INJECT=${PROJECT_SOURCE_DIR}/tools/fault_inject/fault_inject"
  "E2VINS_RELIABILITY_CACHE=${CMAKE_CURRENT_BINARY_DIR}/reliability_bags"
  "E2VINS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

if(TARGET e2vins_offline AND TARGET e2vins_sim)
  add_test(NAME reliability_offline_faults
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_offline_faults.py -v)
  set_tests_properties(reliability_offline_faults PROPERTIES ENVIRONMENT "${E2VINS_RELIABILITY_ENV}"
                       TIMEOUT 600 LABELS "integration;reliability;slow")
endif()

if(TARGET e2vins_offline AND TARGET e2vins_sim AND TARGET feature_tracker_node AND TARGET event_frontend_node
   AND TARGET e2vins_estimator_node)
  add_test(NAME reliability_bad_configs
           COMMAND /usr/bin/python3 ${E2VINS_PRIVATE_MASTER} --
                   /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_configs.py -v)
  set_tests_properties(reliability_bad_configs PROPERTIES
    ENVIRONMENT "${E2VINS_RELIABILITY_ENV};E2VINS_NODE_DIR=${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}"
    TIMEOUT 300 LABELS "integration;reliability;ros")
endif()

# Pipeline counters fed directly, no bag, no ROS.
e2vins_add_gtest(test_pipeline_faults SOURCES test_pipeline_faults.cpp LIBS e2vins_system)

# A looped bag played into the tracker and event front-end nodes.
if(TARGET feature_tracker_node AND TARGET event_frontend_node AND TARGET e2vins_sim)
  add_test(NAME reliability_nodes_looped_bag
           COMMAND /usr/bin/python3 ${E2VINS_PRIVATE_MASTER} --
                   /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_nodes_looped_bag.py -v)
  set_tests_properties(reliability_nodes_looped_bag PROPERTIES
    ENVIRONMENT "${E2VINS_RELIABILITY_ENV};E2VINS_NODE_DIR=${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION}"
    TIMEOUT 300 LABELS "integration;reliability;ros")
endif()

# The IMU-vs-vision consistency check of failure detection, on known geometry.
e2vins_add_gtest(test_imu_consistency SOURCES test_imu_consistency.cpp LIBS e2vins_estimator)
