// What the generated robot models (generated/<robot>/<robot>.cpp) need beyond
// Eigen: hitflux::sin_cos for the joint angles' trigonometry, the LaneVector
// type of their lane versions and the function multiversioning attributes they
// are defined with.
#pragma once

#include "hitflux/sin_cos.hpp"

// LaneVector: three doubles computed side by side (lane l = column l of a
// joint-rate matrix), padded to four so that one AVX (ymm) register holds it.
// Operators act lane by lane (a double operand is used in every lane), [l]
// reads lane l, LaneVector{a, b, c, c} builds one (the fourth lane is never
// read), and HITFLUX_LANE_ROTATE(v, s) (s = 1, 2) has lane l = v[(l + s) % 3].
// The arithmetic is that of the scalar code lane by lane, so the results do
// not depend on how the compiler maps it to instructions.
#if defined(__clang__) || (defined(__GNUC__) && __GNUC__ >= 12)  // vector extension
namespace hitflux {
typedef double LaneVector __attribute__((vector_size(32)));
}  // namespace hitflux
#define HITFLUX_LANE_ROTATE(v, s) \
  __builtin_shufflevector((v), (v), (s) % 3, ((s) + 1) % 3, ((s) + 2) % 3, 3)
#else  // no lane versions are built (HITFLUX_LANE_VERSIONS is 0 below)
namespace hitflux {
struct LaneVector;
}  // namespace hitflux
#endif

// Function multiversioning. With HITFLUX_TARGET_CLONES defined (the CMake
// option of that name, where the toolchain targets x86-64 with ifunc support),
// each generated function is compiled for AVX2 and for the baseline ISA and the
// loader picks one per process from the CPU (GCC/Clang function
// multiversioning): HITFLUX_GENERATED_FUNCTION clones the scalar functions,
// and functions with a LaneVector version get it for AVX2
// (HITFLUX_LANE_VERSION, with HITFLUX_LANE_VERSIONS 1), where one ymm register
// holds a LaneVector, and keep the scalar code for the baseline ISA
// (HITFLUX_BASELINE_VERSION), whose 16-byte registers would hold half of one.
// "avx2" does not enable FMA, so every version does the same IEEE operations
// and the results are bitwise the same whichever the loader picks. Elsewhere
// (e.g. ARM cross-compiles) there is one plain scalar version of each, and so
// with clang: clang 14 (Debian 12's) names the dispatcher of an out-of-line
// member "<name>.ifunc", so calls from other translation units do not link.
#if defined(HITFLUX_TARGET_CLONES) && defined(__x86_64__) && !defined(__clang__) && \
    defined(__GNUC__) && __GNUC__ >= 12
#define HITFLUX_GENERATED_FUNCTION __attribute__((target_clones("avx2", "default")))
#define HITFLUX_LANE_VERSIONS 1
#define HITFLUX_BASELINE_VERSION __attribute__((target("default")))
#define HITFLUX_LANE_VERSION __attribute__((target("avx2")))
#else
#define HITFLUX_GENERATED_FUNCTION
#define HITFLUX_LANE_VERSIONS 0
#define HITFLUX_BASELINE_VERSION
#endif
