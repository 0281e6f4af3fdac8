# The scoring of e2vins_dynamicity_auc (tools/dynamicity_eval).
if(TARGET e2vins_event_frontend)
  e2vins_add_gtest(test_mask_auc SOURCES test_mask_auc.cpp ${PROJECT_SOURCE_DIR}/tools/dynamicity_eval/mask_auc.cpp
                   LIBS e2vins_event_frontend)
  if(TARGET test_mask_auc)
    target_include_directories(test_mask_auc PRIVATE ${PROJECT_SOURCE_DIR}/tools/dynamicity_eval)
  endif()
endif()
