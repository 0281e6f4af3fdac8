# End to end on simulator data: simulate, run e2vins_offline, score with evo.
add_test(NAME offline_e2e_ate
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/run_offline_e2e.sh ${PROJECT_SOURCE_DIR} ${CATKIN_DEVEL_PREFIX})
set_tests_properties(offline_e2e_ate PROPERTIES LABELS "integration;slow")

# Initialization at a junction that the motion before the stop could not give.
add_test(NAME offline_junction_init
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/run_junction_init.sh ${PROJECT_SOURCE_DIR} ${CATKIN_DEVEL_PREFIX})
set_tests_properties(offline_junction_init PROPERTIES LABELS "integration;slow")

# Stereo visual odometry (imu: 0) on the simulator's stereo sequence.
add_test(NAME offline_stereo_vo
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/run_stereo_vo.sh ${PROJECT_SOURCE_DIR} ${CATKIN_DEVEL_PREFIX})
set_tests_properties(offline_stereo_vo PROPERTIES LABELS "integration;slow")

# --print-config writes a config that loads back and prints itself unchanged.
add_test(NAME offline_print_config
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/run_print_config.sh ${PROJECT_SOURCE_DIR} ${CATKIN_DEVEL_PREFIX})
set_tests_properties(offline_print_config PROPERTIES LABELS "integration")
