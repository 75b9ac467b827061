// Counts heap allocations of the whole program, for the zero-allocation test and vse-bench.
// allocation_counter.cpp replaces the global operator new/delete and, outside AddressSanitizer
// builds, glibc's malloc, calloc and realloc (Eigen calls malloc directly). Link that file into
// a program's own sources, once; never into a library.
#pragma once

namespace vse::tools {

long allocationCount();

// Whether direct malloc/calloc/realloc calls are counted (not under ASan, which owns malloc).
// g++ says ASan with __SANITIZE_ADDRESS__; clang 14 only through __has_feature.
#if defined(__SANITIZE_ADDRESS__)
#define VSE_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VSE_ADDRESS_SANITIZER 1
#endif
#endif
#if defined(VSE_ADDRESS_SANITIZER)
inline constexpr bool kCountsMalloc = false;
#else
inline constexpr bool kCountsMalloc = true;
#endif

}  // namespace vse::tools
