# The experimental conditions as a transform of the utterance, below `coverbal perform` and the
# study tools: the scenario (places, utterances, gestures and their incongruent variants), the
# condition plans applied to the MURML text, and the places as placeholder bindings.
add_library(coverbal_conditions scenario.cpp conditions.cpp place_bindings.cpp)
add_library(coverbal::conditions ALIAS coverbal_conditions)
target_include_directories(coverbal_conditions PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_conditions PUBLIC Eigen3::Eigen coverbal_murml
                      PRIVATE LibXml2::LibXml2 coverbal_util coverbal_flags)
