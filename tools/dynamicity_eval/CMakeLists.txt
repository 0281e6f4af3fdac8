# Dynamicity-map evaluation against the simulator's ground truth:
# runs the event front end on a sequence folder with the TRUE motion and
# prints the ROC AUC of D against the motion masks. Not a ctest test.
# bench: e2vins_dynamicity_auc
add_executable(e2vins_dynamicity_auc
  e2vins_dynamicity_auc.cpp sequence_truth.cpp mask_auc.cpp)
target_include_directories(e2vins_dynamicity_auc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(e2vins_dynamicity_auc SYSTEM PRIVATE ${E2VINS_ROS_INCLUDE_DIRS})
target_link_libraries(e2vins_dynamicity_auc e2vins_event_frontend e2vins_feature_tracker ${E2VINS_ROS_LIBRARIES})
set_target_properties(e2vins_dynamicity_auc PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})
