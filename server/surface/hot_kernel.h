// MPM_SURFACE_KERNEL marks the few hot per-block loops of the mesher: they are also compiled
// for x86-64-v3 (AVX2, FMA, POPCNT) and picked at load time, as core/transfer.cc does, so one
// portable binary runs the fast path where the CPU has it.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(MPM_NO_CLONES)
#define MPM_SURFACE_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define MPM_SURFACE_KERNEL
#endif
