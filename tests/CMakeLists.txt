find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(make_example_log tools/make_example_log.cpp)
target_include_directories(make_example_log PRIVATE ${PROJECT_SOURCE_DIR}/tools/common)
target_link_libraries(make_example_log PRIVATE vse_model vse_warnings)
