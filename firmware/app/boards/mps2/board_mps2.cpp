// Board support for QEMU's MPS2 machines (mps2-an500: Cortex-M7, mps2-an386: Cortex-M4): the
// vector table and reset handler, semihosting for text and the exit code, SysTick as the timer,
// a painted stack for its high-water mark, and a heap that does not exist: any call to malloc,
// new or sbrk ends the run with a failure, so a run that completes used no heap.
#include <cstddef>
#include <cstdint>
#include <new>

#include "board.hpp"

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _stack_bottom, _stack_top;
void __libc_init_array();
[[noreturn]] void Reset_Handler();
[[noreturn]] void Fault_Handler();
void _init() {}
void _fini() {}
}

namespace {

constexpr std::uint32_t kStackPaint = 0xA5A5A5A5u;
std::uint32_t g_heap_calls = 0;

volatile std::uint32_t& reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

int semihost(int op, const void* arg) {
  register int r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

[[noreturn]] void heapUsed(const char* what) {
  ++g_heap_calls;
  vse::board::write("FAIL heap use: ");
  vse::board::write(what);
  vse::board::write(" called\n");
  vse::board::exit(3);
}

}  // namespace

namespace vse::board {

void init() {
  // SysTick on the processor clock, free running over its 24 bits.
  reg(0xE000E014) = 0x00FFFFFFu;  // SYST_RVR
  reg(0xE000E018) = 0u;           // SYST_CVR
  reg(0xE000E010) = 0x5u;         // SYST_CSR: ENABLE | CLKSOURCE
}
void write(const char* text) {
  semihost(0x04, text);
}  // SYS_WRITE0
void exit(int code) {
  const std::uint32_t args[2] = {0x20026u, static_cast<std::uint32_t>(code)};  // ApplicationExit
  semihost(0x20, args);                                                        // SYS_EXIT_EXTENDED
  for (;;) {
  }
}
// SysTick counts down; this counts up, modulo 2^24.
std::uint32_t ticks() {
  return (0x00FFFFFFu - reg(0xE000E018)) & 0x00FFFFFFu;
}
bool hasTimer() {
  return true;
}
std::uint32_t stackUsed() {
  const std::uint32_t* p = &_stack_bottom;
  while (p < &_stack_top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_stack_top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}
std::uint32_t heapCalls() {
  return g_heap_calls;
}
const char* name() {
#if defined(__ARM_ARCH_7EM__) && defined(__ARM_FP) && (__ARM_FP & 8)
  return "Cortex-M7 (fpv5-d16), QEMU mps2-an500";
#else
  return "Cortex-M4F (fpv4-sp-d16), QEMU mps2-an386";
#endif
}

}  // namespace vse::board

// No heap on this target.
extern "C" {
void* malloc(std::size_t) {
  heapUsed("malloc");
}
void* calloc(std::size_t, std::size_t) {
  heapUsed("calloc");
}
void* realloc(void*, std::size_t) {
  heapUsed("realloc");
}
void free(void*) {
  heapUsed("free");
}
void* _malloc_r(void*, std::size_t) {
  heapUsed("_malloc_r");
}
void* _calloc_r(void*, std::size_t, std::size_t) {
  heapUsed("_calloc_r");
}
void* _realloc_r(void*, void*, std::size_t) {
  heapUsed("_realloc_r");
}
void _free_r(void*, void*) {
  heapUsed("_free_r");
}
void* _sbrk(std::ptrdiff_t) {
  heapUsed("_sbrk");
}
}
void* operator new(std::size_t) {
  heapUsed("operator new");
}
void* operator new[](std::size_t) {
  heapUsed("operator new[]");
}
void operator delete(void*) noexcept {
  heapUsed("operator delete");
}
void operator delete[](void*) noexcept {
  heapUsed("operator delete[]");
}
void operator delete(void*, std::size_t) noexcept {
  heapUsed("operator delete");
}
void operator delete[](void*, std::size_t) noexcept {
  heapUsed("operator delete[]");
}

extern "C" void Reset_Handler() {
  // Paint the stack below the reset handler's own frame, then the C runtime's start.
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = &_stack_bottom; p < sp - 16; ++p) *p = kStackPaint;
  const std::uint32_t* src = &_sidata;
  for (std::uint32_t* p = &_sdata; p < &_edata; ++p) *p = *src++;
  for (std::uint32_t* p = &_sbss; p < &_ebss; ++p) *p = 0;
  reg(0xE000ED88) |= 0xFu << 20;  // CPACR: full access to CP10 and CP11 (the FPU)
  asm volatile("dsb\n isb" ::: "memory");
  __libc_init_array();
  // C++ does not let a program call main(); the branch is the C runtime's job, done here.
  int rc;
  asm volatile("bl main\n mov %0, r0" : "=r"(rc) : : "r0", "r1", "r2", "r3", "r12", "lr", "memory");
  vse::board::exit(rc);
}

extern "C" void Fault_Handler() {
  vse::board::write("FAIL fault exception\n");
  vse::board::exit(4);
}

using Handler = void (*)();
extern "C" __attribute__((section(".vectors"), used)) const Handler g_vectors[16] = {
    reinterpret_cast<Handler>(&_stack_top),
    Reset_Handler,
    Fault_Handler,  // NMI
    Fault_Handler,  // HardFault
    Fault_Handler,  // MemManage
    Fault_Handler,  // BusFault
    Fault_Handler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Fault_Handler,  // SVCall
    Fault_Handler,  // DebugMonitor
    nullptr,
    Fault_Handler,  // PendSV
    Fault_Handler,  // SysTick (not enabled)
};
