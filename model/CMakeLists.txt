# Header-only vehicle models: the estimator's single-track model, the Magic Formula truth model,
# tire formulas and the vehicle description.
add_library(vse_model INTERFACE)
add_library(vse::model ALIAS vse_model)
target_include_directories(vse_model INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vse_model INTERFACE Eigen3::Eigen)
