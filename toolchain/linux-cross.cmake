# Shared by the Linux ECU toolchain files: Debian's g++-${VSE_TRIPLE}, its sysroot
# /usr/${VSE_TRIPLE}, and qemu-user (${VSE_QEMU}) to run what it builds, so ctest runs the
# cross-built tests through CMAKE_CROSSCOMPILING_EMULATOR unchanged.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${VSE_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${VSE_TRIPLE}-g++)
set(CMAKE_FIND_ROOT_PATH /usr/${VSE_TRIPLE})
# Programs (python3 for the DBC generator) from the host; libraries only from the target's
# sysroot; headers and CMake packages from both (Eigen is header-only and architecture-free).
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(CMAKE_CROSSCOMPILING_EMULATOR ${VSE_QEMU} -L /usr/${VSE_TRIPLE})
