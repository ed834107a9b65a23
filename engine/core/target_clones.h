#pragma once
/// @file
/// AFFMAP_TARGET_CLONES before a function compiles it for AVX2 and for any
/// x86-64, the loader choosing one for the machine (GCC's target_clones).
/// Under ThreadSanitizer it does nothing: the loader runs the choosing code
/// before TSan's runtime is up, and the instrumented code would crash at
/// start (scripts/tsan).

#if defined(__SANITIZE_THREAD__)
#define AFFMAP_TARGET_CLONES
#else
#define AFFMAP_TARGET_CLONES __attribute__((target_clones("avx2", "default")))
#endif
