# End-to-end ROS test: a fresh 12 s simulator sequence played at 1x
# through launch/e2vins.launch; e2e_odometry_check.py checks rate and ATE.
# The sequence (~165 MB) is made by a ctest fixture before the rostest and
# removed after it; `ctest -R rostest_e2e_sim` pulls the fixture in.
set(E2E_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(E2E_SEQUENCE ${CMAKE_CURRENT_BINARY_DIR}/sequence)

# ATE / alignment maths of the checker (numpy: the project venv, which also
# sees Debian's ROS modules).
add_test(NAME rostest_e2e_metrics
         COMMAND /bin/sh -c "py=${PROJECT_SOURCE_DIR}/.venv/bin/python; [ -x \"$py\" ] || { echo 'rostest_e2e_metrics: no venv at ${PROJECT_SOURCE_DIR}/.venv (run make deps)'; exit 1; }; exec \"$py\" -m unittest discover -s ${E2E_DIR} -p 'test_*.py' -v")
set_tests_properties(rostest_e2e_metrics PROPERTIES TIMEOUT 60 LABELS unit)

if(TARGET e2vins_sim)
  add_test(NAME rostest_e2e_make_sequence
           COMMAND /bin/sh -c "rm -rf '${E2E_SEQUENCE}' && '$<TARGET_FILE:e2vins_sim>' --layout ecmd --level none --seed 1 --duration 12 --threads 2 --out '${E2E_SEQUENCE}'")
  set_tests_properties(rostest_e2e_make_sequence PROPERTIES FIXTURES_SETUP e2e_sequence TIMEOUT 240
                       LABELS "ros;integration;slow")
  add_test(NAME rostest_e2e_remove_sequence COMMAND ${CMAKE_COMMAND} -E rm -rf ${E2E_SEQUENCE})
  set_tests_properties(rostest_e2e_remove_sequence PROPERTIES FIXTURES_CLEANUP e2e_sequence
                       LABELS "ros;integration;slow")

  e2vins_add_rostest(rostest_e2e_sim ${E2E_DIR}/e2e_sim.test)
  set_tests_properties(rostest_e2e_sim PROPERTIES
    FIXTURES_REQUIRED e2e_sequence
    ENVIRONMENT "E2VINS_E2E_SEQUENCE=${E2E_SEQUENCE};ROS_HOME=${CMAKE_CURRENT_BINARY_DIR}/ros_home"
    TIMEOUT 240)
else()
  add_test(NAME rostest_e2e_sim COMMAND /bin/sh -c "echo 'rostest_e2e_sim: target e2vins_sim (simulator/) is missing'; exit 1")
endif()
