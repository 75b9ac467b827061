# The estimator core: header-only, heap-free, exception-free, I/O-free.
add_library(vse_estimator INTERFACE)
add_library(vse::estimator ALIAS vse_estimator)
target_include_directories(vse_estimator INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vse_estimator INTERFACE vse_model)

# Instantiates every technique in float and double with -fno-exceptions -fno-rtti, so the core
# is checked to build the way an ECU builds it.
add_library(vse_estimator_instances STATIC src/instances.cpp)
target_link_libraries(vse_estimator_instances PUBLIC vse_estimator PRIVATE vse_warnings)
target_compile_options(vse_estimator_instances PRIVATE -fno-exceptions -fno-rtti)
