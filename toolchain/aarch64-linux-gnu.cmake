# Cortex-A53/A72 class Linux ECU (64-bit).
# Debian's g++-aarch64-linux-gnu builds; qemu-user runs what it builds, so ctest runs the
# cross-built tests through CMAKE_CROSSCOMPILING_EMULATOR unchanged. Preset: aarch64-linux-gnu.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
# Programs (python3 for the DBC generator) from the host; libraries only from the target's
# sysroot; headers and CMake packages from both (Eigen is header-only and architecture-free).
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/aarch64-linux-gnu)
