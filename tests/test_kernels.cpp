// Kernel properties: normalisation, gradient antisymmetry and consistency, compact support, 2D and 3D.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "kernels/kernel.h"
#include "kernels/kernel_table.h"

using namespace rivulet;

namespace {

// Midpoint-rule integral of W over a fine lattice covering the support. The kernels are C1 or smoother,
// so the quadrature error at n = 100 (2D) / 40 (3D) cells per radius is far below the 1e-3 bound asked
// for; a wrong normalisation constant (the usual bug: 2D and 3D sigma swapped, h vs H) is off by >10%.
template <int D>
double integral(const Kernel<D>& w, int cells_per_radius) {
    const double H = w.support_radius();
    const double dx = H / cells_per_radius;
    const int n = cells_per_radius;
    double sum = 0.0;
    for (int k = (D == 3 ? -n : 0); k < (D == 3 ? n : 1); ++k)
        for (int j = -n; j < n; ++j)
            for (int i = -n; i < n; ++i) {
                const double x = (i + 0.5) * dx, y = (j + 0.5) * dx, z = D == 3 ? (k + 0.5) * dx : 0.0;
                sum += w.value(static_cast<float>(std::sqrt(x * x + y * y + z * z)));
            }
    return sum * std::pow(dx, D);
}

const KernelType kTypes[] = {KernelType::cubic_spline, KernelType::wendland_c2};

}  // namespace

TEST(Kernels, NormalisedIn2D) {
    for (KernelType t : kTypes) EXPECT_NEAR(integral(Kernel<2>(t, 0.02f), 100), 1.0, 1e-3) << static_cast<int>(t);
}

TEST(Kernels, NormalisedIn3D) {
    for (KernelType t : kTypes) EXPECT_NEAR(integral(Kernel<3>(t, 0.02f), 40), 1.0, 1e-3) << static_cast<int>(t);
}

TEST(Kernels, CompactSupport) {
    for (KernelType t : kTypes) {
        Kernel<3> w(t, 0.05f);
        EXPECT_EQ(w.value(0.05f), 0.0f);
        EXPECT_EQ(w.value(0.07f), 0.0f);
        EXPECT_EQ(w.derivative(0.05f), 0.0f);
        EXPECT_GT(w.value(0.0499f), 0.0f);
        EXPECT_GT(w.self_value(), w.value(0.01f));
    }
}

TEST(Kernels, GradientAntisymmetricAndMatchesDerivative) {
    for (KernelType t : kTypes) {
        Kernel<3> w(t, 0.05f);
        const Vec<3> xij{{0.011f, -0.007f, 0.02f}};
        const float r = length(xij);
        const Vec<3> gij = w.gradient(xij, r), gji = w.gradient(-xij, r);
        for (int a = 0; a < 3; ++a) EXPECT_FLOAT_EQ(gij[a], -gji[a]);
        // grad W points from j to i scaled by dW/dr < 0, i.e. against xij.
        EXPECT_LT(dot(gij, xij), 0.0f);
        // Derivative against a central finite difference; float32 round-off of the difference quotient
        // with step 1e-4 H is ~1e-3 relative, so 1e-2 relative leaves margin without hiding a factor error.
        for (float q : {0.1f, 0.3f, 0.49f, 0.51f, 0.8f, 0.95f}) {
            const float rr = q * 0.05f, e = 5e-6f;
            const float fd = (w.value(rr + e) - w.value(rr - e)) / (2 * e);
            EXPECT_NEAR(w.derivative(rr), fd, 1e-2f * std::fabs(fd) + 1e-3f) << "q=" << q;
        }
    }
}

TEST(Kernels, ZeroGradientAtOrigin) {
    Kernel<2> w(KernelType::cubic_spline, 0.02f);
    const Vec<2> g = w.gradient(Vec<2>{}, 0.0f);
    EXPECT_EQ(g[0], 0.0f);
    EXPECT_EQ(g[1], 0.0f);
}

// The r^2 tables the neighbour passes use (kernels/kernel_table.h) against the kernel itself, for both
// kernels in 2D and 3D, on 20,000 distances from 0.1 H to H. Bound: 1e-5 of the kernel's largest value
// (W(0), resp. |W'(r)/r| at its largest), two orders below the 1e-3 density tolerance of the solvers, so that
// the table cannot show in any validation; measured up to 5.4e-6 (F) and 1.2e-6 (W). Closer than 0.1 H
// (a fifth of a spacing at the default support ratio 2) the linear table in r^2 resolves F ~ (r/H)^-3 worse
// (2-4e-5 at 0.05 H), a distance particles reach only in a blow-up. A wrong bin scale or an off-by-one
// index is off by more than 1e-3.
template <int D>
void check_table(KernelType type) {
    const Kernel<D> w(type, 0.02f);
    KernelTable<D> t;
    t.build(w);
    const float H = w.support_radius();
    double max_value = w.value(0.0f), max_factor = 0.0;
    for (int k = 1; k <= 1000; ++k) {
        const float r = H * k / 1000.0f;
        max_factor = std::max(max_factor, std::abs(static_cast<double>(w.derivative(r)) / r));
    }
    double worst_value = 0.0, worst_factor = 0.0;
    for (int k = 0; k < 20000; ++k) {
        const float r = H * (0.1f + 0.9f * k / 20000.0f);
        const float r2 = r * r;
        worst_value = std::max(worst_value, std::abs(t.value(r2) - static_cast<double>(w.value(r))) / max_value);
        worst_factor = std::max(worst_factor, std::abs(t.gradient_factor(r2) - static_cast<double>(w.derivative(r)) / r) / max_factor);
    }
    EXPECT_LT(worst_value, 1e-5) << "D = " << D;
    EXPECT_LT(worst_factor, 1e-5) << "D = " << D;
    EXPECT_EQ(t.value(H * H), 0.0f);
    EXPECT_EQ(t.gradient_factor(H * H), 0.0f);
    std::printf("[kernel table] D = %d, %s: worst value error %.2e, worst W'/r error %.2e (of the largest)\n", D,
                type == KernelType::cubic_spline ? "cubic spline" : "Wendland C2", worst_value, worst_factor);
}

TEST(Kernels, TableMatchesKernel) {
    for (KernelType type : kTypes) {
        check_table<2>(type);
        check_table<3>(type);
    }
}

// The four-lane evaluation of the density pass (Kernel::value_and_factor4) against value(r) and
// derivative(r) / r, lane by lane, over the whole support and past it. The two differ only in float
// rounding (r cancels analytically in the inner piece instead of being divided out), so the bound is a few
// float ulps of the largest value: 1e-6 relative. A wrong piece, a swapped lane or a missing cut-off at H
// is off by 10% or more.
template <int D>
void check_four_lanes(KernelType type) {
    const float H = 0.02f;
    const Kernel<D> w(type, H);
    const float max_value = w.self_value();
    float max_factor = 0.0f;
    for (int k = 1; k <= 1000; ++k) {
        const float r = H * k / 1000.0f;
        max_factor = std::max(max_factor, std::abs(w.derivative(r) / r));
    }
    double worst_value = 0.0, worst_factor = 0.0;
    for (int k = 0; k < 4000; k += 4) {
        f32x4 r;
        for (int l = 0; l < 4; ++l) r[l] = H * (1e-3f + 1.2f * (k + l) / 4000.0f);  // to 1.2 H
        f32x4 f;
        const f32x4 v = w.value_and_factor4(r, f);
        for (int l = 0; l < 4; ++l) {
            worst_value = std::max(worst_value, std::abs(v[l] - static_cast<double>(w.value(r[l]))) / max_value);
            worst_factor = std::max(worst_factor, std::abs(f[l] - static_cast<double>(w.derivative(r[l])) / r[l]) / max_factor);
            if (r[l] >= H) {
                EXPECT_EQ(v[l], 0.0f);
                EXPECT_EQ(f[l], 0.0f);
            }
        }
    }
    EXPECT_LT(worst_value, 1e-6) << "D = " << D;
    EXPECT_LT(worst_factor, 1e-6) << "D = " << D;
}

TEST(Kernels, FourLaneValueAndFactorMatchScalar) {
    for (KernelType type : kTypes) {
        check_four_lanes<2>(type);
        check_four_lanes<3>(type);
    }
}
