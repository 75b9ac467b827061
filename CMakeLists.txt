cmake_minimum_required(VERSION 3.22)
project(vse VERSION 0.1.0 DESCRIPTION "Vehicle state estimator: robust adaptive EKF/UKF" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VSE_BUILD_TESTS "Build the test suite" ON)
option(VSE_BUILD_TOOLS "Build the command-line tools" ON)
# Bare metal (toolchain/arm-none-eabi-*): the estimator, the loop and the board demonstration
# only; the tools, the unit tests, SocketCAN and the start-up file readers need an OS.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(VSE_BARE_METAL ON)
  set(VSE_BUILD_TESTS OFF)
  set(VSE_BUILD_TOOLS OFF)
else()
  set(VSE_BARE_METAL OFF)
endif()
set(VSE_SANITIZERS "" CACHE STRING "Comma-separated -fsanitize= list for the whole build (e.g. address,undefined)")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Warnings as errors for all project code (Eigen comes in as a system include).
option(VSE_WERROR "Treat warnings as errors" ON)
add_library(vse_warnings INTERFACE)
target_compile_options(vse_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Wdouble-promotion -Wcast-align -Wimplicit-fallthrough $<$<BOOL:${VSE_WERROR}>:-Werror>)

# No fused multiply-add contraction: the host, the Linux ECUs and the microcontrollers then
# compute the same expressions the same way, and a software-in-the-loop run on the host predicts
# the ECU's output (docs/targets.md: with contraction the float MLP-RAEKF's sideslip RMSE once
# moved 16 % between x86-64 and ARM). It cost the Cortex-M4F 7 % more instructions.
add_compile_options(-ffp-contract=off)
# No SIMD in Eigen either: its packet code sums in another order than the scalar code the
# microcontrollers run (and SSE's order is not NEON's), so with it the host's float estimates
# differed from the boards' in last bits. Without it, and with the model's sin, cos and atan2
# from basic operations (vse/model/portable_math.hpp), every platform computes the same bits:
# the host's float frames are the Cortex-M4F's. It costs the x86-64 steps 2-12 % more
# instructions (docs/benchmarks.md); the microcontrollers have no SIMD to lose.
add_compile_definitions(EIGEN_DONT_VECTORIZE)

if(VSE_SANITIZERS)
  add_compile_options(-fsanitize=${VSE_SANITIZERS} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${VSE_SANITIZERS})
endif()

add_subdirectory(model)
add_subdirectory(hal)
add_subdirectory(firmware)
if(VSE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
# Cross builds run the target's programs under the emulator (qemu-user, qemu-system-arm): add_test
# does it for a command that names a target, gtest_discover_tests for the test lists, and the
# cmake -P test scripts get it as EMULATOR.
string(REPLACE ";" " " VSE_EMULATOR "${CMAKE_CROSSCOMPILING_EMULATOR}")
enable_testing()
if(VSE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
add_subdirectory(firmware/app/boards/mps2)
