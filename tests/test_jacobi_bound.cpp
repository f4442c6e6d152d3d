// The projection solvers' Jacobi relaxation at large kernel supports (solvers/jacobi_bound.h): the rest
// lattice's bound against a power iteration on the same system, and the 3D dam break at support ratio 3.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kernels/kernel.h"
#include "scene/scene.h"
#include "simulation.h"
#include "solvers/jacobi_bound.h"

namespace {

using rivulet::KernelType;

// lambda_max of D^-1 A for A = D G on a periodic n x n lattice of unit spacing, by power iteration on the
// matrix itself: (A p)_i = sum_j grad W_ij . sum_k p_k grad W_jk, the divergence of the symmetric pressure
// gradient where sum_j grad W_ij = 0, over its diagonal -sum_j |grad W_ij|^2 (volumes cancel).
double power_iteration_2d(KernelType type, double ratio, int n) {
    const rivulet::Kernel<2> W(type, static_cast<float>(ratio));
    const int reach = static_cast<int>(std::ceil(ratio));
    std::vector<int> di, dj;
    std::vector<double> gx, gy;
    double diag = 0.0;
    for (int b = -reach; b <= reach; ++b)
        for (int a = -reach; a <= reach; ++a) {
            const double r = std::hypot(a, b);
            if (r <= 0.0 || r >= ratio) continue;
            const double f = W.derivative(static_cast<float>(r)) / r;  // grad_i W_ij, x_j - x_i = (a, b)
            di.push_back(a);
            dj.push_back(b);
            gx.push_back(-a * f);
            gy.push_back(-b * f);
            diag += a * f * a * f + b * f * b * f;
        }
    const size_t N = static_cast<size_t>(n) * n;
    auto site = [n](int i, int j) { return static_cast<size_t>(((j % n + n) % n) * n + ((i % n + n) % n)); };
    std::vector<double> p(N), ux(N), uy(N), q(N);
    for (size_t s = 0; s < N; ++s) p[s] = std::sin(0.7 * s) + std::cos(1.3 * s * s);  // not a lattice mode
    double lambda = 0.0;
    for (int it = 0; it < 400; ++it) {
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {  // u = G p
                double x = 0.0, y = 0.0;
                for (size_t k = 0; k < di.size(); ++k) {
                    const double pk = p[site(i + di[k], j + dj[k])];
                    x += pk * gx[k];
                    y += pk * gy[k];
                }
                ux[site(i, j)] = x;
                uy[site(i, j)] = y;
            }
        double norm = 0.0, dotp = 0.0;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {  // q = -(D u) / diag: D^-1 A p, positive
                double s = 0.0;
                for (size_t k = 0; k < di.size(); ++k) {
                    const size_t o = site(i + di[k], j + dj[k]);
                    s += ux[o] * gx[k] + uy[o] * gy[k];
                }
                q[site(i, j)] = -s / diag;
            }
        for (size_t s = 0; s < N; ++s) {
            dotp += q[s] * p[s];
            norm += q[s] * q[s];
        }
        double pp = 0.0;
        for (size_t s = 0; s < N; ++s) pp += p[s] * p[s];
        lambda = dotp / pp;
        norm = std::sqrt(norm);
        for (size_t s = 0; s < N; ++s) p[s] = q[s] / norm;
    }
    return lambda;
}

// The Fourier bound is the system's largest eigenvalue: a power iteration on a periodic 40 x 40 lattice
// reaches it within 1% (the periodic lattice holds only the wave vectors that are multiples of 2 pi / 40,
// so it may stay just below the zone's maximum, never above it).
TEST(JacobiBound, IsTheLargestEigenvalueOfThePressureSystemOnTheLattice) {
    for (KernelType type : {KernelType::cubic_spline, KernelType::wendland_c2})
        for (double ratio : {2.0, 2.75, 3.5}) {
            const double bound = rivulet::rest_lattice_jacobi_bound<2>(type, ratio);
            const double power = power_iteration_2d(type, ratio, 40);
            std::printf("[jacobi] %s at %.2f: bound %.4f, power iteration %.4f\n",
                        type == KernelType::cubic_spline ? "cubic_spline" : "wendland_c2", ratio, bound, power);
            EXPECT_LE(power, bound * (1.0 + 1e-4)) << ratio;
            EXPECT_GE(power, bound * 0.99) << ratio;
        }
}

// The bound grows with the support; a relaxation is left alone where omega lambda_max is within the limit
// (every solver at support ratio 2, DFSPH's 0.7 in 3D included) and lowered to the limit beyond it.
TEST(JacobiBound, RelaxationIsLoweredOnlyPastTheStabilityLimit) {
    for (KernelType type : {KernelType::cubic_spline, KernelType::wendland_c2}) {
        rivulet::JacobiRelaxation<3> relaxation;
        EXPECT_EQ(relaxation(0.7f, type, 2.0), 0.7f);
        EXPECT_EQ(relaxation(0.5f, type, 2.0), 0.5f);
        double last = 0.0;
        for (double ratio : {2.0, 2.5, 3.0, 4.0}) {
            const double bound = rivulet::rest_lattice_jacobi_bound<3>(type, ratio);
            EXPECT_GT(bound, last) << ratio;
            const float omega = relaxation(0.5f, type, ratio);
            if (0.5 * bound <= rivulet::kJacobiProductLimit) EXPECT_EQ(omega, 0.5f) << ratio;
            else EXPECT_NEAR(omega * bound, rivulet::kJacobiProductLimit, 1e-6) << ratio;
            last = bound;
        }
    }
}

// The shipped 3D dam break (16,000 particles) at support ratio 3, where relaxed Jacobi at the methods' own
// relaxation diverges (omega lambda_max = 3.7 for IISPH's 0.5, 5.2 for DFSPH's 0.7) within the first five steps.
// With the lowered relaxation each solver runs to t = 0.05 s within the dam-break cases' density criteria.
TEST(JacobiBound, ProjectionSolversRunThe3DDamBreakAtSupportRatio3) {
    for (const std::string solver : {"dfsph", "iisph", "pcisph", "pbf"}) {
        SCOPED_TRACE(solver);
        const rivulet::SimulationDef def = rivulet::load_scene(
            rivulet::find_scene("dam_break_3d"), {"fluid.kernel.support_ratio=3", "solver.name=" + solver});
        rivulet::ThreadPoolJobSystem pool(2);
        rivulet::Simulation sim(def, &pool);
        double mean_sum = 0.0, worst_mean = 0.0;
        int samples = 0;
        for (int frame = 1; frame <= 5; ++frame) {
            const rivulet::StepResult r = sim.advance_to(0.01 * frame);
            ASSERT_TRUE(r.ok) << r.message;
            mean_sum += sim.stats().density_error_avg;
            worst_mean = std::max(worst_mean, sim.stats().density_error_avg);
            ++samples;
        }
        std::printf("[jacobi] %s: %llu steps, mean density error %.4f%% on average, %.4f%% at most\n", solver.c_str(),
                    static_cast<unsigned long long>(sim.step_count()), 100.0 * mean_sum / samples, 100.0 * worst_mean);
        // The dam-break cases' criteria (test_solver_cases.h): the solve stops at the tolerance on its predicted
        // density, the stats measure the moved particles, so the mean within twice the tolerance, every
        // frame's within ten times.
        EXPECT_LE(mean_sum / samples, 2.0 * def.solver.max_density_error);
        EXPECT_LE(worst_mean, 10.0 * def.solver.max_density_error);
    }
}

}  // namespace
