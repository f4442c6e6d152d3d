// Continuity density with delta-SPH density diffusion, for WCSPH: Molteni & Colagrossi (2009), "A simple
// procedure to improve the pressure evaluation in hydrodynamic context using the SPH", Comput. Phys.
// Commun. 180, 861-872, in the hydrostatic form of Fourtakas, Dominguez, Vacondio & Rogers (2019), "Local
// uniform stencil (LUST) boundary condition for arbitrary 3-D boundaries in parallel smoothed particle
// hydrodynamics (SPH) models", Computers & Fluids 190, 346-361 (DualSPHysics' DDT applied to all fluid
// pairs). With x_ij = x_i - x_j and grad_i W_ij = x_ij F_ij (F = W'(r)/r):
//
//   drho_i/dt = sum_j m u_ij . grad_i W_ij + sum_b rho0 V_b u_i . grad_i W_ib + D_i
//   D_i = 2 delta h c0 sum_j (m / rho0) (rho_j - rho_i - rho^H_ij) (x_ji . grad_i W_ij) / (r_ij^2 + 0.01 h^2)
//   rho^H_ij = rho0 g . (x_j - x_i) / c0^2
//
// The first two sums are the time derivative of the summation density (fluid and the walls' rho0 V_b W_ib
// terms, walls at rest), so the evolved density follows the summation density to first order where the
// kernel support is full, and keeps rest density at a free surface, where the summation is truncated.
// D_i is a Laplacian of the density that damps its particle-scale noise; taking the hydrostatic density
// difference rho^H_ij out of it keeps it from diffusing the hydrostatic profile, which Molteni &
// Colagrossi's term does wherever the kernel is truncated (free surface, walls). rho^H_ij is the
// hydrostatic pressure difference rho0 g . x_ji through the equation of state linearised at rest,
// drho/dp = 1 / c0^2 (both equations of state): exactly antisymmetric in i and j, and within p/B (~1e-3 in
// a 0.2 m tank at c0 = 20 m/s) of the full inverse Tait law that DualSPHysics evaluates per pair. The
// neighbour volume is m / rho0 rather than the papers' m / rho_j: every pair term is then antisymmetric,
// so the diffusion conserves sum_i rho_i exactly, and a splash particle whose continuity density fell far
// below rho0 does not amplify its neighbours' diffusion (with m / rho_j, pressure_wave_2d blew up:
// docs/solvers.md, WCSPH). Fluid pairs only: a wall particle's density is not a state of its own (the dynamic
// boundary's rho_b, World::compute_boundary_density). delta = 0.1 is the usual value (Molteni &
// Colagrossi; Antuono et al. 2010); measurements in docs/solvers.md, WCSPH.
//
// Time integration with World::kick_drift (symplectic Euler): x^{n+1} = x^n + dt u, u = v^n + dt a^n (plus
// the XSPH correction), so rho^{n+1} = rho^n + dt drho/dt with the same drift velocity u and the step's
// positions, the density's counterpart of the drift.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "parallel/halo.h"
#include "solvers/hydrostatic_start.h"
#include "solvers/pressure_solver.h"
#include "world.h"

namespace rivulet {

/// drho_i/dt of the continuity equation with the delta-SPH diffusion term (see the file header) into
/// rate[i] (kg/(m^3 s)), for drift velocities u (m/s, one per fluid particle), the fluid's present
/// densities and positions, and diffusion coefficient delta (dimensionless; 0: the continuity terms
/// alone). Needs the neighbour lists of World::compute_density() for the present positions.
template <int D>
void continuity_density_rate(const World<D>& w, const std::vector<Vec<D>>& u, float delta, std::vector<float>& rate) {
    const size_t n = w.owned_count();
    rate.resize(n);
    const float m = w.c.mass, rho0 = w.c.rest_density, h = w.c.h, c0 = w.c.eos.speed_of_sound;
    const float diffusion = 2.0f * delta * h * c0;
    // g . x_ij rho0 / c0^2 = -rho^H_ij, per axis.
    f32x4 head[D];
    for (int d = 0; d < D; ++d) head[d] = splat4(w.c.gravity[d] * rho0 / (c0 * c0));
    const f32x4 eta2 = splat4(0.01f * h * h), zero = splat4(0.0f);
    const float* rho = w.fluid.rho.data();
    const float* volume = w.boundary.volume.data();
    parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            f32x4 ui[D];
            for (int d = 0; d < D; ++d) ui[d] = splat4(u[i][d]);
            const f32x4 rho_i = splat4(rho[i]);
            f32x4 fluid = zero, diffuse = zero, wall = zero;
            w.for_each_listed_fluid_pair4(i, [&](const uint32_t* j, const f32x4 (&dx)[D], f32x4 F) {
                f32x4 uj[D];
                gather4<D>(u.data(), j, uj);
                f32x4 ux = (ui[0] - uj[0]) * dx[0], r2 = dx[0] * dx[0], hx = head[0] * dx[0];
                for (int d = 1; d < D; ++d) {
                    ux += (ui[d] - uj[d]) * dx[d];
                    r2 += dx[d] * dx[d];
                    hx += head[d] * dx[d];
                }
                fluid += ux * F;
                if (diffusion > 0.0f) {
                    // (rho_j - rho_i - rho^H_ij) x_ji . grad_i W_ij / (r^2 + eta^2), times m / rho0 below; x_ji . x_ij F = -r^2 F.
                    diffuse += (gather4(rho, j) - rho_i + hx) * (zero - r2 * F) / (r2 + eta2);
                }
            });
            w.for_each_listed_boundary_pair4(i, [&](const uint32_t* k, const f32x4 (&dx)[D], f32x4 F) {
                f32x4 ux = ui[0] * dx[0];
                for (int d = 1; d < D; ++d) ux += ui[d] * dx[d];
                wall += ux * F * gather4(volume, k);
            });
            rate[i] = m * sum4(fluid) + rho0 * sum4(wall) + diffusion * (m / rho0) * sum4(diffuse);
        }
    });
}

/// The density half of a WCSPH step with continuity density: keeps the evolved density through
/// World::compute_density() (which lists the neighbours and overwrites rho with the summation) and, after
/// the step's accelerations, integrates it together with kick_drift.
template <int D>
class ContinuityDensity {
public:
    /// Lists the neighbours (World::compute_density) and keeps the evolved density in fluid.rho; at a run's
    /// first step the density starts from hydrostatic_start_density(). Call after sort_particles(). A solver
    /// switched to mid-run, or a delta switched on, continues from the density fluid.rho holds.
    void list_neighbors(World<D>& w) {
        if (w.steps == 0) hydrostatic_start_density(w);
        kept_.resize(w.fluid.size());
        w.fluid.rho.swap(kept_);
        w.compute_density();
        w.fluid.rho.swap(kept_);
    }

    /// Integrates the step of length dt (s): rho += dt drho/dt (continuity_density_rate with the drift
    /// velocity v + dt a (+ XSPH) of kick_drift), then integrate_step; the density and the pressure are
    /// updated only when the step succeeds, so a failed step keeps the last good state.
    StepResult integrate(World<D>& w, double dt, float delta) {
        const size_t n = w.owned_count();
        drift_.resize(w.fluid.size());
        const float step = static_cast<float>(dt);
        const bool xsph = w.c.xsph > 0.0f && w.xsph_dv.size() >= n;
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                Vec<D> ui = w.fluid.v[i] + w.fluid.a[i] * step;  // kick_drift's expression
                if (xsph) ui += w.xsph_dv[i];
                drift_[i] = ui;
            }
        });
        exchange_ghosts(w.halo(), drift_);  // the neighbours' drift velocities, from the ranks that own them
        continuity_density_rate(w, drift_, delta, rate_);
        const StepResult r = integrate_step(w, dt);
        if (!r.ok) return r;
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                w.fluid.rho[i] += step * rate_[i];
                w.fluid.p[i] = w.c.eos.pressure(w.fluid.rho[i]);  // the frame shows the state of the new time
            }
        });
        return r;
    }

    /// Bytes held.
    size_t memory_bytes() const { return vector_bytes(kept_, drift_, rate_); }

private:
    std::vector<float> kept_;    // the summation density compute_density() made (unused), swapped out
    std::vector<Vec<D>> drift_;  // u = v + dt a (+ XSPH) per particle
    std::vector<float> rate_;    // drho/dt per particle
};

}  // namespace rivulet
