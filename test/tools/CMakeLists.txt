# Python unit tests of tools/evaluate and tools/run_suite (numpy, evo,
# matplotlib from the project venv that `make deps` creates).
# PROJECT_SOURCE_DIR is the package root, also under catkin_make where
# CMAKE_SOURCE_DIR is the workspace's src/.
set(E2VINS_VENV_PYTHON ${PROJECT_SOURCE_DIR}/.venv/bin/python)
if(NOT EXISTS ${E2VINS_VENV_PYTHON})
  message(STATUS "tools_evaluate: ${E2VINS_VENV_PYTHON} not found yet (created by `make deps`)")
endif()
add_test(NAME tools_evaluate
         COMMAND ${E2VINS_VENV_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/test/tools -v
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# matplotlib needs a writable config/cache dir even when HOME is not writable
set_tests_properties(tools_evaluate PROPERTIES
  ENVIRONMENT "MPLBACKEND=Agg;MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig" LABELS "integration;slow")
