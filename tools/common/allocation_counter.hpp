// Counts heap allocations of the whole program, for the zero-allocation test and vse-bench.
// allocation_counter.cpp replaces the global operator new/delete and, outside AddressSanitizer
// builds, glibc's malloc, calloc and realloc (Eigen calls malloc directly). Link that file into
// a program's own sources, once; never into a library.
#pragma once

namespace vse::tools {

long allocationCount();

// Whether direct malloc/calloc/realloc calls are counted (not under ASan, which owns malloc).
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kCountsMalloc = false;
#else
inline constexpr bool kCountsMalloc = true;
#endif

}  // namespace vse::tools
