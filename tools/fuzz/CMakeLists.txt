# libFuzzer targets. Only a clang build makes them, and only on
# request (EXCLUDE_FROM_ALL): tools/bench/fuzz.sh configures a clang tree and
# builds exactly these. The code under test is compiled into each target so
# that it carries the fuzzer's coverage instrumentation.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  return()
endif()

set(E2VINS_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

add_executable(fuzz_event_codec EXCLUDE_FROM_ALL
  fuzz_event_codec.cpp ${PROJECT_SOURCE_DIR}/event_frontend/src/event_codec.cpp)
target_include_directories(fuzz_event_codec PRIVATE
  ${PROJECT_SOURCE_DIR}/common/include ${PROJECT_SOURCE_DIR}/event_frontend/include)
target_link_libraries(fuzz_event_codec Eigen3::Eigen)

add_executable(fuzz_config EXCLUDE_FROM_ALL
  fuzz_config.cpp ${PROJECT_SOURCE_DIR}/common/src/config.cpp
  ${PROJECT_SOURCE_DIR}/common/src/yaml_reader.cpp ${PROJECT_SOURCE_DIR}/common/src/camera_model.cpp)
target_include_directories(fuzz_config PRIVATE ${PROJECT_SOURCE_DIR}/common/include)
target_include_directories(fuzz_config SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(fuzz_config Eigen3::Eigen ${OpenCV_LIBS})

foreach(target fuzz_event_codec fuzz_config)
  target_compile_options(${target} PRIVATE ${E2VINS_FUZZ_FLAGS})
  target_link_options(${target} PRIVATE ${E2VINS_FUZZ_FLAGS})
endforeach()
