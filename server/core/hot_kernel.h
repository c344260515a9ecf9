// MPM_HOT_KERNEL: the engine's inner loops are also built for x86-64-v3 (AVX2, FMA) and
// x86-64-v4 (AVX-512: wider rows, 32 vector registers) and chosen at load time, so one portable
// binary (no -march=native) runs the fast path where the CPU has it.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(MPM_NO_CLONES)
#define MPM_HOT_KERNEL \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"), flatten))
#else
#define MPM_HOT_KERNEL
#endif
