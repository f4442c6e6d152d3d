// Predictive-corrective incompressible SPH: B. Solenthaler and R. Pajarola (2009), "Predictive-corrective
// incompressible SPH", ACM Transactions on Graphics 28(3), 40 (SIGGRAPH 2009).
//
// Per step (dt chosen first from the CFL condition on particle speed, dt <= cfl h / v_max, and the common
// force limit; see allowed_dt):
//   rho_i      = sum_j m W_ij + sum_b psi_b W_ib,  psi_b = rho0 V_b      (Akinci et al. 2012 boundary)
//   a_i^np     = g + viscosity                                         (World::compute_non_pressure_accelerations)
//   p_i        = p_i(previous step) / 2                                (warm start, see below)
//   repeat (iteration l):
//     a_i^p    = -sum_j m (p_i + p_j)/rho0^2 grad W_ij - sum_b psi_b 2 p_i/rho0^2 grad W_ib   (paper eq. 5)
//     v*_i     = v_i + dt (a_i^np + a_i^p)                              (predicted velocity)
//     rho*_i   = rho_i + dt (sum_j m (v*_i - v*_j) . grad W_ij + sum_b psi_b v*_i . grad W_ib)
//                                                                      (predicted density, boundary included)
//     p_i     <- max(0, p_i + delta (rho*_i - rho0))                   (paper eq. 8, clamped at free surfaces)
//   until the mean residual (|rho*_i/rho0 - 1| where p_i > 0, max(0, rho*_i/rho0 - 1) where p_i = 0) is
//   <= solver.max_density_error, and l >= solver.min_iterations, or l = solver.max_iterations; then a^p from
//   the last pressures, v += dt (a^np + a^p), x += dt v. The reported error is the mean compression
//   max(0, rho*_i/rho0 - 1). (On compression alone, a warm-started pressure that is too high passes: the
//   fluid it over-expands shows no compression.)
// The scaling factor is the paper's (eqs. 7-8), precomputed from a prototype particle with a full
// rest-lattice neighbourhood at the scene spacing:
//   delta = 1 / (beta (|sum_j grad W_ij|^2 + sum_j |grad W_ij|^2)),   beta = 2 (dt m / rho0)^2.
// The pressure force is the symmetric form with rho0 in the denominators, as in the derivation of delta
// (paper eq. 5; with rho_i instead, a spray particle of low density gets (rho0/rho_i)^2 times the response
// delta assumes and the correction overshoots), plus the mirrored boundary pressure, with the kernel
// gradients of the step's start positions (cached once per step: the paper also keeps the neighbourhood
// fixed during the iterations).
//
// Two measured departures from the paper, both in docs/solvers.md:
//  - rho*_i is the first-order expansion of the density at the predicted positions x*_i = x_i + dt v*_i
//    (the continuity equation, as IISPH predicts it) instead of a kernel sum at x*. With the kernel sum
//    the iteration diverged in a 40-layer hydrostatic tank at dt >= 1.5 ms (spacing 5 mm), with the
//    expansion it converges at dt_max = 2 ms; it is also cheaper (no square roots in the loop).
//  - The pressure starts from half the previous step's (as IISPH, Ihmsen et al. 2014, section 3.4) instead
//    of zero: from zero, the Jacobi-like correction needs O(layers^2) iterations to rebuild the hydrostatic
//    pressure of a deep column every step (0.16% average density error left after 100 iterations in the
//    same tank), with the warm start 2 to 5.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "solvers/neighbor_list.h"
#include "solvers/pressure_solver.h"

namespace rivulet {

namespace {

constexpr float kWarmStart = 0.5f;  // p^0 = kWarmStart * p(previous step); see the header comment
constexpr float kGamma = 2.0f;     // mirrored boundary pressure factor of the core's pressure force

/// |sum_j grad W|^2 + sum_j |grad W|^2 over a full rest lattice of the world's spacing around one particle
/// (the denominator of delta / beta).
template <int D>
double prototype_gradient_sum(const World<D>& w) {
    const int reach = static_cast<int>(std::ceil(w.c.H / w.c.spacing)) + 1;
    Vec<D> sum{};
    double sum2 = 0.0;
    for (int k = (D == 3 ? -reach : 0); k <= (D == 3 ? reach : 0); ++k)
        for (int j = -reach; j <= reach; ++j)
            for (int i = -reach; i <= reach; ++i) {
                const int idx[3] = {i, j, k};
                Vec<D> xij;
                for (int a = 0; a < D; ++a) xij[a] = static_cast<float>(idx[a]) * w.c.spacing;
                const float r = length(xij);
                if (r <= 0.0f || r >= w.c.H) continue;
                const Vec<D> g = w.c.kernel.gradient(xij, r);
                sum += g;
                sum2 += static_cast<double>(length_squared(g));
            }
    return static_cast<double>(length_squared(sum)) + sum2;
}

template <int D>
class Pcisph final : public PressureSolver<D> {
public:
    explicit Pcisph(World<D>& w) : previous_pressure_(w.add_attribute(0.0f)) {}

    StepResult step(World<D>& w, double dt_cap) override {
        double dt = 0.0;
        StepResult early;
        if (!begin_projection_step(w, neighbors_, dt_cap, dt, this->report_, early)) return early;

        const size_t n = w.fluid.size();
        const size_t chunks = chunk_count(n, kGrain);
        a_np_.resize(n);
        v_pred_.resize(n);
        boundary_grad_.resize(n);
        err_sum_.resize(chunks);
        residual_sum_.resize(chunks);

        const float fdt = static_cast<float>(dt);
        const float m = w.c.mass, rho0 = w.c.rest_density, inv_rho0 = 1.0f / rho0;
        const double beta = 2.0 * (dt * m / rho0) * (dt * m / rho0);
        const float delta = static_cast<float>(1.0 / (beta * prototype_gradient_sum(w)));
        std::vector<Vec<D>>& a = w.fluid.a;
        const std::vector<float>& rho = w.fluid.rho;
        std::vector<float>& p = w.fluid.p;
        std::vector<float>& warm = w.attribute(previous_pressure_);

        // Non-pressure accelerations, boundary gradient sums, warm start, and the pressure accelerations and
        // predicted velocities of the starting pressures.
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                a_np_[i] = a[i];
                Vec<D> bg{};
                neighbors_.for_boundary(i, [&](uint32_t k, const Vec<D>& g) { bg += g * w.boundary.volume[k]; });
                boundary_grad_[i] = bg;
                p[i] = kWarmStart * warm[i];
            }
        });
        pressure_accelerations(w, fdt);

        const SolverDef& s = w.def.solver;
        int iterations = 0;
        double reached = 0.0;
        while (iterations < s.max_iterations) {
            // Predicted density and pressure correction.
            parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
                double es = 0.0, rs = 0.0;
                for (size_t i = b; i < e; ++i) {
                    const Vec<D> vi = v_pred_[i];
                    float div = 0.0f;
                    neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) { div += dot(vi - v_pred_[j], g); });
                    const float rho_pred = rho[i] + fdt * (m * div + rho0 * dot(vi, boundary_grad_[i]));
                    const float compression = std::max(0.0f, rho_pred * inv_rho0 - 1.0f);
                    es += compression;
                    rs += p[i] > 0.0f ? std::fabs(rho_pred * inv_rho0 - 1.0f) : compression;
                    p[i] = std::max(0.0f, p[i] + delta * (rho_pred - rho0));
                }
                err_sum_[b / kGrain] = es;
                residual_sum_[b / kGrain] = rs;
            });
            double total = 0.0, residual = 0.0;
            for (size_t k = 0; k < chunks; ++k) {
                total += err_sum_[k];
                residual += residual_sum_[k];
            }
            reached = n ? total / static_cast<double>(n) : 0.0;
            residual = n ? residual / static_cast<double>(n) : 0.0;
            ++iterations;
            pressure_accelerations(w, fdt);
            if (residual <= s.max_density_error && iterations >= s.min_iterations) break;
        }
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) warm[i] = p[i];
        });
        this->report_ = SolverReport{iterations, 0, reached};
        return integrate_step(w, dt);
    }

private:
    // a_i = a_i^np + a_i^p (the core's pressure force, from the cached gradients) and v*_i = v_i + dt a_i.
    void pressure_accelerations(World<D>& w, float dt) {
        const float m = w.c.mass, rho0 = w.c.rest_density, inv_rho0_2 = 1.0f / (rho0 * rho0);
        const std::vector<float>& p = w.fluid.p;
        parallel_for(*w.jobs, w.fluid.size(), kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const float pi_term = p[i] * inv_rho0_2;
                Vec<D> ai{};
                neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) { ai -= g * (m * (pi_term + p[j] * inv_rho0_2)); });
                ai -= boundary_grad_[i] * (rho0 * kGamma * pi_term);
                w.fluid.a[i] = a_np_[i] + ai;
                v_pred_[i] = w.fluid.v[i] + w.fluid.a[i] * dt;
            }
        });
    }

public:
    size_t memory_bytes() const override {
        return neighbors_.memory_bytes() + vector_bytes(a_np_, v_pred_, boundary_grad_, err_sum_, residual_sum_);
    }

private:
    size_t previous_pressure_;  // World attribute: last step's pressure (Pa), for the warm start
    NeighborList<D> neighbors_;
    std::vector<Vec<D>> a_np_, v_pred_, boundary_grad_;  // boundary_grad_ = sum_b V_b grad W_ib
    std::vector<double> err_sum_, residual_sum_;
};

template <int D>
std::unique_ptr<PressureSolver<D>> make(World<D>& w) { return std::make_unique<Pcisph<D>>(w); }

}  // namespace

/// Registry entry for the predictive-corrective incompressible solver.
SolverEntry pcisph_solver_entry() {
    return {"pcisph", "predictive-corrective incompressible SPH (Solenthaler & Pajarola 2009)", &make<2>, &make<3>};
}

}  // namespace rivulet
