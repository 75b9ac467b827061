# Bare metal, Cortex-M4F, single-precision FPU (fpv4-sp-d16): the float build, run on QEMU's mps2-an386. Preset: cortex-m4f.
set(VSE_CPU_FLAGS "-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb")
set(VSE_QEMU_MACHINE mps2-an386)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
