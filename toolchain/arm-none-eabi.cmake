# Shared by the bare-metal toolchain files (VSE_CPU_FLAGS, VSE_QEMU_MACHINE set before): Debian's
# gcc-arm-none-eabi with libstdc++-arm-none-eabi-newlib (newlib-nano); no exceptions, no RTTI,
# no heap (firmware/app/boards/mps2/board_mps2.cpp traps any allocation). QEMU's MPS2 machine runs
# what it builds, with -icount shift=0 so that its timers count executed instructions.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_FLAGS_INIT "${VSE_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${VSE_CPU_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections -fdata-sections")
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${VSE_CPU_FLAGS} --specs=nano.specs --specs=nosys.specs -nostartfiles -Wl,--gc-sections")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-system-arm -machine ${VSE_QEMU_MACHINE} -nographic
    -monitor none -serial none -semihosting-config enable=on,target=native -icount shift=0 -kernel)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
