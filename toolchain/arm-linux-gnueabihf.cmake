# Cortex-A7/A9 class Linux ECU (32-bit, hard float). Preset: arm-linux-gnueabihf.
set(VSE_TRIPLE arm-linux-gnueabihf)
set(VSE_QEMU qemu-arm)
set(CMAKE_SYSTEM_PROCESSOR arm)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
