// Predictive-corrective incompressible SPH: B. Solenthaler and R. Pajarola (2009), "Predictive-corrective
// incompressible SPH", ACM Transactions on Graphics 28(3), 40 (SIGGRAPH 2009). The pressure is split into a
// steady part and a density correction, each found by the paper's predict-correct loop, after the
// divergence-free / constant-density split of J. Bender and D. Koschier (2017), "Divergence-free SPH for
// incompressible and viscous fluids", IEEE TVCG 23(3), 1193-1206 (as dfsph_bender2015.cpp arranges it).
//
// Per step (dt chosen first from the CFL condition dt <= cfl h / max(v_max, sqrt(|g| H)) and the common
// force limit; see allowed_dt and hydrostatic_speed; dt_free is that step before the cap dt_cap; the steady
// pressure starts hydrostatic, hydrostatic_start.h):
//   rho_i      = sum_j m W_ij + sum_b psi_b W_ib,  psi_b = rho0 V_b      (Akinci et al. 2012 boundary)
//   a_i^np     = g + viscosity                                         (World::compute_non_pressure_accelerations)
//                - sum_b V_b (p_b - p_i) / rho0 grad W_ib,  p_b - p_i = max(0, rho0 g . (x_b - x_i))
//                                                                      (the walls' hydrostatic pressure, below)
//   the loop, for a part q of the pressure p = p_base + q, with a source e_i (kg/m^3):
//     repeat (iteration l):
//       a_i^p  = -sum_j m (p_i + p_j)/rho0^2 grad W_ij - sum_b psi_b 2 p_i/rho0^2 grad W_ib   (paper eq. 5)
//       v*_i   = v_i + dt (a_i^np + a_i^p)                              (predicted velocity)
//       Drho_i = sum_j m (v*_i - v*_j) . grad W_ij + sum_b psi_b v*_i . grad W_ib
//       q_i   <- max(0, q_i + delta e_i)                               (paper eq. 8, clamped at zero)
//     until the mean complementarity residual (|e_i|/rho0 where q_i > 0, max(0, e_i)/rho0 where q_i = 0) is
//     <= its tolerance, or the iteration limit. (On compression alone a warm-started pressure that is too
//     high passes: the fluid it over-expands shows no compression.)
//   1. steady pressure p_s: q = p_s, p_base = 0, e_i = dt Drho_i (the predicted density change, i.e. a
//      divergence-free v*), 0 for free-surface particles (fewer than 3/4 of a full rest lattice's
//      neighbours, DFSPH's test), warm-started with p_s of the last step in full (scaled by
//      min(1, dt_last / dt)), tolerance 0.1 x solver.max_density_error, 1 to solver.max_iterations iterations;
//   2. density correction p_c: q = p_c from zero (the paper's start), p_base = p_s,
//      e_i = (dt / dt_free) (min(rho_i, 1.01 rho0) - rho0) + dt Drho_i (rho*_i - rho0 with the present
//      error capped by start_density()), tolerance solver.max_density_error, solver.min_iterations to
//      solver.max_iterations iterations; the reported error is the mean compression max(0, e_i) / rho0;
//   then p = p_s + p_c, v += dt (a^np + a^p), x += dt v.
// The scaling factor is the paper's (eqs. 7-8), precomputed from a prototype particle with a full
// rest-lattice neighbourhood at the scene spacing:
//   delta = 1 / (beta (|sum_j grad W_ij|^2 + sum_j |grad W_ij|^2)),   beta = 2 (dt m / rho0)^2,
// an iteration relaxed by 1/2; at large supports delta shrinks to keep the relaxation within the
// iteration's stability limit (jacobi_bound.h).
// The pressure force is the symmetric form with rho0 in the denominators, as in the derivation of delta
// (paper eq. 5; with rho_i instead, a spray particle of low density gets (rho0/rho_i)^2 times the response
// delta assumes and the correction overshoots), plus the mirrored boundary pressure, with the kernel
// gradients of the step's start positions (cached once per step: the paper also keeps the neighbourhood
// fixed during the iterations).
//
// With solver.pressure_gradient = "corrected" the pressure force uses 0.5 (L_i + L_j) grad W_ij and L_i for the
// walls (gradient_correction_bonet1999.h); the density rate keeps grad W_ij.
//
// Departures from the paper (their measurements: docs/solvers.md):
//  - rho*_i is the first-order expansion of the density at the predicted positions x*_i = x_i + dt v*_i
//    (the continuity equation, as IISPH predicts it) instead of a kernel sum at x*: it converges at
//    dt_max = 2 ms in a tank at rest, where the kernel sum diverges from 1.5 ms, and needs no square roots.
//  - The steady pressure is solved apart and kept from step to step: it balances gravity whatever dt and
//    costs about one iteration per step at rest, where a pressure from zero needs O(layers^2) iterations
//    to rebuild a deep column's hydrostatic pressure.
//  - The steady solve stops at 0.1 x solver.max_density_error: what it leaves is compression the
//    correction must remove in the same step.
//  - The correction starts from zero every step, as the paper's pressure: it is a one-step position
//    correction (~1/dt^2); warm-started, its iteration count depends on rounding.
//  - The walls' hydrostatic pressure p_b - p_i = rho0 g . (x_b - x_i), bounded so that p_b >= 0 (p_i the
//    last step's pressure), is added to the mirrored wall pressure, as DFSPH does: without it the floor's
//    mirrored push under-supports the column. The term is a constant force per step, so it goes in a^np.
//  - Steps shorter than the CFL step (ones that land on an output time) correct only dt / dt_free of the
//    present density error, and after a remainder step (kRemainderStep, pressure_solver.h) that step's
//    increment of the steady pressure is scaled by min(1, dt_last / dt) in the warm start (it carries the
//    ~1/dt removal of the last step's divergence; the steady load it started from is kept), as DFSPH does. Only after a remainder step: the even landing steps
//    (landing_dt) and the convergence limit's growth steps would each lose a share of the steady pressure.
//  - The present error is capped at 1% of rho0 per step (start_density(), pressure_solver.h, as DFSPH): a
//    block starting 11% compressed (pressure_wave_2d) is relaxed over several steps instead of blowing up
//    in the first.
// Distributed (parallel/halo.h): every pass updates the owned particles; the acceleration pass reads the
// ghosts' pressures and the next update their v*, so it exchanges both; the error and residual means are
// summed over the ranks in rank order, so every rank takes the same iterations and dt.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "parallel/halo.h"
#include "solvers/convergence_dt.h"
#include "solvers/gradient_correction_bonet1999.h"
#include "solvers/neighbor_list.h"
#include "solvers/jacobi_bound.h"
#include "solvers/pressure_solver.h"

namespace rivulet {

namespace {

// A particle with fewer neighbours (fluid + boundary) than this share of a full rest lattice's sits at a free
// surface and gets no steady pressure (DFSPH's test, dfsph_bender2015.cpp: 6 of 8 in 2D at support ratio 2).
constexpr double kSurfaceNeighbors = 0.75;
// The steady solve stops at this share of solver.max_density_error (see the header comment).
constexpr double kSteadyTolerance = 0.1;
constexpr float kGamma = 2.0f;     // mirrored boundary pressure factor of the core's pressure force

/// |sum_j grad W|^2 + sum_j |grad W|^2 over a full rest lattice of the world's spacing around one particle
/// (the denominator of delta / beta); `full` returns the lattice's neighbour count (self excluded).
template <int D>
double prototype_gradient_sum(const World<D>& w, int& full) {
    Vec<D> sum{};
    double sum2 = 0.0;
    full = 0;
    for_each_rest_lattice_neighbor(w, [&](const Vec<D>& xij, float r) {
        ++full;
        const Vec<D> g = w.c.kernel.gradient(xij, r);
        sum += g;
        sum2 += static_cast<double>(length_squared(g));
    });
    return static_cast<double>(length_squared(sum)) + sum2;
}

template <int D>
class Pcisph final : public PressureSolver<D> {
public:
    explicit Pcisph(World<D>& w)
        : steady_(w.add_attribute("pcisph.steady_pressure")), steady_start_(w.add_attribute("pcisph.steady_start")) {}

    StepResult step(World<D>& w, double dt_cap) override {
        double dt = 0.0, dt_free = 0.0;  // dt_free: the step the CFL condition allows (dt may be shorter)
        StepResult early;
        // dt: the CFL step, shortened after solves that did not converge (convergence_dt.h) and to land on an
        // output time (dt_cap); the density correction is scaled by dt over the CFL step (below).
        if (!begin_projection_step(w, neighbors_, dt_limit_.limit(), dt_cap, dt, dt_free, this->report_, early,
                                   w.attribute(steady_)))
            return early;
        corrected_ = w.def.solver.pressure_gradient == "corrected";
        if (corrected_) gradient_correction_.build(w, neighbors_);

        // Per-particle arrays for all fluid particles (owned and ghosts), passes over the owned ones.
        const size_t total = w.fluid.size(), n = w.owned_count();
        const size_t chunks = chunk_count(n, kGrain);
        a_np_.resize(total);
        v_pred_.resize(total);
        boundary_grad_.resize(total);
        surface_.resize(total);
        correction_.resize(total);
        err_sum_.resize(chunks);
        residual_sum_.resize(chunks);

        const float fdt = static_cast<float>(dt);
        const float m = w.c.mass, rho0 = w.c.rest_density;
        const double beta = 2.0 * (dt * m / rho0) * (dt * m / rho0);
        int full = 0;
        // The paper's factor 2 in beta is a relaxation of 1/2, lowered where the support needs it (jacobi_bound.h).
        const double relax = relaxation_(0.5f, w.c.kernel.type(), w.def.fluid.kernel.support_ratio);
        const float delta = static_cast<float>(2.0 * relax / (beta * prototype_gradient_sum(w, full)));
        const uint32_t min_neighbors = static_cast<uint32_t>(std::ceil(kSurfaceNeighbors * full));
        std::vector<Vec<D>>& a = w.fluid.a;
        const std::vector<float>& rho = w.fluid.rho;
        std::vector<float>& p = w.fluid.p;
        std::vector<float>& steady = w.attribute(steady_);
        std::vector<float>& steady_start = w.attribute(steady_start_);
        // Warm start of the steady pressure, in full, or with the last step's increment scaled by at most
        // last dt / this dt after a remainder step, one shortened to under half the allowed step to land on an
        // output time (see the header comment).
        const float warm = last_dt_ > 0.0f && last_landed_ ? std::min(last_dt_ / fdt, 1.0f) : 1.0f;
        last_landed_ = dt < kRemainderStep * std::min(dt_free, dt_limit_.limit());
        // Share of the present density error rho_i - rho0 this step corrects: dt / dt_free (see the header).
        const float fraction = static_cast<float>(std::min(1.0, dt / dt_free));

        // Non-pressure accelerations, boundary gradient sums, free-surface flags, the steady pressure's warm
        // start, and the pressure accelerations and predicted velocities of the starting pressures.
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                Vec<D> bg{}, hydro{};
                const Vec<D> xi = w.fluid.x[i];
                const float pi = std::max(p[i], 0.0f);  // the last step's pressure
                neighbors_.for_boundary(i, [&](uint32_t k, const Vec<D>& g) {
                    bg += g * w.boundary.volume[k];
                    // Hydrostatic part of the wall pressure, p_b - p_i = rho0 g . (x_b - x_i), with p_b >= 0
                    // (see the header comment).
                    const float dp = std::max(rho0 * dot(w.c.gravity, w.boundary.x[k] - xi), -pi);
                    hydro += g * (w.boundary.volume[k] * dp);
                });
                if (corrected_) hydro = gradient_correction_.apply(i, hydro);
                a_np_[i] = a[i] - hydro * (1.0f / rho0);
                boundary_grad_[i] = bg;
                surface_[i] = neighbors_.count(i) < min_neighbors ? 1 : 0;
                const float warmed = steady_start[i] + warm * (steady[i] - steady_start[i]);
                steady[i] = surface_[i] ? 0.0f : warmed;
                steady_start[i] = steady[i];
                p[i] = steady[i];
            }
        });
        pressure_accelerations(w, fdt);

        const SolverDef& s = w.def.solver;
        const int max_iterations = std::max(1, s.max_iterations);
        double unused = 0.0;
        // 1. Steady pressure: p_s such that the predicted velocities are divergence-free, rho*_i - rho_i = 0
        //    (free-surface particles keep p_s = 0).
        const int steady_iterations = correct(
            w, steady, nullptr, fdt, delta, kSteadyTolerance * s.max_density_error, 1, max_iterations,
            [&](size_t i, float rate) { return surface_[i] ? kNoSource : fdt * rate; }, unused);
        const bool steady_converged = converged_;
        // 2. Density correction: p = p_s + p_c with p_c from zero (the paper's start), such that rho*_i = rho0.
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) correction_[i] = 0.0f;
        });
        double reached = 0.0;
        const int min_iterations = std::max(0, s.min_iterations);
        const int iterations = correct(
            w, correction_, &steady, fdt, delta, s.max_density_error, min_iterations, std::max(min_iterations, s.max_iterations),
            [&](size_t i, float rate) { return fraction * (start_density(rho[i], rho0) - rho0) + fdt * rate; }, reached);
        dt_limit_.record(s, dt, steady_converged && converged_, iterations);
        last_dt_ = fdt;
        this->report_ = SolverReport{iterations, steady_iterations, reached};
        return integrate_step(w, dt);
    }

private:
    static constexpr float kNoSource = -3.0e38f;  // marks a particle whose pressure part is held at zero
    JacobiRelaxation<D> relaxation_;

    // The paper's prediction-correction loop on one part q of the pressure, p_i = base_i + q_i
    // (base = nullptr: p = q): from the predicted velocities of the present p (v_pred_), the predicted density
    // change of each particle, err_i = source(i, Drho_i/Dt) (kg/m^3), then q_i <- max(0, q_i + delta err_i)
    // and the accelerations of the new p, until the mean complementarity residual (|err_i| / rho0 where
    // q_i > 0, max(0, err_i) / rho0 where q_i = 0) is <= tolerance and at least min_iterations were done,
    // or max_iterations. `reached` returns the mean compression max(0, err_i) / rho0 of the last check.
    template <class Source>
    int correct(World<D>& w, std::vector<float>& q, const std::vector<float>* base, float dt, float delta, double tolerance,
                int min_iterations, int max_iterations, Source&& source, double& reached) {
        const size_t n = w.owned_count();
        const float m = w.c.mass, rho0 = w.c.rest_density, inv_rho0 = 1.0f / rho0;
        std::vector<float>& p = w.fluid.p;
        int iterations = 0;
        converged_ = false;
        while (iterations < max_iterations) {
            parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
                double es = 0.0, rs = 0.0;
                for (size_t i = b; i < e; ++i) {
                    const Vec<D> vi = v_pred_[i];
                    float div = 0.0f;
                    neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) { div += dot(vi - v_pred_[j], g); });
                    const float err = source(i, m * div + rho0 * dot(vi, boundary_grad_[i]));
                    if (err == kNoSource) {
                        q[i] = 0.0f;
                    } else {
                        const float compression = std::max(0.0f, err * inv_rho0);
                        es += compression;
                        rs += q[i] > 0.0f ? std::fabs(err * inv_rho0) : compression;
                        q[i] = std::max(0.0f, q[i] + delta * err);
                    }
                    p[i] = base ? (*base)[i] + q[i] : q[i];
                }
                err_sum_[b / kGrain] = es;
                residual_sum_[b / kGrain] = rs;
            });
            double residual = 0.0;
            reached = global_chunk_means(w.comm, err_sum_, residual_sum_, n, residual);
            ++iterations;
            pressure_accelerations(w, dt);
            converged_ = residual <= tolerance;
            if (converged_ && iterations >= min_iterations) break;
        }
        return iterations;
    }

    // a_i = a_i^np + a_i^p (the core's pressure force, from the cached gradients) and v*_i = v_i + dt a_i;
    // with solver.pressure_gradient = "corrected", 0.5 (L_i + L_j) grad W_ij and L_i for the walls
    // (gradient_correction_bonet1999.h). Distributed: the ghosts' p before, their v* after (the next
    // update reads it).
    void pressure_accelerations(World<D>& w, float dt) {
        const float m = w.c.mass, rho0 = w.c.rest_density, inv_rho0_2 = 1.0f / (rho0 * rho0);
        std::vector<float>& p = w.fluid.p;
        exchange_ghosts(w.halo(), p);
        parallel_for(*w.jobs, w.owned_count(), kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const float pi_term = p[i] * inv_rho0_2;
                Vec<D> ai{};
                if (corrected_) {
                    // S = sum_j s_ij grad W_ij and S_L = sum_j s_ij L_j grad W_ij, four pairs at a time
                    f32x4 acc[D] = {}, acc_l[D] = {};
                    const f32x4 pi4 = splat4(pi_term), scale = splat4(inv_rho0_2);
                    neighbors_.for_fluid4(i, [&](const uint32_t* j, const f32x4 (&g)[D]) {
                        const f32x4 sij = pi4 + gather4(p.data(), j) * scale;
                        f32x4 lg[D];
                        gradient_correction_.apply4(j, g, lg);
                        for (int d = 0; d < D; ++d) {
                            acc[d] += g[d] * sij;
                            acc_l[d] += lg[d] * sij;
                        }
                    });
                    Vec<D> sum_s{}, sum_l{};
                    for (int d = 0; d < D; ++d) {
                        sum_s[d] = sum4(acc[d]);
                        sum_l[d] = sum4(acc_l[d]);
                    }
                    const Vec<D> wall = boundary_grad_[i] * (rho0 * kGamma * pi_term);
                    ai = gradient_correction_.pair_form(i, sum_s * m, sum_l * m, wall) * -1.0f;
                } else {
                    neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) { ai -= g * (m * (pi_term + p[j] * inv_rho0_2)); });
                    ai -= boundary_grad_[i] * (rho0 * kGamma * pi_term);
                }
                w.fluid.a[i] = a_np_[i] + ai;
                v_pred_[i] = w.fluid.v[i] + w.fluid.a[i] * dt;
            }
        });
        exchange_ghosts(w.halo(), v_pred_);
    }

protected:
    void carried_scalars(CarriedState& s) override {
        s.scalar("pcisph.last_dt", last_dt_);
        s.scalar("pcisph.converged", converged_);
        s.scalar("pcisph.last_landed", last_landed_);
        dt_limit_.carried_state(s, "pcisph.dt_limit.");
    }

public:
    size_t memory_bytes() const override {
        return neighbors_.memory_bytes() +
               vector_bytes(a_np_, v_pred_, boundary_grad_, surface_, correction_, err_sum_, residual_sum_);
    }

private:
    size_t steady_;        // World attribute: the steady pressure p_s of the last step (Pa), for the warm start
    size_t steady_start_;  // World attribute: p_s's warm start in the last step (Pa)
    GradientCorrection<D> gradient_correction_;  // L_i, with solver.pressure_gradient = "corrected"
    bool corrected_ = false;
    NeighborList<D> neighbors_;
    std::vector<Vec<D>> a_np_, v_pred_, boundary_grad_;  // boundary_grad_ = sum_b V_b grad W_ib
    std::vector<uint8_t> surface_;                      // 1: deficient neighbourhood (free surface)
    std::vector<float> correction_;                     // the density correction p_c of this step (Pa)
    std::vector<double> err_sum_, residual_sum_;
    float last_dt_ = 0.0f;  // dt of the last step (s), for the warm starts
    bool converged_ = true;  // the last correct() met its tolerance
    bool last_landed_ = false;  // the last step was shortened by dt_cap (to land on an output time)
    ConvergenceDtLimit dt_limit_;  // shortens the steps after solves that did not converge
};

template <int D>
std::unique_ptr<PressureSolver<D>> make(World<D>& w) { return std::make_unique<Pcisph<D>>(w); }

}  // namespace

/// Registry entry for the predictive-corrective incompressible solver.
SolverEntry pcisph_solver_entry() {
    return {"pcisph", "predictive-corrective incompressible SPH (Solenthaler & Pajarola 2009)", &make<2>, &make<3>};
}

}  // namespace rivulet
