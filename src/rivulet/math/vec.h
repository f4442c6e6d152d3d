// Small fixed-size vector used for positions, velocities and accelerations.
// Vec<2> and Vec<3> share one template so every algorithm is written once for both dimensions.
#pragma once
#include <cmath>
#include <cstddef>

namespace rivulet {

/// A D-dimensional vector of float32 components (D = 2 or 3).
template <int D>
struct Vec {
    float c[D] = {};

    /// Component access.
    constexpr float& operator[](int i) { return c[i]; }
    /// Component access.
    constexpr float operator[](int i) const { return c[i]; }

    /// Vector with every component set to `s`.
    static constexpr Vec splat(float s) {
        Vec r;
        for (int i = 0; i < D; ++i) r.c[i] = s;
        return r;
    }
    constexpr Vec& operator+=(const Vec& o) {
        for (int i = 0; i < D; ++i) c[i] += o.c[i];
        return *this;
    }
    constexpr Vec& operator-=(const Vec& o) {
        for (int i = 0; i < D; ++i) c[i] -= o.c[i];
        return *this;
    }
    constexpr Vec& operator*=(float s) {
        for (int i = 0; i < D; ++i) c[i] *= s;
        return *this;
    }
    friend constexpr Vec operator+(Vec a, const Vec& b) { return a += b; }
    friend constexpr Vec operator-(Vec a, const Vec& b) { return a -= b; }
    friend constexpr Vec operator*(Vec a, float s) { return a *= s; }
    friend constexpr Vec operator*(float s, Vec a) { return a *= s; }
    friend constexpr Vec operator-(Vec a) {
        for (int i = 0; i < D; ++i) a.c[i] = -a.c[i];
        return a;
    }
};

/// Dot product.
template <int D>
constexpr float dot(const Vec<D>& a, const Vec<D>& b) {
    float s = 0.0f;
    for (int i = 0; i < D; ++i) s += a.c[i] * b.c[i];
    return s;
}

/// Squared Euclidean length.
template <int D>
constexpr float length_squared(const Vec<D>& a) { return dot(a, a); }

/// Euclidean length.
template <int D>
inline float length(const Vec<D>& a) { return std::sqrt(dot(a, a)); }

}  // namespace rivulet
