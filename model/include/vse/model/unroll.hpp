// VSE_UNROLL: full unrolling of a small fixed-size loop. The compilers' -O2 heuristics leave
// nested ones rolled; unrolled, the index arithmetic and tests on constexpr structure (which
// entries of a Jacobian can be non-zero) fold away. At -Os (__OPTIMIZE_SIZE__) the loops stay
// rolled: the same operations in the same order, so the same bits, in less flash.
#pragma once

#if defined(__OPTIMIZE_SIZE__)
#define VSE_UNROLL
#elif defined(__clang__)
#define VSE_UNROLL _Pragma("unroll")
#elif defined(__GNUC__)
#define VSE_UNROLL _Pragma("GCC unroll 16")
#else
#define VSE_UNROLL
#endif
