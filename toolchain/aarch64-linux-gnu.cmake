# Cortex-A53/A72 class Linux ECU (64-bit). Preset: aarch64-linux-gnu.
set(VSE_TRIPLE aarch64-linux-gnu)
set(VSE_QEMU qemu-aarch64)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
