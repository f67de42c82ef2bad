# MURML: parser (libxml2), form vocabulary, JSON dump, and the robot's task-space reading.
add_library(coverbal_murml values.cpp document.cpp parser.cpp lexicon.cpp json_dump.cpp task_space.cpp)
add_library(coverbal::murml ALIAS coverbal_murml)
target_include_directories(coverbal_murml PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_murml
  PUBLIC Eigen3::Eigen coverbal_model coverbal_frames
  PRIVATE coverbal_util LibXml2::LibXml2 coverbal_flags)

# `coverbal check`.
add_library(coverbal_murml_cli OBJECT check_command.cpp)
target_include_directories(coverbal_murml_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_murml_cli PRIVATE coverbal_murml coverbal_flags)
target_link_libraries(coverbal PRIVATE coverbal_murml_cli coverbal_murml)
