# Cortex-A7/A9 class Linux ECU (32-bit, hard float).
# Debian's g++-arm-linux-gnueabihf builds; qemu-user runs what it builds, so ctest runs the
# cross-built tests through CMAKE_CROSSCOMPILING_EMULATOR unchanged. Preset: arm-linux-gnueabihf.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-linux-gnueabihf-gcc)
set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
set(CMAKE_FIND_ROOT_PATH /usr/arm-linux-gnueabihf)
# Programs (python3 for the DBC generator) from the host; libraries only from the target's
# sysroot; headers and CMake packages from both (Eigen is header-only and architecture-free).
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm -L /usr/arm-linux-gnueabihf)
