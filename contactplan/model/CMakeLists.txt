add_library(contactplan_model task.cc mjcf_compat.cc model.cc scene_export.cc)
target_link_libraries(contactplan_model PUBLIC Eigen3::Eigen contactplan_mujoco yaml-cpp contactplan_io
                                               nlohmann_json::nlohmann_json)

if(CONTACTPLAN_BUILD_TESTS)
  contactplan_add_test(model_task_test SOURCES test/task_test.cc LIBS contactplan_model)
  contactplan_add_test(model_scenes_test SOURCES test/scenes_test.cc LIBS contactplan_model)
  target_compile_definitions(model_scenes_test
                             PRIVATE CONTACTPLAN_SOURCE_DIR_DEFAULT="${contactplan_SOURCE_DIR}")
  contactplan_add_test(model_scene_export_test SOURCES test/scene_export_test.cc
                       LIBS contactplan_model)
  target_compile_definitions(model_scene_export_test
                             PRIVATE CONTACTPLAN_SOURCE_DIR_DEFAULT="${contactplan_SOURCE_DIR}")
  contactplan_add_test(model_mjcf_compat_test SOURCES test/mjcf_compat_test.cc LIBS contactplan_model)
  # The Menagerie models are not in the repository: the test runs where CONTACTPLAN_MENAGERIE names
  # their directory at configure time (CI sets it to ../shared/models).
  if(DEFINED ENV{CONTACTPLAN_MENAGERIE})
    file(REAL_PATH "$ENV{CONTACTPLAN_MENAGERIE}" CONTACTPLAN_MENAGERIE_DIR BASE_DIRECTORY
         "${contactplan_SOURCE_DIR}")
    contactplan_add_test(model_menagerie_test SOURCES test/menagerie_test.cc LIBS contactplan_model)
    target_compile_definitions(model_menagerie_test
                               PRIVATE CONTACTPLAN_MENAGERIE_DIR="${CONTACTPLAN_MENAGERIE_DIR}")
    message(STATUS "Menagerie load test: models from ${CONTACTPLAN_MENAGERIE_DIR}")
  else()
    message(STATUS "Menagerie load test not registered: set CONTACTPLAN_MENAGERIE to the "
                   "directory of the MuJoCo Menagerie models (e.g. ../shared/models) and reconfigure")
  endif()
endif()
