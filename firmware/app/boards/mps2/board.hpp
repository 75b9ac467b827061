// What the demonstration needs from a board: text out, an exit code, a free-running timer, and
// the memory figures. board_mps2.cpp implements it for QEMU's MPS2 boards (semihosting, SysTick,
// a painted stack, trapping heap); board_host.cpp for the host build that the target's figures
// are compared with.
#pragma once

#include <cstdint>

namespace vse::board {

void init();
void write(const char* text);
[[noreturn]] void exit(int code);
// Timer ticks, counting up, modulo 2^32 (0 on the host: no timing there).
std::uint32_t ticks();
bool hasTimer();
// Bytes of stack used so far (the high-water mark of the painted stack; 0 on the host).
std::uint32_t stackUsed();
// Calls into malloc/new so far. On the target the first one ends the run with a failure.
std::uint32_t heapCalls();
const char* name();

}  // namespace vse::board
