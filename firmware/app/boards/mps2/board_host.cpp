// The demonstration's board on the host: standard output, no timer, no stack painting.
#include <cstdio>
#include <cstdlib>

#include "board.hpp"

namespace vse::board {

void init() {}
void write(const char* text) {
  std::fputs(text, stdout);
}
void exit(int code) {
  std::fflush(stdout);
  std::exit(code);
}
std::uint32_t ticks() {
  return 0;
}
bool hasTimer() {
  return false;
}
std::uint32_t stackUsed() {
  return 0;
}
std::uint32_t heapCalls() {
  return 0;
}
const char* name() {
  return "host";
}

}  // namespace vse::board
