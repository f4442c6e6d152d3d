// One SIMD abstraction for every target: four float32 lanes written with the GCC/Clang vector extension,
// which the compilers map to SSE on x86-64 (AVX registers when built with -mavx2), to WebAssembly SIMD128
// with -msimd128, to NEON on ARM, and to scalar code where there is none. Only the lane mask needs a
// target intrinsic (movemask / bitmask), with a portable fallback.
//
//     const f32x4 d = splat4(xi) - load4(xs + j);
//     unsigned hits = lane_mask(d * d < splat4(r2_max));   // bit k set where lane k passed
//     for (; hits; hits &= hits - 1) use(j + lowest_lane(hits));
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__wasm_simd128__)
#include <wasm_simd128.h>
#endif

namespace rivulet {

/// Four float32 lanes.
typedef float f32x4 __attribute__((vector_size(16)));
/// Four int32 lanes; comparisons of f32x4 give -1 (true) or 0 per lane.
typedef int32_t i32x4 __attribute__((vector_size(16)));
/// Four uint32 lanes (indices).
typedef uint32_t u32x4 __attribute__((vector_size(16)));

/// Loads four consecutive floats (no alignment needed).
inline f32x4 load4(const float* p) {
    f32x4 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

/// Stores four lanes at p (no alignment needed).
inline void store4(float* p, f32x4 v) { std::memcpy(p, &v, sizeof v); }

/// All four lanes set to s.
inline f32x4 splat4(float s) { return f32x4{s, s, s, s}; }
/// All four int32 lanes set to s.
inline i32x4 splat4i(int32_t s) { return i32x4{s, s, s, s}; }

/// Bit k of the result is set where lane k of the comparison result m is true.
inline unsigned lane_mask(i32x4 m) {
#if defined(__SSE2__)
    return static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(reinterpret_cast<__m128i>(m))));
#elif defined(__wasm_simd128__)
    return static_cast<unsigned>(wasm_i32x4_bitmask(reinterpret_cast<v128_t>(m)));
#else
    return (m[0] ? 1u : 0u) | (m[1] ? 2u : 0u) | (m[2] ? 4u : 0u) | (m[3] ? 8u : 0u);
#endif
}

/// Lane k of a where lane k of the comparison result m is true, else lane k of b.
inline f32x4 select4(i32x4 m, f32x4 a, f32x4 b) {
    const i32x4 r = (m & reinterpret_cast<i32x4>(a)) | (~m & reinterpret_cast<i32x4>(b));
    return reinterpret_cast<f32x4>(r);
}

/// Sum of the four lanes.
inline float sum4(f32x4 v) { return (v[0] + v[1]) + (v[2] + v[3]); }

/// The sums of the lanes of a, b, c and d in lanes 0 to 3: lane 0 is sum4(a), and so on, each added in
/// sum4's order ((v0 + v1) + (v2 + v3)), so the same values to the bit. A transpose of the pairwise sums:
/// 4 shuffles and 3 adds for the four sums instead of 3 shuffles and 3 adds for each.
inline f32x4 sum4x4(f32x4 a, f32x4 b, f32x4 c, f32x4 d) {
    // (a0 + a1, a2 + a3, b0 + b1, b2 + b3) and the same for c, d
    const f32x4 ab = __builtin_shufflevector(a, b, 0, 2, 4, 6) + __builtin_shufflevector(a, b, 1, 3, 5, 7);
    const f32x4 cd = __builtin_shufflevector(c, d, 0, 2, 4, 6) + __builtin_shufflevector(c, d, 1, 3, 5, 7);
    return __builtin_shufflevector(ab, cd, 0, 2, 4, 6) + __builtin_shufflevector(ab, cd, 1, 3, 5, 7);
}

/// sum4 of each of v[0], ..., v[D - 1] (D <= 4) in lanes 0 to D - 1 (the others 0), to the bit.
template <int D>
inline f32x4 sum4_each(const f32x4 (&v)[D]) {
    static_assert(D >= 1 && D <= 4, "at most four sums");
    const f32x4 zero = f32x4{0.0f, 0.0f, 0.0f, 0.0f};
    return sum4x4(v[0], D > 1 ? v[1 % D] : zero, D > 2 ? v[2 % D] : zero, D > 3 ? v[3 % D] : zero);
}

/// The four floats s[j[0]], ..., s[j[3]].
inline f32x4 gather4(const float* s, const uint32_t* j) { return f32x4{s[j[0]], s[j[1]], s[j[2]], s[j[3]]}; }

/// Component d of the four vectors xs[j[0]], ..., xs[j[3]] in out[d], for d < D (any V with operator[]).
template <int D, class V>
inline void gather4(const V* xs, const uint32_t* j, f32x4 (&out)[D]) {
    for (int d = 0; d < D; ++d) out[d] = f32x4{xs[j[0]][d], xs[j[1]][d], xs[j[2]][d], xs[j[3]][d]};
}

/// A vector of up to four floats padded to 16 bytes (Padded<Vec<3>>), for arrays that are gathered four
/// entries at a time: gather4 then loads each entry as one four-lane vector and transposes (4 loads and
/// 7 shuffles for three components instead of 12 scalar loads and 9 shuffles). 4 B more per entry in 3D.
template <class V>
struct alignas(16) Padded {
    V v;
};

/// Component d of the four vectors xs[j[0]].v, ..., xs[j[3]].v in out[d], for d < D (D <= 3), the same
/// values as the gather4 above.
template <int D, class V>
inline void gather4(const Padded<V>* xs, const uint32_t* j, f32x4 (&out)[D]) {
    static_assert(D >= 1 && D <= 3 && sizeof(Padded<V>) == 16, "four floats per entry");
    f32x4 r[4];
    for (int k = 0; k < 4; ++k) std::memcpy(&r[k], &xs[j[k]], sizeof r[k]);  // the last lane is padding
    const f32x4 t0 = __builtin_shufflevector(r[0], r[1], 0, 4, 1, 5);  // x0 x1 y0 y1
    const f32x4 t1 = __builtin_shufflevector(r[2], r[3], 0, 4, 1, 5);  // x2 x3 y2 y3
    out[0] = __builtin_shufflevector(t0, t1, 0, 1, 4, 5);
    if constexpr (D >= 2) out[1] = __builtin_shufflevector(t0, t1, 2, 3, 6, 7);
    if constexpr (D >= 3) {
        const f32x4 t2 = __builtin_shufflevector(r[0], r[1], 2, 6, 3, 7);  // z0 z1 . .
        const f32x4 t3 = __builtin_shufflevector(r[2], r[3], 2, 6, 3, 7);  // z2 z3 . .
        out[2] = __builtin_shufflevector(t2, t3, 0, 1, 4, 5);
    }
}

/// The comparison-style mask (-1 / 0 per lane) of the lane bits `bits` (bit k for lane k).
inline i32x4 lanes_of(unsigned bits) {
    return i32x4{-static_cast<int32_t>(bits & 1u), -static_cast<int32_t>((bits >> 1) & 1u),
                 -static_cast<int32_t>((bits >> 2) & 1u), -static_cast<int32_t>((bits >> 3) & 1u)};
}

/// Lane-wise square root.
inline f32x4 sqrt4(f32x4 v) {
#if defined(__SSE2__)
    return reinterpret_cast<f32x4>(_mm_sqrt_ps(reinterpret_cast<__m128>(v)));
#elif defined(__wasm_simd128__)
    return reinterpret_cast<f32x4>(wasm_f32x4_sqrt(reinterpret_cast<v128_t>(v)));
#else
    return f32x4{std::sqrt(v[0]), std::sqrt(v[1]), std::sqrt(v[2]), std::sqrt(v[3])};
#endif
}

/// Index of the lowest set bit of a non-zero lane mask.
inline unsigned lowest_lane(unsigned mask) { return static_cast<unsigned>(__builtin_ctz(mask)); }

}  // namespace rivulet
