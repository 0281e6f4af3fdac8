# Precompiled headers (GCC): Eigen, OpenCV, Ceres and the standard library
# are parsed once per build instead of once per source file, which was most
# of the compile time of the small files (a test file spends ~5 s in them).
#
# Three donor targets each build one PCH; every other C++ target reuses the
# one that matches how it is compiled, since GCC takes a PCH only from a
# compile with the same macros: shared libraries (-fPIC), executables (the
# compiler's default PIE) and gtest executables (the same plus gtest).
# A PCH GCC refuses (-Winvalid-pch says so) is read as a plain header: the
# build stays correct, only slower.
option(E2VINS_PCH "Precompiled headers for the heavy third-party headers (GCC)" ON)

set(E2VINS_PCH_HEADERS
  <algorithm> <chrono> <cmath> <cstdint> <cstdio> <cstdlib> <cstring> <deque> <filesystem> <fstream>
  <functional> <limits> <map> <memory> <mutex> <random> <set> <sstream> <stdexcept> <string> <thread>
  <unordered_map> <vector>
  <Eigen/Core> <Eigen/Dense> <Eigen/Geometry>
  <opencv2/core.hpp> <opencv2/imgproc.hpp>
  <ceres/ceres.h>)

# Every target defined in dir and below it.
function(e2vins_targets_below dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    e2vins_targets_below(${sub} below)
    list(APPEND targets ${below})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

# One donor: an object library of an empty file whose only product is the PCH.
function(e2vins_pch_donor name pic)
  set(src ${CMAKE_BINARY_DIR}/e2vins_pch/${name}.cpp)
  file(CONFIGURE OUTPUT ${src} CONTENT "")  # rewritten only when it changes
  add_library(${name} OBJECT ${src})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ${pic})
  target_include_directories(${name} SYSTEM PRIVATE ${E2VINS_PCH_INCLUDE_DIRS})
  target_precompile_headers(${name} PRIVATE ${E2VINS_PCH_HEADERS} ${ARGN})
endfunction()

# Called once, after every target is defined.
function(e2vins_use_precompiled_headers)
  if(NOT E2VINS_PCH OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    return()
  endif()
  e2vins_targets_below(${PROJECT_SOURCE_DIR} targets)
  get_target_property(ceres_includes Ceres::ceres INTERFACE_INCLUDE_DIRECTORIES)
  set(E2VINS_PCH_INCLUDE_DIRS ${EIGEN3_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
  if(ceres_includes)
    list(APPEND E2VINS_PCH_INCLUDE_DIRS ${ceres_includes})
  endif()
  e2vins_pch_donor(e2vins_pch_shared ON)
  e2vins_pch_donor(e2vins_pch_executable OFF)
  e2vins_pch_donor(e2vins_pch_gtest OFF <gtest/gtest.h>)
  target_compile_definitions(e2vins_pch_gtest PRIVATE GTEST_HAS_PTHREAD=1)
  foreach(target ${targets})
    get_target_property(type ${target} TYPE)
    if(NOT type MATCHES "^(EXECUTABLE|SHARED_LIBRARY|MODULE_LIBRARY|STATIC_LIBRARY|OBJECT_LIBRARY)$")
      continue()
    endif()
    get_target_property(sources ${target} SOURCES)
    list(FILTER sources INCLUDE REGEX "\\.(cpp|cc|cxx)$")
    if(NOT sources)
      continue()
    endif()
    get_target_property(pic ${target} POSITION_INDEPENDENT_CODE)
    get_target_property(libs ${target} LINK_LIBRARIES)
    if(type MATCHES "^(SHARED|MODULE)_LIBRARY$" OR pic)
      set(donor e2vins_pch_shared)
    elseif("GTest::gtest" IN_LIST libs)
      set(donor e2vins_pch_gtest)
    else()
      set(donor e2vins_pch_executable)
    endif()
    # The headers must also be found when GCC refuses the PCH.
    target_include_directories(${target} SYSTEM PRIVATE ${E2VINS_PCH_INCLUDE_DIRS})
    target_precompile_headers(${target} REUSE_FROM ${donor})
  endforeach()
endfunction()

if(E2VINS_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Ceres' and gtest's headers look at these; one value everywhere keeps one
  # PCH valid for every file (they change nothing in files without them).
  add_compile_definitions(GLOG_CUSTOM_PREFIX_SUPPORT GFLAGS_IS_A_DLL=0)
  add_compile_options(-Winvalid-pch -Wno-error=invalid-pch)
endif()
