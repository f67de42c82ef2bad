# `coverbal perform`: MURML → speech → plan → the simulated robot (or a coverbal-target over
# DDS) → measurements, plots (SVG) and the summary.
add_library(coverbal_perform STATIC
  svg_writer.cpp trace_series.cpp stroke_onset.cpp stroke_fidelity.cpp planned_frame_source.cpp
  sim_controller_factory.cpp perform_engine.cpp perform_plots.cpp perform_report.cpp
  target_performer.cpp bml_feedback.cpp)
target_include_directories(coverbal_perform PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_perform
  PUBLIC coverbal_scheduler coverbal_conditions coverbal_speech coverbal_sim_harness
         coverbal_sim_controllers coverbal_sim_config coverbal_host_dds coverbal_config coverbal_model
  PRIVATE coverbal_murml coverbal_util coverbal_flags)

add_library(coverbal_perform_cli OBJECT perform_command.cpp)
target_include_directories(coverbal_perform_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_perform_cli PRIVATE coverbal_perform coverbal_calibrate coverbal_flags)
target_link_libraries(coverbal PRIVATE coverbal_perform_cli coverbal_perform)
