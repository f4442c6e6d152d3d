// Implicit incompressible SPH: M. Ihmsen, J. Cornelis, B. Solenthaler, C. Horvath and M. Teschner (2014),
// "Implicit incompressible SPH", IEEE Transactions on Visualization and Computer Graphics 20(3), 426-435.
// Boundary terms in the boundary-aware form of Koschier, Bender, Solenthaler & Teschner (2019), "Smoothed
// particle hydrodynamics techniques for the physics based simulation of fluids and solids", Eurographics
// tutorial, section 3.3 (static Akinci boundary particles b with psi_b = rho0 V_b). The boundary particles
// carry pressures p_b of their own, extrapolated from the fluid in every Jacobi iteration (Band et al. 2018,
// "Pressure boundaries for implicit incompressible SPH", in the Shepard form of Adami et al. 2012, see
// boundaries/pressure_boundary_band2018.h), and the force is the pair force
// a_i -= psi_b (p_i + p_b) / rho_i^2 grad W_ib, used consistently in the solve and in the force (mirrored
// pressures, p_b = p_i, load the floor layer with twice one layer's pressure step).
//
// The pressure is split into a steady part kept from step to step and a density correction, after the
// divergence-free / constant-density split of J. Bender and D. Koschier (2017), "Divergence-free SPH for
// incompressible and viscous fluids", IEEE TVCG 23(3), 1193-1206, as pcisph_solenthaler2009.cpp arranges it;
// both parts are solved by the paper's relaxed Jacobi on the same a_ii / d_ii / d_ij operator.
//
// Per step (dt chosen first from the CFL condition dt <= cfl h / max(v_max, sqrt(|g| H)); see allowed_dt and
// hydrostatic_speed; the steady pressure starts hydrostatic, hydrostatic_start.h;
// dt_free: the step the CFL and common limits allow, dt < dt_free only for a step shortened to land on an
// output time, below):
//   rho_i      = sum_j m W_ij + sum_b psi_b W_ib
//   v_i^adv    = v_i + dt a_i^np                                            (gravity + viscosity)
//   d_ii       = -dt^2 (sum_j m / rho_i^2 grad W_ij + gamma sum_b psi_b / rho_i^2 grad W_ib)   (paper eq. 9,
//                gamma = 1: the particle's own share of the boundary pair force)
//   dt Drho_i  = dt (sum_j m (v_i^adv - v_j^adv) . grad W_ij + sum_b psi_b v_i^adv . grad W_ib)
//   a_ii       = sum_j m (d_ii - d_ji) . grad W_ij + sum_b psi_b d_ii . grad W_ib,
//                d_ji = -dt^2 m / rho_i^2 grad W_ji = dt^2 m / rho_i^2 grad W_ij             (eq. 12)
//   solve(rho^adv, floor, tolerance): relaxed Jacobi, omega = 0.5 (eq. 13), iteration l:
//     p_b^l    = max(0, (sum_f p_f^l W_bf + rho0 g . sum_f (x_b - x_f) W_bf) / sum_f W_bf)
//     S_i      = sum_j d_ij p_j^l + sum_b e_ib p_b^l = -dt^2 (sum_j m p_j^l / rho_j^2 grad W_ij
//                + sum_b psi_b p_b^l / rho_i^2 grad W_ib)           (p_b^l frozen within the sweep: a_ii
//                is that of the fluid unknowns; measured, counting the mirror's share in a_ii changes
//                a floor particle's a_ii by 0.2% only)
//     o_i      = sum_j m (S_i - d_jj p_j^l - (S_j - d_ji p_i^l)) . grad W_ij + sum_b psi_b S_i . grad W_ib
//     rho_i^l  = rho_i^adv + a_ii p_i^l + o_i                               (density the pressures give)
//     p_i^l+1  = max(floor_i, (1 - omega) p_i^l + omega (rho0 - rho_i^adv - o_i) / a_ii)
//   until the mean residual of the complementarity problem (|rho_i^l / rho0 - 1| where p_i^l > floor_i,
//   max(0, rho_i^l / rho0 - 1) where p_i^l = floor_i) is <= the tolerance and l >= the fewest iterations, or
//   l = solver.max_iterations. (A criterion on compression alone accepts a warm-started pressure that is too
//   high: the fluid it over-expands shows no compression, and the excess pressure launched particles in our
//   measurements.)
//   1. steady pressure p_s: solve(rho0 + dt Drho_i, floor 0, 0.1 x solver.max_density_error), at least one
//      iteration, from p_s of the last step in full, times min(1, dt_last / dt) after a remainder step (below;
//      kept in cell order with World::add_attribute); free-surface particles (fewer neighbours, fluid +
//      boundary, than 3/4 of a full rest lattice's: DFSPH's and PCISPH's test) are held at p_s = 0;
//   2. correction p = p_s + p_c, p_c >= 0 from zero: solve(rho0 + (dt / dt_free) (start_density(rho_i) - rho0)
//      + dt Drho_i, floor p_s, solver.max_density_error), at least solver.min_iterations. The iteration is
//      linear in p, so iterating on p with the floor p_s is the Jacobi iteration on p_c with the source
//      rho0 - rho^adv - A p_s. start_density() (pressure_solver.h) caps the present compression corrected in
//      one step at 1% of rho0, as DFSPH and PCISPH. The reported error is the mean compression
//      max(0, rho_i^l / rho0 - 1) of the correction, its iterations `iterations`, the steady solve's
//      `divergence_iterations`.
//   a_i = a_i^np + a_i^p with dt^2 a_i^p = d_ii p_i + S_i (p_b from the final p), then v += dt a,
//   x += dt v (symplectic Euler).
//
// With solver.pressure_gradient = "corrected" every pressure term (d_ii, d_ji, S_i and the force) uses
// 0.5 (L_i + L_j) grad W_ij and L_i for the walls (gradient_correction_bonet1999.h); the density rates (a_ii's
// and o_i's outer gradient, dt Drho_i) keep grad W_ij.
//
// Why the split and the 1% cap: a single warm-started pressure that removes the whole present error in one
// step blows up on a compressed start (pressure_wave_2d) and loses half the hydrostatic pressure every step
// in a tank at rest; measurements in docs/solvers.md.
//
// Chebyshev acceleration (Wang 2015, solvers/chebyshev_wang2015.h) of both solves' relaxed Jacobi iterates,
// solver.chebyshev_rho (0.95, DFSPH's): p_{k+1} = omega_{k+1} (p^_{k+1} - p_{k-1}) + p_{k-1}, p^ the update
// above before its floor, then max(floor_i, .), from a solve's fourth sweep on (its first three are plain, so a
// solve within three sweeps is the plain one to the bit; rho = 0 is the plain solver, bit for bit); a weighted
// sweep whose input iterate has a larger mean residual than the last sweep's restarts the weights (the
// choice of rho and of this guard: docs/solvers.md).
//
// Steps shortened to land on an output time (`rivulet run --every`, Simulation::advance_to, the web page's
// frames) correct only dt / dt_free of the present density error, and after a remainder step (one shorter
// than kRemainderStep, pressure_solver.h, times the allowed step min(dt_free, the convergence limit)) the
// increment it added to the steady pressure is scaled by min(1, dt_last / dt) in the next step's warm start
// (the steady load it started from is kept), as DFSPH and PCISPH do. The paper's step
// removes the whole present error in any dt, with a pressure ~ 1/dt^2 and a velocity of the error's
// displacement over dt; that pressure, warm-starting the next, full-length step, is then applied over a step
// up to hundreds of times longer.
// Only after a remainder step: the last two steps before an output time are even (landing_dt), and the
// 10% growth steps of the convergence limit are shorter too, and a scaling there would lose a share of the
// steady pressure each time. The correction pressure p_c starts from zero every step and has no warm start.
// Measurements: docs/solvers.md.
//
// Distributed (parallel/halo.h): every pass updates the owned particles. The ghosts' v_adv and d_ii are
// exchanged once per step (the a_ii and Jacobi passes read them), and in every sweep their p (read by the
// wall pressures and the S pass) and S (read by the Jacobi pass); a wall particle's p_b comes from the rank
// whose subdomain holds it, the only one that has all its fluid neighbours (PressureBoundary::update). The
// error and residual means are summed over the ranks in rank order, so every rank takes the same
// iterations, Chebyshev restarts and dt.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "boundaries/pressure_boundary_band2018.h"
#include "parallel/halo.h"
#include "solvers/chebyshev_wang2015.h"
#include "solvers/convergence_dt.h"
#include "solvers/gradient_correction_bonet1999.h"
#include "solvers/jacobi_bound.h"
#include "solvers/neighbor_list.h"
#include "solvers/pressure_solver.h"

namespace rivulet {

namespace {

constexpr float kOmega = 0.5f;      // Jacobi relaxation (Ihmsen et al. 2014, section 3.3); lower at large supports (jacobi_bound.h)
constexpr float kGamma = 1.0f;      // own-pressure share of the boundary pair force (the boundary's p_b is separate)
// A particle with fewer neighbours (fluid + boundary) than this share of a full rest lattice's sits at a free
// surface and gets no steady pressure (DFSPH's and PCISPH's test).
constexpr double kSurfaceNeighbors = 0.75;
// The steady solve stops at this share of solver.max_density_error (as PCISPH; see the header comment).
constexpr double kSteadyTolerance = 0.1;

template <int D>
class Iisph final : public PressureSolver<D> {
public:
    explicit Iisph(World<D>& w)
        : steady_(w.add_attribute("iisph.steady_pressure")), steady_start_(w.add_attribute("iisph.steady_start")) {
        // Neighbours (self excluded) of a particle in a full rest lattice at the scene spacing, for the
        // free-surface test of the steady solve (as PCISPH and DFSPH).
        int full = 0;
        for_each_rest_lattice_neighbor(w, [&](const Vec<D>&, float) { ++full; });
        min_neighbors_ = static_cast<uint32_t>(std::ceil(kSurfaceNeighbors * full));
    }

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
        d_ii_.resize(total);
        boundary_grad_.resize(total);
        v_adv_.resize(total);
        S_.resize(total);
        a_ii_.resize(total);
        drift_.resize(total);
        b_.resize(total);
        p_next_.resize(total);
        surface_.resize(total);
        err_sum_.resize(chunks);
        residual_sum_.resize(chunks);

        const float fdt = static_cast<float>(dt), dt2 = fdt * fdt;
        const float m = w.c.mass, rho0 = w.c.rest_density;
        const std::vector<Vec<D>>& v = w.fluid.v;
        std::vector<Vec<D>>& a = w.fluid.a;
        const std::vector<float>& rho = w.fluid.rho;
        const std::vector<float>& volume = w.boundary.volume;
        std::vector<float>& steady = w.attribute(steady_);
        std::vector<float>& steady_start = w.attribute(steady_start_);
        std::vector<float>& p = w.fluid.p;
        // Warm start of the steady pressure: in full, or with the last step's increment scaled by at most last
        // dt / this dt after a remainder step, one shortened to under half the allowed step to land on an
        // output time (see the header comment).
        const float warm_scale = last_dt_ > 0.0f && last_remainder_ ? std::min(1.0f, last_dt_ / fdt) : 1.0f;
        last_remainder_ = dt < kRemainderStep * std::min(dt_free, dt_limit_.limit());
        // Share of the present density error rho_i - rho0 this step corrects: dt / dt_free (a step shortened
        // to land on an output time corrects only its share; see the header comment).
        const float fraction = static_cast<float>(std::min(1.0, dt / dt_free));
        // d_ii and the advected velocity.
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                Vec<D> fluid_grad{}, boundary_grad{};
                neighbors_.for_boundary(i, [&](uint32_t k, const Vec<D>& g) { boundary_grad += g * volume[k]; });
                const float inv_rho2 = 1.0f / (rho[i] * rho[i]);
                if (corrected_) {  // sum_j 0.5 (L_i + L_j) grad W_ij and L_i for the walls
                    Vec<D> lj{};
                    neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) {
                        fluid_grad += g;
                        lj += gradient_correction_.apply(j, g);
                    });
                    fluid_grad = gradient_correction_.pair_form(i, fluid_grad, lj);
                    d_ii_[i] = (fluid_grad * m + gradient_correction_.apply(i, boundary_grad) * (kGamma * rho0)) * (-dt2 * inv_rho2);
                } else {
                    neighbors_.for_fluid(i, [&](uint32_t, const Vec<D>& g) { fluid_grad += g; });
                    d_ii_[i] = (fluid_grad * m + boundary_grad * (kGamma * rho0)) * (-dt2 * inv_rho2);
                }
                boundary_grad_[i] = boundary_grad;
                v_adv_[i] = v[i] + a[i] * fdt;
            }
        });
        exchange_ghosts(w.halo(), v_adv_);
        exchange_ghosts(w.halo(), d_ii_);
        // Predicted density change dt Drho_i of the advected velocities, diagonal a_ii, free-surface flags, the
        // steady pressure's warm start.
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const Vec<D> vi = v_adv_[i], dii = d_ii_[i];
                const float dji_scale = dt2 * m / (rho[i] * rho[i]);
                float div = 0.0f, aii = 0.0f;
                neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) {
                    div += m * dot(vi - v_adv_[j], g);
                    aii += m * dot(dii - pressure_gradient(i, j, g) * dji_scale, g);
                });
                // Static boundary: sum_b psi_b x . grad W_ib = rho0 x . sum_b V_b grad W_ib.
                div += rho0 * dot(vi, boundary_grad_[i]);
                aii += rho0 * dot(dii, boundary_grad_[i]);
                drift_[i] = fdt * div;
                a_ii_[i] = aii;
                surface_[i] = neighbors_.count(i) < min_neighbors_ ? 1 : 0;
                // 1. steady pressure: rho_adv = rho0 + dt Drho (the predicted change only), free surface held at 0.
                b_[i] = -drift_[i];
                p[i] = surface_[i] ? 0.0f : steady_start[i] + warm_scale * (steady[i] - steady_start[i]);
                steady_start[i] = p[i];
            }
        });
        exchange_ghosts(w.halo(), p);

        boundary_pressure_.build(w);
        const SolverDef& s = w.def.solver;
        double unused = 0.0;
        const int steady_iterations =
            solve(w, fdt, nullptr, kSteadyTolerance * s.max_density_error, 1, std::max(1, s.max_iterations), unused);
        const bool steady_converged = converged_;
        // 2. density correction on top of it: rho_adv = rho0 + (dt / dt_free) (start_density(rho_i) - rho0) + dt Drho,
        //    p = p_s + p_c with p_c >= 0 from zero (the Jacobi iteration is linear in p, so it runs on the sum).
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                steady[i] = p[i];
                b_[i] = -(fraction * (start_density(rho[i], rho0) - rho0) + drift_[i]);
            }
        });
        double reached = 0.0;
        const int min_iterations = std::max(0, s.min_iterations);
        const int iterations =
            solve(w, fdt, &steady, s.max_density_error, min_iterations, std::max(min_iterations, s.max_iterations), reached);
        dt_limit_.record(s, dt, steady_converged && converged_, iterations);

        // Pressure accelerations (from the cached gradients).
        boundary_pressure_.update(p, w.halo());
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const float inv_rho2 = 1.0f / (rho[i] * rho[i]);
                const float pi_term = p[i] * inv_rho2;
                Vec<D> ai{};
                if (corrected_) {
                    Vec<D> wall{};
                    neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) {
                        ai -= pressure_gradient(i, j, g) * (m * (pi_term + p[j] / (rho[j] * rho[j])));
                    });
                    neighbors_.for_boundary(i, [&](uint32_t k, const Vec<D>& g) {
                        wall -= g * (rho0 * volume[k] * boundary_pressure_.pressure(k) * inv_rho2);
                    });
                    wall -= boundary_grad_[i] * (rho0 * kGamma * pi_term);
                    a[i] += ai + gradient_correction_.apply(i, wall);
                    continue;
                }
                neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) {
                    ai -= g * (m * (pi_term + p[j] / (rho[j] * rho[j])));
                });
                neighbors_.for_boundary(i, [&](uint32_t k, const Vec<D>& g) {
                    ai -= g * (rho0 * volume[k] * boundary_pressure_.pressure(k) * inv_rho2);
                });
                a[i] += ai - boundary_grad_[i] * (rho0 * kGamma * pi_term);
            }
        });
        last_dt_ = fdt;
        this->report_ = SolverReport{iterations, steady_iterations, reached};
        return integrate_step(w, dt);
    }

    size_t memory_bytes() const override {
        return neighbors_.memory_bytes() + boundary_pressure_.memory_bytes() +
               vector_bytes(d_ii_, v_adv_, S_, boundary_grad_, a_ii_, drift_, b_, p_next_, surface_, err_sum_,
                            residual_sum_);
    }

protected:
    void carried_scalars(CarriedState& s) override {
        s.scalar("iisph.last_dt", last_dt_);
        s.scalar("iisph.last_remainder", last_remainder_);
        s.scalar("iisph.converged", converged_);
        dt_limit_.carried_state(s, "iisph.dt_limit.");
    }

private:
    // Relaxed Jacobi (paper eq. 13) on the pressure p = w.fluid.p for the source b_ = rho0 - rho_adv, with
    // p_i >= floor_i (floor = nullptr: the steady solve, floor 0 and free-surface particles held at 0; else the
    // correction on top of the steady pressure, floor = p_s), until the mean complementarity residual
    // (|rho_i^l / rho0 - 1| where p_i > floor_i, max(0, rho_i^l / rho0 - 1) where p_i = floor_i) is <= tolerance
    // and at least min_iterations were done, or max_iterations. `reached` returns the mean compression
    // max(0, rho_i^l / rho0 - 1) of the last sweep.
    int solve(World<D>& w, float fdt, const std::vector<float>* floor, double tolerance, int min_iterations,
              int max_iterations, double& reached) {
        const size_t n = w.owned_count();
        const float dt2 = fdt * fdt;
        const float m = w.c.mass, rho0 = w.c.rest_density, inv_rho0 = 1.0f / rho0;
        const float relax = relaxation_(kOmega, w.c.kernel.type(), w.def.fluid.kernel.support_ratio);
        const std::vector<float>& rho = w.fluid.rho;
        const std::vector<float>& volume = w.boundary.volume;
        std::vector<float>& p = w.fluid.p;
        // Chebyshev acceleration (chebyshev_wang2015.h): p_{k+1} = omega (p^_{k+1} - p_{k-1}) + p_{k-1}, then the
        // floor, p^ the relaxed Jacobi update. p_next_ holds p_{k-1} at the start of a sweep (the swap below) from
        // the solve's second sweep on; the weights are 1 for its first kDelay sweeps, so it is never read stale.
        cheb_.set_rho(w.def.solver.chebyshev_rho);
        cheb_.restart();
        double last_residual = 0.0;  // the mean residual of the last sweep's input
        int iterations = 0;
        converged_ = false;
        while (iterations < max_iterations) {
            const float omega = cheb_.next();
            const bool weighted = omega != 1.0f;
            // S_i = sum_j d_ij p_j + the boundary pressures' share, -dt^2 rho0 / rho_i^2 sum_b V_b p_b grad W_ib.
            boundary_pressure_.update(p, w.halo());
            parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
                for (size_t i = b; i < e; ++i) {
                    Vec<D> sum{}, bsum{};
                    neighbors_.for_boundary(i, [&](uint32_t k, const Vec<D>& g) {
                        bsum += g * (volume[k] * boundary_pressure_.pressure(k));
                    });
                    if (corrected_) {
                        Vec<D> lj{};
                        neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) {
                            const float pj = p[j] / (rho[j] * rho[j]);
                            sum += g * pj;
                            lj += gradient_correction_.apply(j, g) * pj;
                        });
                        sum = gradient_correction_.pair_form(i, sum, lj);
                        bsum = gradient_correction_.apply(i, bsum);
                    } else {
                        neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) { sum += g * (p[j] / (rho[j] * rho[j])); });
                    }
                    S_[i] = sum * (-dt2 * m) + bsum * (-dt2 * rho0 / (rho[i] * rho[i]));
                }
            });
            exchange_ghosts(w.halo(), S_);
            // Jacobi update into p_next, residual per chunk.
            parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
                double es = 0.0, rs = 0.0;
                for (size_t i = b; i < e; ++i) {
                    if (!floor && surface_[i]) {
                        p_next_[i] = 0.0f;
                        continue;
                    }
                    const Vec<D> Si = S_[i];
                    const float pi = p[i];
                    const float dji_scale = dt2 * m / (rho[i] * rho[i]);
                    float o = 0.0f;
                    neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) {
                        // S_i - d_jj p_j - (S_j - d_ji p_i), with d_ji = dji_scale g.
                        const Vec<D> t = Si - d_ii_[j] * p[j] - S_[j] + pressure_gradient(i, j, g) * (dji_scale * pi);
                        o += m * dot(t, g);
                    });
                    o += rho0 * dot(Si, boundary_grad_[i]);
                    const float aii = a_ii_[i];
                    const float lo = floor ? (*floor)[i] : 0.0f;
                    const float rho_l = rho0 - b_[i] + aii * pi + o;
                    const float compression = std::max(0.0f, rho_l * inv_rho0 - 1.0f);
                    es += compression;
                    rs += pi > lo ? std::fabs(rho_l * inv_rho0 - 1.0f) : compression;
                    if (std::fabs(aii) > 1e-30f) {
                        float raised = (1.0f - relax) * pi + relax * (b_[i] - o) / aii;
                        if (weighted) raised = omega * (raised - p_next_[i]) + p_next_[i];  // p_next_[i] = p_{k-1}
                        p_next_[i] = std::max(lo, raised);
                    } else {
                        p_next_[i] = lo;
                    }
                }
                err_sum_[b / kGrain] = es;
                residual_sum_[b / kGrain] = rs;
            });
            p.swap(p_next_);
            exchange_ghosts(w.halo(), p);
            double residual = 0.0;
            reached = global_chunk_means(w.comm, err_sum_, residual_sum_, n, residual);
            ++iterations;
            converged_ = residual <= tolerance;
            if (converged_ && iterations >= min_iterations) break;
            // A weighted sweep whose input is worse than the last sweep's: rho overestimates the spectral radius
            // here, or the iteration stalls on its floors; the weights start over (kDelay plain sweeps and the
            // ramp). DFSPH's guard (worse than the solve's first) is weaker: see the file comment.
            if (weighted && residual > last_residual) cheb_.restart();
            last_residual = residual;
        }
        return iterations;
    }

    size_t steady_;             // World attribute: the steady pressure p_s of the last step (Pa), for the warm start
    size_t steady_start_;       // World attribute: p_s's warm start in the last step (Pa)
    uint32_t min_neighbors_ = 0;  // fewer neighbours (fluid + boundary) than this: free surface, p_s = 0
    float last_dt_ = 0.0f;      // the last step (s), 0 before the first
    bool last_remainder_ = false;  // the last step was a remainder step (kRemainderStep, pressure_solver.h)
    bool converged_ = true;     // the last solve() met its tolerance
    ConvergenceDtLimit dt_limit_;  // shortens the steps after solves that did not converge
    ChebyshevWang2015 cheb_;    // the weights of the Chebyshev acceleration (solver.chebyshev_rho)
    // The gradient of the pressure force for pair (i, j): grad W_ij, or 0.5 (L_i + L_j) grad W_ij with
    // solver.pressure_gradient = "corrected" (gradient_correction_bonet1999.h).
    Vec<D> pressure_gradient(size_t i, uint32_t j, const Vec<D>& g) const {
        if (!corrected_) return g;
        return (gradient_correction_.apply(i, g) + gradient_correction_.apply(j, g)) * 0.5f;
    }

    GradientCorrection<D> gradient_correction_;  // L_i, with solver.pressure_gradient = "corrected"
    bool corrected_ = false;
    NeighborList<D> neighbors_;
    JacobiRelaxation<D> relaxation_;
    PressureBoundary<D> boundary_pressure_;
    std::vector<Vec<D>> d_ii_, v_adv_, S_, boundary_grad_;  // boundary_grad_ = sum_b V_b grad W_ib
    std::vector<float> a_ii_, drift_, b_, p_next_;         // drift_ = dt Drho_i of the advected velocities
    std::vector<uint8_t> surface_;                         // 1: deficient neighbourhood (free surface)
    std::vector<double> err_sum_, residual_sum_;
};

template <int D>
std::unique_ptr<PressureSolver<D>> make(World<D>& w) { return std::make_unique<Iisph<D>>(w); }

}  // namespace

/// Registry entry for the implicit incompressible solver.
SolverEntry iisph_solver_entry() {
    return {"iisph", "implicit incompressible SPH, relaxed Jacobi on the pressure Poisson equation (Ihmsen et al. 2014)",
            &make<2>, &make<3>};
}

}  // namespace rivulet
