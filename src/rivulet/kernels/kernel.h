// Smoothing kernels with their 2D and 3D normalisation.
//
// Convention used everywhere in Rivulet: the *support radius* H is the distance beyond which a kernel is
// zero. The scene sets it as a multiple of the particle spacing (`fluid.kernel.support_ratio`, default 2).
// The *smoothing length* h is H / 2 for both kernels (Monaghan's cubic spline is written in q = r / h on
// [0, 2]); h is the length used in time-step conditions and in the viscosity terms.
//
//     rivulet::Kernel<2> w(rivulet::KernelType::cubic_spline, 0.01f);  // H = 1 cm
//     float value = w.value(r);                 // W(r), 1/m^2 in 2D
//     rivulet::Vec<2> g = w.gradient(xij, r);   // grad_i W(x_i - x_j)
#pragma once
#include <cmath>

#include "math/simd.h"
#include "math/vec.h"

namespace rivulet {

/// The kernels Rivulet provides, selected by name in a scene (`fluid.kernel.name`).
enum class KernelType {
    cubic_spline,  ///< M4 cubic B-spline, Monaghan (1992), "Smoothed particle hydrodynamics", ARAA 30.
    wendland_c2,   ///< Wendland (1995) C2 function, as normalised by Dehnen & Aly (2012), MNRAS 425.
};

/// A kernel of fixed type and support radius in D dimensions. A plain value: no static state.
template <int D>
class Kernel {
public:
    Kernel() = default;
    /// Kernel of the given type with support radius `support_radius` (m).
    Kernel(KernelType type, float support_radius) : type_(type), H_(support_radius) {
        constexpr float pi = 3.14159265358979323846f;
        const float h = 0.5f * H_;
        if (type_ == KernelType::cubic_spline) {
            // Monaghan 1992, eq. (2.6)-(2.7): sigma_2D = 10 / (7 pi h^2), sigma_3D = 1 / (pi h^3).
            sigma_ = D == 2 ? 10.0f / (7.0f * pi * h * h) : 1.0f / (pi * h * h * h);
        } else {
            // Dehnen & Aly 2012, Table 1: sigma_2D = 7 / (pi H^2), sigma_3D = 21 / (2 pi H^3).
            sigma_ = D == 2 ? 7.0f / (pi * H_ * H_) : 21.0f / (2.0f * pi * H_ * H_ * H_);
        }
        inv_H_ = 1.0f / H_;
        W0_ = value(0.0f);
        const float dq = 2.0f * inv_H_;
        factor_inner_ = sigma_ * dq * dq;
        factor_outer_ = -sigma_ * dq * 0.75f;
        factor_wendland_ = -sigma_ * inv_H_ * inv_H_ * 20.0f;
    }

    /// Support radius H (m): W(r) = 0 for r >= H.
    float support_radius() const { return H_; }
    /// Smoothing length h = H / 2 (m).
    float smoothing_length() const { return 0.5f * H_; }
    /// Kernel type.
    KernelType type() const { return type_; }
    /// W(0), the self contribution (1/m^D).
    float self_value() const { return W0_; }

    /// W(r) for distance r >= 0 (1/m^D).
    float value(float r) const {
        const float s = r * inv_H_;  // s = r / H in [0, 1)
        if (s >= 1.0f) return 0.0f;
        if (type_ == KernelType::cubic_spline) {
            const float q = 2.0f * s;  // q = r / h
            if (q < 1.0f) return sigma_ * (1.0f - 1.5f * q * q + 0.75f * q * q * q);
            const float t = 2.0f - q;
            return sigma_ * 0.25f * t * t * t;
        }
        const float t = 1.0f - s;
        const float t2 = t * t;
        return sigma_ * t2 * t2 * (1.0f + 4.0f * s);
    }

    /// dW/dr at distance r (1/m^(D+1)); zero at r = 0 and for r >= H.
    float derivative(float r) const {
        const float s = r * inv_H_;
        if (s >= 1.0f) return 0.0f;
        if (type_ == KernelType::cubic_spline) {
            const float q = 2.0f * s;
            const float dq = 2.0f * inv_H_;  // dq/dr = 1/h
            if (q < 1.0f) return sigma_ * dq * (-3.0f * q + 2.25f * q * q);
            const float t = 2.0f - q;
            return -sigma_ * dq * 0.75f * t * t;
        }
        const float t = 1.0f - s;
        return -sigma_ * inv_H_ * 20.0f * s * t * t * t;
    }

    /// W(r) (1/m^D) for four distances r > 0 at once (math/simd.h lanes) and, in `factor`, F = W'(r) / r
    /// (1/m^(D+2)), so grad_i W = (x_i - x_j) F. Both spline pieces are evaluated and each lane's selected
    /// (no branch per pair), and r cancels where it can (the spline's inner piece, all of Wendland's: no
    /// division). Lanes with r >= H give 0. Equal to value(r) and derivative(r) / r up to float rounding.
    f32x4 value_and_factor4(f32x4 r, f32x4& factor) const {
        const f32x4 zero = splat4(0.0f), one = splat4(1.0f);
        const f32x4 s = r * splat4(inv_H_);
        const i32x4 inside = s < one;
        const f32x4 sigma = splat4(sigma_);
        f32x4 w, f;
        if (type_ == KernelType::cubic_spline) {
            const f32x4 q = s + s;
            const f32x4 t = splat4(2.0f) - q;
            const i32x4 inner = q < one;
            const f32x4 w_in = sigma * (one - splat4(1.5f) * q * q + splat4(0.75f) * q * q * q);
            const f32x4 f_in = splat4(factor_inner_) * (splat4(-3.0f) + splat4(2.25f) * q);
            const f32x4 w_out = sigma * splat4(0.25f) * t * t * t;
            const f32x4 f_out = splat4(factor_outer_) * t * t / r;
            w = select4(inner, w_in, w_out);
            f = select4(inner, f_in, f_out);
        } else {
            const f32x4 t = one - s;
            const f32x4 t2 = t * t;
            w = sigma * t2 * t2 * (one + splat4(4.0f) * s);
            f = splat4(factor_wendland_) * t2 * t;
        }
        factor = select4(inside, f, zero);
        return select4(inside, w, zero);
    }
    /// Gradient with respect to x_i of W(|x_i - x_j|), given xij = x_i - x_j and r = |xij| (1/m^(D+1)).
    Vec<D> gradient(const Vec<D>& xij, float r) const {
        if (r <= 1e-12f * H_) return Vec<D>{};
        return xij * (derivative(r) / r);
    }

private:
    KernelType type_ = KernelType::cubic_spline;
    float H_ = 1.0f;
    float inv_H_ = 1.0f;
    float sigma_ = 0.0f;
    float W0_ = 0.0f;
    // The constant factors of F = W'(r)/r in value_and_factor4 (the spline's inner piece, (sigma / h) / h;
    // its outer piece, -0.75 sigma / h; Wendland's, -20 sigma / H^2), made once instead of per call.
    float factor_inner_ = 0.0f, factor_outer_ = 0.0f, factor_wendland_ = 0.0f;
};

}  // namespace rivulet
