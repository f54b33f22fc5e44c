#pragma once
// MALHA_SIMD_CLONES: a loop-heavy function compiled for AVX2 beside the baseline and picked by
// the CPU at load time (GCC's function multi-versioning; other compilers, the sanitizer build's
// clang among them, build the baseline only): four lanes instead of two where the machine has
// them, one binary for every x86-64 machine. The "avx2" target enables no FMA, and the files
// that use it are built with -ffp-contract=off (CMakeLists.txt), so that both versions round
// alike and results do not depend on the machine.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define MALHA_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define MALHA_SIMD_CLONES
#endif
