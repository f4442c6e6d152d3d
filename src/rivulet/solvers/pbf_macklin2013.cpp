// Position based fluids: M. Macklin & M. Mueller (2013), "Position based fluids", ACM Transactions on
// Graphics 32(4), 104 (SIGGRAPH), Algorithm 1.
//
// One step:
//   1. rho_i at the current positions, non-pressure accelerations a_i (gravity, the scene's viscosity,
//      surface tension, the user force, the walls' hydrostatic pressure), dt from the CFL condition on
//      particle speed.
//   2. Prediction: v_i += dt a_i, x*_i = x_i + dt v_i; re-sort and list the neighbours at x*.
//   3. Solver iterations until the mean complementarity residual (below) is at most
//      solver.max_density_error (between solver.min_iterations and solver.max_iterations):
//          C_i = rho_i / rho0 - 1                                                    (eq. 1)
//          lambda_i <- min(lambda_i - omega C_i / (sum_k |grad_k C_i|^2 + eps), 0)    (eq. 9, 11)
//          dx_i = 1/rho0 [ sum_j m (dl_i + dl_j) grad W_ij + sum_b rho0 V_b 2 dl_i grad W_ib ]  (eq. 12)
//          x*_i += dx_i,   dl = the change of lambda in this iteration
//   4. v_i = (x*_i - x_i) / dt, then vorticity confinement (eq. 15, 16)
//          omega_i = sum_j V_j (v_i - v_j) x grad W_ij,  eta_i = grad |omega|_i,  N = eta / |eta|,
//          v_i += dt eps_v (N x omega_i),  eps_v = solver.pbf.vorticity_confinement (m/s),
//      and XSPH viscosity (eq. 17), v_i += c sum_j V_j (v_j - v_i) W_ij, with c = fluid.viscosity.xsph
//      (the paper uses 0.01; 0 turns it off). x_i = x*_i.
//
// Choices where the paper leaves the scale open or where Rivulet's conventions differ, each measured on
// the hydrostatic tank (40 x 40 particles, solver.max_density_error 1%) and the 2D dam break of the tests:
// - Kernel: the scene's kernel for W and grad W (the paper uses poly6 and spiky); the paper's h is the
//   support radius, Rivulet's H.
// - Units: lambda has the unit of C / |grad C|^2, m^D, so the paper's dimensionless
//   eps only makes sense in its own length unit. Here eps = 0.01 S0 with S0 = sum_j |m grad W_ij / rho0|^2
//   of a particle in the rest lattice (1% constraint force mixing in the bulk, and a finite lambda for
//   isolated particles).
// - Projected, relaxed Jacobi on the accumulated multiplier instead of the paper's lambda from scratch in
//   every iteration: lambda_i is the sum of the iteration's increments, kept <= 0 (the fluid pushes, never
//   pulls), so a region that an iteration pushed too far apart (C_i < 0 under lambda_i < 0) is pulled back,
//   and the solver stops on the complementarity residual, mean(|C_i| where lambda_i < 0, max(C_i, 0) where
//   lambda_i = 0), not on the compression alone. The reported error is mean(max(C_i, 0)). omega = 0.5: at
//   omega = 1 the signed iteration blew the tank up; the paper's one-sided lambda = -max(C, 0) / (...)
//   left the Jacobi overshoot in the velocities, so the pressure of a tank at rest swung between 0.25 and
//   2 times hydrostatic from step to step (the iteration count alternating between 2 and 16).
// - No artificial pressure s_corr (eq. 13). With lambda <= 0 there is no tension, hence no tensile
//   instability for it to cure, and it is not a small term: applied in every iteration it is a pressure
//   that grows with the iteration count (the tank's pressure 10% of rho0 g H low at 100 iterations), and
//   applied once per step it still put the tank's pressure 7% of rho0 g H above hydrostatic; the dam breaks
//   and the obstacle case show no clumping without it.
// - No warm start: lambda is a position correction, so re-applying last step's (in full or in half) re-
//   applies the impulse that stopped last step's motion and made the tank bounce (mean vertical speed up to
//   0.35 m/s with the full multiplier).
// - Neighbours are listed once per step at the predicted positions (distances and kernels are recomputed
//   from the current positions in every iteration); a pair that enters the support during the iterations
//   is seen from the next step on, as in the other iterative solvers, whose lists are fixed per step.
// - Boundaries are Akinci et al. (2012) particles: rho0 V_b W_ib in the density, rho0 V_b grad W_ib in
//   grad_i C_i, and the mirrored lambda (lambda_b = lambda_i, hence 2 lambda_i) in the correction, the
//   position-level form of the pressure mirroring of the other solvers. The consistent diagonal is
//   |grad_k C_i|^2 -> (g_f + 2 g_b) . (g_f + g_b) / rho0^2 for k = i. The hydrostatic part of the wall
//   pressure, p_b - p_i = rho0 g . (x_b - x_i) where positive, enters as an acceleration in step 1, as in
//   dfsph_bender2015.cpp.
// - Pressure: the correction is the symplectic step of the SPH pressure force, dx_i = -dt^2 sum_j m
//   (p_i / rho_i^2 + p_j / rho_j^2) grad W_ij, so p_i = -rho_i^2 lambda_i / (rho0 dt^2) with the step's
//   accumulated lambda_i.
//
// Distributed (parallel/halo.h): every pass updates the owned particles. The second sort, at the predicted
// positions, migrates and sends the ghosts their predicted x and v; in every iteration the ghosts' multiplier
// increments (read by the correction) and, after it, their positions (read by the next evaluation) are
// exchanged; before vorticity confinement and XSPH their densities and velocities, and the vorticities
// before the eta pass. The compression and residual means are summed over the ranks in rank order, so every
// rank takes the same iterations. The last two passes query the grid at the corrected positions: a pair that
// only the iterations brought within H across a cut, beyond the ghosts sent at the predicted positions, is
// not seen there (one process sees it).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "parallel/communicator.h"
#include "parallel/halo.h"
#include "solvers/jacobi_bound.h"
#include "solvers/pressure_solver.h"

namespace rivulet {

namespace {

constexpr float kCfm = 0.01f;           // eps / S0 (constraint force mixing)
constexpr float kRelaxation = 0.5f;     // Jacobi relaxation omega of the multiplier update; lower at large supports (jacobi_bound.h)

template <int D>
class Pbf final : public PressureSolver<D> {
public:
    StepResult step(World<D>& w, double dt_cap) override {
        w.sort_particles();
        w.compute_density();
        double avg = 0.0;
        const std::string blew_up = density_blowup(w, avg);
        if (!blew_up.empty()) {
            return step_failure(w, blew_up);
        }
        w.compute_non_pressure_accelerations();
        add_wall_hydrostatic(w);
        const std::string bad = w.check_accelerations();
        if (!bad.empty()) return step_failure(w, bad);
        const double dt = landing_dt(allowed_dt(w, 0.0), dt_cap);
        if (dt < w.def.solver.dt_min) {
            char msg[160];
            std::snprintf(msg, sizeof msg, "time step %.3g s fell below solver.dt_min = %.3g s", dt, w.def.solver.dt_min);
            return step_failure(w, msg);
        }
        const float fdt = static_cast<float>(dt);

        // Prediction, then neighbours at the predicted positions (the ghosts' from their owners).
        parallel_for(*w.jobs, w.owned_count(), 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                w.fluid.v[i] += w.fluid.a[i] * fdt;
                w.fluid.x[i] += w.fluid.v[i] * fdt;
            }
        });
        w.sort_particles();
        // Per-particle arrays for all fluid particles (owned and ghosts), passes over the owned ones.
        const size_t n = w.owned_count();
        resize(w.fluid.size(), n);
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                x_pred_[i] = w.fluid.x[i];
                v_pred_[i] = w.fluid.v[i];
                lambda_[i] = 0.0f;
            }
        });
        build_lists(w);

        set_constants(w);
        const int min_iterations = std::max(0, w.def.solver.min_iterations);
        const int max_iterations = std::max(min_iterations, w.def.solver.max_iterations);
        const double tolerance = w.def.solver.max_density_error;
        int it = 0;
        double residual = 0.0;
        double error = evaluate(w, residual);
        while (it < max_iterations && (it < min_iterations || residual > tolerance)) {
            correct(w, fdt);
            error = evaluate(w, residual);
            ++it;
        }
        // The last evaluation's increment was not applied: take it back.
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) lambda_[i] -= increment_[i];
        });
        vorticity_and_xsph(w, fdt);

        const float p_scale = -1.0f / (w.c.rest_density * fdt * fdt);
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) w.fluid.p[i] = p_scale * w.fluid.rho[i] * w.fluid.rho[i] * lambda_[i];
        });
        this->report_ = SolverReport{it, 0, error};

        const std::string escaped = w.check_positions();
        if (!escaped.empty()) {
            // Back to the state at the start of the step (in the new particle order).
            parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
                for (size_t i = b; i < e; ++i) {
                    w.fluid.x[i] = x_pred_[i] - v_pred_[i] * fdt;
                    w.fluid.v[i] = v_pred_[i] - w.fluid.a[i] * fdt;
                }
            });
            return step_failure(w, escaped);
        }
        return advance_clock(w, dt);
    }

private:
    // Arrays read at neighbours for all `total` fluid particles, the others for the `owned` ones.
    void resize(size_t total, size_t owned) {
        lambda_.resize(owned);
        increment_.resize(total);
        fluid_end_.resize(owned);
        boundary_end_.resize(owned);
        lists_.resize(chunk_count(owned, kGrain));
        dx_.resize(owned);
        x_pred_.resize(owned);
        v_pred_.resize(owned);
        omega_.resize(total);
        partial_.resize(chunk_count(owned, kGrain));
        partial_res_.resize(chunk_count(owned, kGrain));
    }

    // Fluid (self included) and boundary neighbours of every owned particle at the current positions, per
    // kGrain chunk (one parallel pass, no atomics; buffers keep their capacity from step to step).
    void build_lists(const World<D>& w) {
        parallel_for(*w.jobs, w.owned_count(), kGrain, [&](size_t b, size_t e) {
            Lists& l = lists_[b / kGrain];
            l.fluid.clear();
            l.boundary.clear();
            for (size_t i = b; i < e; ++i) {
                w.for_each_fluid_neighbor(w.fluid.x[i], [&](uint32_t j, const Vec<D>&, float) { l.fluid.push_back(j); });
                fluid_end_[i] = static_cast<uint32_t>(l.fluid.size());
                w.for_each_boundary_neighbor(w.fluid.x[i], [&](uint32_t k, const Vec<D>&, float) { l.boundary.push_back(k); });
                boundary_end_[i] = static_cast<uint32_t>(l.boundary.size());
            }
        });
    }

    // f(j, x_i - x_j, r^2) for the listed fluid neighbours j of i still within the support.
    template <class F>
    void for_listed_fluid(const World<D>& w, size_t i, F&& f) const {
        for_listed(lists_[i / kGrain].fluid, fluid_end_, w.fluid.x.data(), w, i, f);
    }

    // f(b, x_i - x_b, r^2) for the listed boundary neighbours b of i still within the support.
    template <class F>
    void for_listed_boundary(const World<D>& w, size_t i, F&& f) const {
        for_listed(lists_[i / kGrain].boundary, boundary_end_, w.boundary.x.data(), w, i, f);
    }

    // f(j, x_i - x_j, r^2) for the entries of particle i in one chunk's index list (ends: end of each
    // particle's entries) whose position xs[j] is still within the support of x_i.
    template <class F>
    static void for_listed(const std::vector<uint32_t>& list, const std::vector<uint32_t>& ends, const Vec<D>* xs,
                           const World<D>& w, size_t i, F&& f) {
        const float H2 = w.c.H * w.c.H;
        const Vec<D> xi = w.fluid.x[i];
        for (uint32_t k = i % kGrain == 0 ? 0u : ends[i - 1], end = ends[i]; k < end; ++k) {
            const uint32_t j = list[k];
            const Vec<D> xij = xi - xs[j];
            const float r2 = length_squared(xij);
            if (r2 < H2) f(j, xij, r2);
        }
    }

    // S0, eps and the vorticity strength for the current constants.
    void set_constants(const World<D>& w) {
        const Kernel<D>& W = w.c.kernel;
        const float m = w.c.mass, rho0 = w.c.rest_density;
        float s0 = 0.0f;
        for_each_rest_lattice_neighbor(w, [&](const Vec<D>& xij, float r) { s0 += length_squared(W.gradient(xij, r) * (m / rho0)); });
        s0_ = s0;
        eps_ = kCfm * s0;
        vorticity_ = static_cast<float>(w.def.solver.pbf.vorticity_confinement);
    }

    // a_i += -(rho0 / rho_i^2) sum_b V_b max(rho0 g . (x_b - x_i), 0) grad W_ib: the wall's hydrostatic
    // pressure in excess of the mirrored one.
    void add_wall_hydrostatic(World<D>& w) {
        const Kernel<D>& W = w.c.kernel;
        const float rho0 = w.c.rest_density;
        if (length_squared(w.c.gravity) == 0.0f) return;
        parallel_for(*w.jobs, w.owned_count(), kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const Vec<D> xi = w.fluid.x[i];
                Vec<D> acc{};
                w.for_each_boundary_neighbor(xi, [&](uint32_t k, const Vec<D>& xik, float r2) {
                    if (r2 <= 0.0f) return;
                    const float dp = std::max(rho0 * dot(w.c.gravity, w.boundary.x[k] - xi), 0.0f);
                    if (dp > 0.0f) acc += W.gradient(xik, std::sqrt(r2)) * (w.boundary.volume[k] * dp);
                });
                const float rhoi = w.fluid.rho[i];
                w.fluid.a[i] -= acc * (rho0 / (rhoi * rhoi));
            }
        });
    }

    // rho_i at the current positions and the projected Jacobi update of the accumulated multiplier,
    //     lambda_i <- min(lambda_i - C_i / (sum_k |grad_k C_i|^2 + eps), 0),   C_i = rho_i / rho0 - 1,
    // with the increment kept in increment_ for the next correction. Returns the mean compression max(C_i, 0)
    // over all ranks; `residual` is the mean complementarity residual (|C_i| where lambda_i < 0 after the
    // update, max(C_i, 0) where lambda_i = 0).
    double evaluate(World<D>& w, double& residual) {
        const Kernel<D>& W = w.c.kernel;
        const float m = w.c.mass, rho0 = w.c.rest_density, inv_rho0 = 1.0f / rho0;
        const float relax = relaxation_(kRelaxation, W.type(), w.def.fluid.kernel.support_ratio);
        std::vector<float>& lambda = lambda_;
        const size_t n = w.owned_count();
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            double sum = 0.0, res = 0.0;
            for (size_t i = b; i < e; ++i) {
                float fluid_sum = 0.0f, boundary_sum = 0.0f, sq = 0.0f;
                Vec<D> gf{}, gb{};
                for_listed_fluid(w, i, [&](uint32_t, const Vec<D>& xij, float r2) {
                    const float r = std::sqrt(r2);
                    fluid_sum += W.value(r);
                    const Vec<D> g = W.gradient(xij, r) * (m * inv_rho0);
                    gf += g;
                    sq += length_squared(g);
                });
                for_listed_boundary(w, i, [&](uint32_t k, const Vec<D>& xik, float r2) {
                    const float r = std::sqrt(r2);
                    boundary_sum += w.boundary.volume[k] * W.value(r);
                    gb += W.gradient(xik, r) * w.boundary.volume[k];
                });
                const float rho = m * fluid_sum + rho0 * boundary_sum;
                w.fluid.rho[i] = rho;
                const float c = rho * inv_rho0 - 1.0f;
                const float denom = std::max(dot(gf + gb * 2.0f, gf + gb), 0.0f) + sq + eps_;
                const float target = std::min(lambda[i] - relax * c / denom, 0.0f);
                increment_[i] = target - lambda[i];
                lambda[i] = target;
                sum += std::max(c, 0.0f);
                res += target < 0.0f ? std::abs(c) : std::max(c, 0.0f);
            }
            partial_[b / kGrain] = sum;
            partial_res_[b / kGrain] = res;
        });
        return global_chunk_means(w.comm, partial_, partial_res_, n, residual);
    }

    // One Jacobi position correction with the multiplier increments in increment_ (the ghosts' first from
    // their owners); afterwards the ghosts' corrected positions.
    void correct(World<D>& w, float dt) {
        const Kernel<D>& W = w.c.kernel;
        const float m = w.c.mass, inv_rho0 = 1.0f / w.c.rest_density;
        const size_t n = w.owned_count();
        exchange_ghosts(w.halo(), increment_);
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const float li = increment_[i];
                Vec<D> d{};
                for_listed_fluid(w, i, [&](uint32_t j, const Vec<D>& xij, float r2) {
                    const float sum = li + increment_[j];
                    if (r2 > 0.0f && sum != 0.0f) d += W.gradient(xij, std::sqrt(r2)) * (m * inv_rho0 * sum);
                });
                if (li != 0.0f)
                    for_listed_boundary(w, i, [&](uint32_t k, const Vec<D>& xik, float r2) {
                        if (r2 > 0.0f) d += W.gradient(xik, std::sqrt(r2)) * (w.boundary.volume[k] * 2.0f * li);
                    });
                dx_[i] = d;
            }
        });
        const float inv_dt = 1.0f / dt;
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                w.fluid.x[i] += dx_[i];
                w.fluid.v[i] += dx_[i] * inv_dt;  // v = (x* - x) / dt, kept up to date
            }
        });
        exchange_ghosts(w.halo(), w.fluid.x);
    }

    void vorticity_and_xsph(World<D>& w, float dt) {
        const Kernel<D>& W = w.c.kernel;
        const float m = w.c.mass;
        const float c_xsph = static_cast<float>(w.def.fluid.viscosity.xsph);
        const bool vort = vorticity_ > 0.0f;
        if (!vort && c_xsph <= 0.0f) return;
        const size_t n = w.owned_count();
        exchange_ghosts(w.halo(), w.fluid.rho);
        exchange_ghosts(w.halo(), w.fluid.v);
        if (vort) {
            parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
                for (size_t i = b; i < e; ++i) {
                    const Vec<D> vi = w.fluid.v[i];
                    Vec<3> om{};
                    w.for_each_fluid_neighbor(w.fluid.x[i], [&](uint32_t j, const Vec<D>& xij, float r2) {
                        if (r2 <= 0.0f) return;
                        const Vec<D> g = W.gradient(xij, std::sqrt(r2)) * (m / w.fluid.rho[j]);
                        const Vec<D> dv = vi - w.fluid.v[j];
                        add_cross(om, dv, g);
                    });
                    omega_[i] = om;
                }
            });
            exchange_ghosts(w.halo(), omega_);
        }
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const Vec<D> vi = w.fluid.v[i];
                const float wi = length(omega_[i]);
                Vec<D> eta{}, smooth{};
                w.for_each_fluid_neighbor(w.fluid.x[i], [&](uint32_t j, const Vec<D>& xij, float r2) {
                    const float r = std::sqrt(r2);
                    const float vj = m / w.fluid.rho[j];
                    if (vort && r2 > 0.0f) eta += W.gradient(xij, r) * (vj * (length(omega_[j]) - wi));
                    if (c_xsph > 0.0f) smooth += (w.fluid.v[j] - vi) * (vj * W.value(r));
                });
                Vec<D> dv = smooth * c_xsph;
                const float le = length(eta);
                if (vort && le > 0.0f) dv += confinement(eta * (1.0f / le), omega_[i]) * (vorticity_ * dt);
                dx_[i] = dv;  // reused as the velocity change
            }
        });
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) w.fluid.v[i] += dx_[i];
        });
    }

    // om += a x b (om has 3 components; in 2D only z is used).
    static void add_cross(Vec<3>& om, const Vec<D>& a, const Vec<D>& b) {
        if constexpr (D == 2) {
            om[2] += a[0] * b[1] - a[1] * b[0];
        } else {
            om[0] += a[1] * b[2] - a[2] * b[1];
            om[1] += a[2] * b[0] - a[0] * b[2];
            om[2] += a[0] * b[1] - a[1] * b[0];
        }
    }

    // N x omega.
    static Vec<D> confinement(const Vec<D>& N, const Vec<3>& om) {
        Vec<D> f;
        if constexpr (D == 2) {
            f[0] = N[1] * om[2];
            f[1] = -N[0] * om[2];
        } else {
            f[0] = N[1] * om[2] - N[2] * om[1];
            f[1] = N[2] * om[0] - N[0] * om[2];
            f[2] = N[0] * om[1] - N[1] * om[0];
        }
        return f;
    }

    struct Lists {
        std::vector<uint32_t> fluid, boundary;
    };
    std::vector<Lists> lists_;                  // per-chunk neighbour indices at the predicted positions
    std::vector<uint32_t> fluid_end_, boundary_end_;  // end of particle i's entries in its chunk's lists
    std::vector<float> lambda_;                 // accumulated multiplier lambda_i of the step (m^D)
    JacobiRelaxation<D> relaxation_;
    std::vector<float> increment_;              // multiplier increment of the current iteration (m^D)
    std::vector<Vec<D>> dx_;                    // position correction (also the final velocity change)
    std::vector<Vec<D>> x_pred_, v_pred_;       // predicted state, to undo a failed step
    std::vector<Vec<3>> omega_;                 // vorticity (1/s)
    std::vector<double> partial_, partial_res_; // per-chunk compression and residual sums
    float s0_ = 1.0f, eps_ = 0.0f, vorticity_ = 0.0f;  // S0 (1/m^2 in 2D), eps (same unit), eps_v (m/s)
};

template <int D>
std::unique_ptr<PressureSolver<D>> make(World<D>&) { return std::make_unique<Pbf<D>>(); }

}  // namespace

/// Registry entry for position based fluids.
SolverEntry pbf_solver_entry() {
    return {"pbf", "position based fluids: density constraint, vorticity confinement (Macklin & Mueller 2013)",
            &make<2>, &make<3>};
}

}  // namespace rivulet
