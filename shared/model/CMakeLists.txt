add_library(coverbal_model robot_model.cpp kinematics.cpp capsule_distance.cpp capsule_fit.cpp)
add_library(coverbal::model ALIAS coverbal_model)
target_include_directories(coverbal_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverbal_model PUBLIC Eigen3::Eigen PRIVATE coverbal_flags PkgConfig::URDFDOM LibXml2::LibXml2)
