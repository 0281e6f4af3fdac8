file(GLOB E2VINS_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(e2vins_common ${E2VINS_COMMON_SOURCES})
target_include_directories(e2vins_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Debian's OpenCV targets carry no include folder: one imported target with
# both, whose headers every user of e2vins_common sees as system headers.
add_library(e2vins_opencv INTERFACE IMPORTED)
set_target_properties(e2vins_opencv PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${OpenCV_INCLUDE_DIRS}"
                                               INTERFACE_LINK_LIBRARIES "${OpenCV_LIBS}")
target_link_libraries(e2vins_common PUBLIC Eigen3::Eigen e2vins_opencv)
