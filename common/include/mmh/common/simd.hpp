#pragma once

// The hot loops are written so that the compiler vectorises them, and compiled for several
// instruction sets at once: the loader picks the widest the CPU has (GCC function
// multi-versioning), as stock OpenCV picks its kernels at run time. Configure with
// -DMMH_SIMD_DISPATCH=OFF for the baseline x86-64 code alone (to measure what dispatch gains).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(MMH_NO_CLONES)
#define MMH_X86_DISPATCH 1
#define MMH_SIMD_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define MMH_X86_DISPATCH 0
#define MMH_SIMD_CLONES
#endif
