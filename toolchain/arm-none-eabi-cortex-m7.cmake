# Bare metal, Cortex-M7 with the double-precision FPU (fpv5-d16): double and float builds, run on QEMU's mps2-an500. Preset: cortex-m7.
set(VSE_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
set(VSE_QEMU_MACHINE mps2-an500)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
