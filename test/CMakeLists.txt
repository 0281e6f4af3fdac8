find_package(GTest REQUIRED)
set(E2VINS_FIXTURES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)

# E2VINS_TEST_OBJECTS_FROM=<a normal build of this source tree>: the gtest
# executables are linked from that build's object files of the test sources
# instead of compiling them again. The sanitizer build uses it: the product
# libraries it links are instrumented, and the test code needs no second
# compile for that.
set(E2VINS_TEST_OBJECTS_FROM "" CACHE PATH "Link gtest executables from this build's test objects")
# e2vins_test_objects(<target> <out-var> absolute sources...): the object files
# <target>'s sources have in E2VINS_TEST_OBJECTS_FROM (CMake's layout:
# <binary dir>/CMakeFiles/<target>.dir/<source path>.o, "../" as "__/").
function(e2vins_test_objects target out)
  file(RELATIVE_PATH binary_rel ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR})
  set(objects "")
  foreach(src ${ARGN})
    file(RELATIVE_PATH src_rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
    string(REPLACE "../" "__/" src_rel ${src_rel})
    set(obj ${E2VINS_TEST_OBJECTS_FROM}/${binary_rel}/CMakeFiles/${target}.dir/${src_rel}.o)
    if(NOT EXISTS ${obj})
      message(FATAL_ERROR "E2VINS_TEST_OBJECTS_FROM: ${obj} is missing (build ${E2VINS_TEST_OBJECTS_FROM} first)")
    endif()
    list(APPEND objects ${obj})
  endforeach()
  set(${out} ${objects} PARENT_SCOPE)
endfunction()

# Test labels (ctest -L): unit (fast, no ROS master, `make test-unit`),
# integration (whole pipeline or tools end to end), ros (needs a master or
# the devel space), slow (over ~20 s).
# e2vins_add_gtest(<name> SOURCES a.cpp ... LIBS lib ... [LABELS l ...])
# One gtest executable registered with ctest (label unit unless LABELS
# says otherwise); fixtures dir passed as env.
function(e2vins_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  # A test whose sources are missing is registered as a failing test, so the
  # tree still configures and the gap shows up in the counts.
  set(missing "")
  set(sources "")
  foreach(src ${ARG_SOURCES})
    if(NOT IS_ABSOLUTE ${src})
      set(src ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    endif()
    list(APPEND sources ${src})
    if(NOT EXISTS ${src})
      list(APPEND missing ${src})
    endif()
  endforeach()
  if(missing OR NOT ARG_SOURCES)
    add_test(NAME ${name} COMMAND /bin/sh -c "echo '${name}: missing sources: ${missing}'; exit 1")
    return()
  endif()
  if(E2VINS_TEST_OBJECTS_FROM)
    e2vins_test_objects(${name} objects ${sources})
    add_executable(${name} ${objects})
  else()
    add_executable(${name} ${ARG_SOURCES})
  endif()
  target_link_libraries(${name} ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/support)
  target_compile_definitions(${name} PRIVATE
    E2VINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" E2VINS_FIXTURES_DIR="${E2VINS_FIXTURES_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

set(E2VINS_PRIVATE_MASTER ${CMAKE_CURRENT_SOURCE_DIR}/ros/private_master.py)
# e2vins_add_rostest(<name> <file.test>): rostest against a private master.
function(e2vins_add_rostest name test_file)
  add_test(NAME ${name}
           COMMAND /usr/bin/python3 ${E2VINS_PRIVATE_MASTER} --
                   /bin/bash -c "source ${CATKIN_DEVEL_PREFIX}/setup.bash && rostest --reuse-master ${test_file}")
  set_tests_properties(${name} PROPERTIES LABELS "ros;integration;slow")
endfunction()

# Every test/<module>/ with a CMakeLists.txt registers its own tests.
file(GLOB E2VINS_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${E2VINS_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
