// Portable SIMD vectors of cells for the bulk kernel (GCC/Clang vector extensions: AVX-512 registers where
// the build enables them, pairs of AVX or SSE2 registers otherwise) and the few operations the collision
// operators need on them (collision.hpp is written once for a generic number type).
#pragma once

#include <cmath>
#include <cstring>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif
#include <type_traits>

namespace runout::lbm::simd {

/// Cells per vector: 8 doubles fill one 64-byte cache line (and one AVX-512 register).
inline constexpr int kLanes = 8;
typedef double VecD __attribute__((vector_size(8 * kLanes)));
typedef float VecF __attribute__((vector_size(4 * kLanes)));
typedef long long VecMask __attribute__((vector_size(8 * kLanes)));
/// Two vectors of cells as one (16 lanes): GCC and Clang split every operation into its two halves, one after
/// the other, so two independent cells' dependency chains interleave (Solver::bulk_kernel's pair loop).
typedef double VecD2 __attribute__((vector_size(16 * kLanes)));

/// True for GCC/Clang vector-extension types (neither arithmetic nor class types, but subscriptable).
template <class V>
inline constexpr bool kIsVector = !std::is_arithmetic_v<V> && !std::is_class_v<V>;

/// The value x in every lane of V (V(x) for scalar and class types).
template <class V>
[[gnu::always_inline]] inline V splat(double x) {
  if constexpr (kIsVector<V>) {
    return V{} + x;
  } else {
    return V(x);
  }
}

/// Square root for double/float, lane-wise for vectors (vectorises to vsqrtpd with -fno-math-errno), and
/// for any other number type through lbm_sqrt() found by argument-dependent lookup (the flop counter).
template <class V>
[[gnu::always_inline]] inline V sqrt(V x) {
  if constexpr (std::is_arithmetic_v<V>) {
    return std::sqrt(x);
  } else if constexpr (kIsVector<V>) {
#if defined(__AVX512F__)
    if constexpr (std::is_same_v<V, VecD>)
      return reinterpret_cast<V>(_mm512_maskz_sqrt_pd(0xFF, reinterpret_cast<__m512d>(x)));
    if constexpr (std::is_same_v<V, VecD2>) {
      VecD half[2];
      std::memcpy(half, &x, sizeof x);
      half[0] = sqrt(half[0]);
      half[1] = sqrt(half[1]);
      std::memcpy(&x, half, sizeof x);
      return x;
    }
#endif
    V r = x;
    for (int l = 0; l < static_cast<int>(sizeof(V) / sizeof(x[0])); ++l) r[l] = std::sqrt(x[l]);
    return r;
  } else {
    return lbm_sqrt(x);
  }
}

}  // namespace runout::lbm::simd
