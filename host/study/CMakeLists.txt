# The kitchen study's tools: questionnaire analysis (`coverbal analyze`). The scenario and the
# condition transforms live below perform, in host/conditions.
find_package(Boost 1.74 REQUIRED CONFIG)  # header-only Boost.Math distributions
add_library(coverbal_study csv.cpp questionnaire.cpp t_test.cpp analysis.cpp report.cpp assignment.cpp)
add_library(coverbal::study ALIAS coverbal_study)
target_include_directories(coverbal_study PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_study PRIVATE Boost::headers coverbal_conditions coverbal_flags)

# The Wizard-of-Oz session: the console, its session log and the performers it drives.
find_package(Threads REQUIRED)
add_library(coverbal_study_session session_log.cpp study_form.cpp study_dir.cpp performer.cpp performed_utterance.cpp
            sim_performer.cpp dds_performer.cpp
            wizard_console.cpp)
target_include_directories(coverbal_study_session PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_study_session
  PUBLIC coverbal_conditions coverbal_util coverbal_perform coverbal_study
  PRIVATE coverbal_scheduler coverbal_murml coverbal_speech coverbal_config
          Threads::Threads
          coverbal_flags)

add_library(coverbal_study_cli OBJECT analyze_command.cpp study_command.cpp)
target_include_directories(coverbal_study_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_study_cli PRIVATE coverbal_study coverbal_study_session coverbal_conditions
                      coverbal_calibrate coverbal_murml coverbal_config coverbal_flags)
target_link_libraries(coverbal PRIVATE coverbal_study_cli coverbal_study_session coverbal_study)
