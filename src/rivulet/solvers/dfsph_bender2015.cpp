// Divergence-free SPH: J. Bender & D. Koschier (2015), "Divergence-free smoothed particle hydrodynamics",
// ACM SIGGRAPH/Eurographics Symposium on Computer Animation (SCA), 147-155; and J. Bender & D. Koschier
// (2017), "Divergence-free SPH for incompressible and viscous fluids", IEEE TVCG 23(3), 1193-1206.
//
// One step:
//   1. sort particles, rho_i = sum_j m W_ij + sum_b rho0 V_b W_ib, and the factor (2017, eq. 11)
//          alpha_i = rho_i / ( (g_f + 2 g_b) . (g_f + g_b) + sum_j |m grad W_ij|^2 ),
//          g_f = sum_j m grad W_ij,  g_b = sum_b rho0 V_b grad W_ib
//      (the 2 g_b: the walls push with the mirrored pressure, below; alpha is then the exact diagonal of the
//      linearised density change).
//   2. non-pressure accelerations a_i, dt from the CFL condition (particle speed and sqrt(|g| H),
//      allowed_dt), v* = v + dt a.
//   3. divergence-free solver (2017, Algorithm 2) on v*:
//          Drho_i/Dt = sum_j m (v*_i - v*_j) . grad W_ij + sum_b rho0 V_b v*_i . grad W_ib,
//          kappa^v_i += omega (1/dt) Drho_i/Dt alpha_i, projected to kappa^v_i >= 0
//          (0 for particles with a deficient neighbourhood, i.e. at a free surface),
//          v*_i -= dt [ sum_j m (kappa^v_i/rho_i + kappa^v_j/rho_j) grad W_ij + 2 kappa^v_i/rho_i g_b ]
//      until the mean residual times dt / rho0 <= solver.max_divergence_error (at least one iteration).
//   4. constant-density solver (2017, Algorithm 3) on v*:
//          rho*_i = rho_i + dt [ sum_j m (v*_i - v*_j) . grad W_ij + sum_b rho0 V_b v*_i . grad W_ib ],
//          kappa_i += omega (rho*_i - rho0) / dt^2 alpha_i, projected to kappa_i >= 0,
//          v*_i -= dt [ sum_j m (kappa_i/rho_i + kappa_j/rho_j) grad W_ij + 2 kappa_i/rho_i g_b ]
//      until the mean residual / rho0 <= solver.max_density_error (between solver.min_iterations and
//      solver.max_iterations); the reported error is mean(max(rho*/rho0 - 1, 0)).
//   5. x += dt v*, v = v* (World::kick_drift through integrate_step).
// Where this departs from the paper (each departure's measurement: docs/solvers.md, DFSPH):
// - The divergence solver runs on v* (gravity included), so kappa^v is the steady pressure and is
//   warm-started in full; the density solver carries only the position correction (~ 1/dt^2), warm-started
//   with half its last value as in the authors' SPlisHSPlasH (none next to a wall: kWallDensityWarmStart).
// - Both solves are a projected, relaxed Jacobi iteration on the signed residual (kappa >= 0), stopped on
//   the complementarity residual (|s| where kappa > 0, max(s, 0) where kappa = 0), so that a region a warm
//   start pushed apart is pulled back; increments that reverse the last one are damped (kReversalDamping),
//   and expanded particles may recompress (kExpansionRecovery).
// - Walls are Akinci et al. (2012) particles whose pressure is the fluid particle's mirrored, plus the
//   hydrostatic part p_b - p_i = rho0 g . (x_b - x_i), bounded below by -p_i (p_b >= 0), applied in step 2.
// - Both solves are accelerated by Chebyshev weights (Wang 2015, chebyshev_wang2015.h), restarted when a
//   weighted iterate's residual exceeds the solve's first.
// - A run's first step starts kappa^v from the hydrostatic pressure of the fluid blocks whose sides lie on
//   walls, and from zero elsewhere (hydrostatic_start.h).
// - With solver.pressure_gradient = "corrected" the pressure impulse uses 0.5 (L_i + L_j) grad W_ij and
//   L_i g_b (gradient_correction_bonet1999.h); the density rates keep grad W_ij.
// kappa and kappa^v are per-particle attributes (World::add_attribute), so they follow the re-sort. The
// displayed pressure is p_i = rho_i (kappa_i + kappa^v_i): kappa / rho is p / rho^2 of the SPH force.
// solver.max_divergence_error is per step (mean Drho/Dt dt / rho0), as SPlisHSPlasH's maxErrorV.
// Distributed (parallel/halo.h): every pass updates the owned particles; apply() reads the ghosts' kappa
// increments and the next pass their v*, so each apply() exchanges both; the residuals and errors are summed
// over the ranks in rank order, so every rank takes the same iterations and dt.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "parallel/halo.h"
#include "solvers/chebyshev_wang2015.h"
#include "solvers/convergence_dt.h"
#include "solvers/gradient_correction_bonet1999.h"
#include "solvers/hydrostatic_start.h"
#include "solvers/jacobi_bound.h"
#include "solvers/neighbor_list.h"
#include "solvers/pressure_solver.h"

namespace rivulet {

namespace {

// Marks a particle whose kappa is set to zero instead of being solved for.
constexpr float kNoSource = -3.0e38f;
// Jacobi relaxation factor of both solves, lower at large supports (jacobi_bound.h);
// 1 diverges with the signed residual.
constexpr float kRelaxation = 0.7f;
// Factor on a kappa increment that reverses the particle's previous one (in the first iteration: one that
// lowers the warm start). In the first iteration of the divergence solve it damps the steady pressure from
// step to step: a settled tank takes one divergence iteration per step, and without it kappa^v and the
// particles trade a two-step oscillation (docs/solvers.md, DFSPH). Within a solve it gives a mode with
// omega lambda > 2 the factor 1 - omega lambda / 2 (convergent for omega lambda < 4).
constexpr float kReversalDamping = 0.5f;
// Factor on the density solver's half warm start for a particle with wall neighbours (g_b != 0). Its kappa
// is the last step's position correction, and at a wall it pushes the particle alone (no partner takes the
// opposite push): re-applied after the particle was already pushed back, it is a push one step late that
// feeds a wall-normal oscillation.
constexpr float kWallDensityWarmStart = 0.0f;
// Share of an expanded particle's density deficit, rho0 - rho_i (counted up to kMaxCorrectionPerStep rho0),
// that the divergence solver lets close per step: its source for a particle with a full neighbourhood is
// Drho_i/Dt - kExpansionRecovery min(rho0 - rho_i, 0.01 rho0) / dt. The density solver only pushes
// (kappa >= 0) and the divergence solver stops every compression rate, so without it a region that a
// disturbance spread apart would stay spread.
constexpr float kExpansionRecovery = 0.2f;

template <int D>
class Dfsph final : public PressureSolver<D> {
public:
    explicit Dfsph(World<D>& w)
        : kappa_(w.add_attribute("dfsph.kappa")),
          kappa_v_(w.add_attribute("dfsph.kappa_v")),
          kappa_v_start_(w.add_attribute("dfsph.kappa_v_start")) {}

    StepResult step(World<D>& w, double dt_cap) override {
        w.sort_particles();  // a distributed run's halo is made here: ghosts after the owned particles
        const size_t n = w.owned_count();
        resize(w.fluid.size(), n);
        neighbors_.build(w);  // rho_i, the world's neighbour lists and the gradients
        corrected_ = w.def.solver.pressure_gradient == "corrected";
        if (corrected_) correction_.build(w, neighbors_);
        // The blow-up check on rho_i shares its pass with dt's speed and acceleration maxima, after the
        // non-pressure accelerations (which do not change rho or v); the viscosity uses the kept gradients.
        w.compute_non_pressure_accelerations(true);
        std::vector<float>& kappa = w.attribute(kappa_);
        std::vector<float>& kappa_v = w.attribute(kappa_v_);
        if (w.steps == 0) {
            // The steady pressure starts hydrostatic in walled blocks (hydrostatic_start.h).
            hydrostatic_start_pressure(w);
            parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
                for (size_t i = b; i < e; ++i) kappa_v[i] = w.fluid.p[i] / w.fluid.rho[i];
            });
        }
        double avg = 0.0, dt_free = 0.0, largest = 0.0;
        const std::string blew_up =
            density_blowup_and_allowed_dt(w, 0.0, hydrostatic_speed(w), avg, dt_free, largest);
        if (!blew_up.empty()) {
            return step_failure(w, blew_up);
        }
        // dt: the CFL step (on particle speed and on the speed of the largest pressure, pressure_solver.h),
        // shortened after solves that did not converge (convergence_dt.h) and to land on an output time
        // (dt_cap); the density correction is scaled by dt over the CFL step (density_solve).
        dt_limit_.record_compression(w.def.solver, last_dt_, largest);
        const double dt_allowed = std::min(dt_free, dt_limit_.limit());  // before landing on dt_cap
        const double dt = landing_dt(dt_allowed, dt_cap);
        const float fdt = static_cast<float>(dt);
        // The solvers' warm starts and the take-back of their last, unapplied increment (see solve) are
        // per-particle updates, done in the passes next to them: one parallel loop less each.
        const float warm_v = divergence_warm_start(fdt), warm = density_warm_start(fdt);
        compute_factors(w, fdt, kappa_v, w.attribute(kappa_v_start_), warm_v);  // also v* = v + dt (a + the walls' hydrostatic push)
        const int div_iterations = divergence_solve(w, fdt);
        const bool div_converged = converged_;
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                take_back(w, kappa_v, i);
                warm_start(w, kappa, i, warm, kWallDensityWarmStart * warm);
            }
        });
        double reached = 0.0;
        const int iterations = density_solve(w, fdt, dt_free, reached);
        dt_limit_.record(w.def.solver, dt, converged_ && div_converged, iterations);
        last_dt_ = fdt;
        last_remainder_ = dt < kRemainderStep * std::min(dt_free, dt_limit_.limit());

        // Total pressure of the step for display and output; a = (v* - v) / dt for the integrator.
        const float inv_dt = 1.0f / fdt;
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                take_back(w, kappa, i);
                w.fluid.p[i] = w.fluid.rho[i] * (kappa[i] + kappa_v[i]);
                w.fluid.a[i] = (vs_[i].v - w.fluid.v[i]) * inv_dt;
            }
        });
        this->report_ = SolverReport{iterations, div_iterations, reached};
        return integrate_step(w, dt);
    }

    size_t memory_bytes() const override {
        return neighbors_.memory_bytes() + correction_.memory_bytes() + vector_bytes(alpha_, gb_, dk_, vs_, partial_, partial_res_);
    }

protected:
    void carried_scalars(CarriedState& s) override {
        s.scalar("dfsph.last_dt", last_dt_);
        s.scalar("dfsph.last_remainder", last_remainder_);
        s.scalar("dfsph.converged", converged_);
        dt_limit_.carried_state(s, "dfsph.dt_limit.");
    }

private:
    // Per-particle arrays for all `total` fluid particles (owned and ghosts), per-chunk sums for the `owned`.
    void resize(size_t total, size_t owned) {
        alpha_.resize(total);
        dk_.resize(total);
        gb_.resize(total);
        vs_.resize(total);
        partial_.resize(chunk_count(owned, kGrain));
        partial_res_.resize(chunk_count(owned, kGrain));
    }

    // alpha_i and g_b,i (kept for the boundary term of the pressure impulse); also the reference scales
    // of a particle in a full rest lattice, for the neighbour-deficiency test and the degenerate guard; and
    // the divergence solver's warm start, kappa^v <- warm_v kappa^v.
    void compute_factors(World<D>& w, float dt, std::vector<float>& kappa_v, std::vector<float>& kappa_v_start,
                         float warm_v) {
        const float m = w.c.mass, rho0 = w.c.rest_density;
        const Kernel<D>& W = w.c.kernel;
        // Rest-lattice neighbour count (self excluded) and sum_j |m grad W|^2.
        int full = 0;
        float rest_sq = 0.0f;
        for_each_rest_lattice_neighbor(w, [&](const Vec<D>& xij, float r) {
            ++full;
            rest_sq += length_squared(W.gradient(xij, r) * m);
        });
        // A particle with fewer than 3/4 of the rest-lattice neighbours (20 of 26 in 3D, 6 of 8 in 2D at
        // support ratio 2, as in the authors' code) sits at a free surface: its velocity divergence is not
        // corrected, otherwise the divergence solver would pull the surface inwards.
        min_neighbors_ = static_cast<uint32_t>(std::ceil(0.75 * full));
        const float guard = 1e-6f * rest_sq;
        parallel_for(*w.jobs, w.owned_count(), kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                f32x4 gf4[D] = {}, sq4 = splat4(0.0f);
                neighbors_.for_fluid4(i, [&](const uint32_t*, const f32x4 (&g)[D]) {
                    for (int d = 0; d < D; ++d) {
                        gf4[d] += g[d];
                        sq4 += g[d] * g[d];
                    }
                });
                Vec<D> gf{}, gb{};
                f32x4 parts[D + 1];  // the four-lane sums of the gradients per axis and of their squares
                for (int d = 0; d < D; ++d) parts[d] = gf4[d];
                parts[D] = sq4;
                const f32x4 sums = sum4_each(parts);  // sum4 of each, to the bit
                for (int d = 0; d < D; ++d) gf[d] = m * sums[d];
                const float sq = m * m * sums[D];
                Vec<D> hydro{};
                const Vec<D> xi = w.fluid.x[i];
                const float pi = std::max(w.fluid.p[i], 0.0f);
                neighbors_.for_boundary(i, [&](uint32_t k, const Vec<D>& g) {
                    gb += g * (rho0 * w.boundary.volume[k]);
                    // Hydrostatic part of the wall pressure, p_b - p_i = rho0 g . (x_b - x_i), where p_b
                    // stays >= 0 (p_i: the last step's pressure; a wall above the free surface: p_b = 0).
                    const float dp = std::max(rho0 * dot(w.c.gravity, w.boundary.x[k] - xi), -pi);
                    hydro += g * (w.boundary.volume[k] * dp);
                });
                const float rhoi = w.fluid.rho[i];
                if (corrected_) hydro = correction_.apply(i, hydro);
                const Vec<D> wall_hydro = hydro * (-rho0 / (rhoi * rhoi));
                vs_[i].v = w.fluid.v[i] + (w.fluid.a[i] + wall_hydro) * dt;
                const float denom = dot(gf + gb * 2.0f, gf + gb) + sq;
                alpha_[i] = denom > guard ? w.fluid.rho[i] / denom : 0.0f;
                gb_[i] = gb;
                // After a remainder step only its increment is scaled (divergence_warm_start).
                if (warm_v != 1.0f) kappa_v[i] = kappa_v_start[i] + warm_v * (kappa_v[i] - kappa_v_start[i]);
                warm_start(w, kappa_v, i, 1.0f, 1.0f);
                kappa_v_start[i] = kappa_v[i];
            }
        });
    }

    // Drho_i/Dt for velocities u (fluid and boundary neighbours), always inlined into the solves' update.
    template <class Each>
    __attribute__((always_inline)) float density_rate(const World<D>& w, size_t i, const std::vector<Padded<Vec<D>>>& u,
                                                      Each&& each) const {
        const float m = w.c.mass;
        const Vec<D> ui = u[i].v;
        f32x4 ui4[D], s = splat4(0.0f);
        for (int d = 0; d < D; ++d) ui4[d] = splat4(ui[d]);
        each([&](const uint32_t* j, const f32x4 (&g)[D]) {
            f32x4 uj[D];
            gather4<D>(u.data(), j, uj);
            for (int d = 0; d < D; ++d) s += (ui4[d] - uj[d]) * g[d];
        });
        return m * sum4(s) + dot(ui, gb_[i]);
    }

    // v_i -= dt [ sum_j m (k_i/rho_i + k_j/rho_j) grad W_ij + 2 k_i/rho_i g_b ] for the increments
    // k_i / rho_i held in dk_; with solver.pressure_gradient = "corrected", 0.5 (L_i + L_j) grad W_ij and
    // L_i g_b (gradient_correction_bonet1999.h). Distributed: the ghosts' dk_ before, their u after (the
    // next pass reads it).
    void apply(World<D>& w, std::vector<Padded<Vec<D>>>& u, float dt) {
        exchange_ghosts(w.halo(), dk_);
        if (corrected_)
            apply_pressure<true>(w, u, dt);
        else
            apply_pressure<false>(w, u, dt);
        exchange_ghosts(w.halo(), u);
    }

    template <bool kCorrected>
    void apply_pressure(World<D>& w, std::vector<Padded<Vec<D>>>& u, float dt) {
        const float m = w.c.mass;
        parallel_for(*w.jobs, w.owned_count(), kGrain, [&](size_t b, size_t e) {
            // The chunk's lists are looked up once, not per particle.
            neighbors_.for_fluid4_in(b, e, [&](size_t i, auto&& each) {
                const float ki = dk_[i];
                const f32x4 ki4 = splat4(ki);
                f32x4 acc[D] = {}, acc_l[D] = {};  // sum (k_i + k_j) g, and (k_i + k_j) L_j g when corrected
                each([&](const uint32_t* j, const f32x4 (&g)[D]) {
                    const f32x4 sum = ki4 + gather4(dk_.data(), j);
                    for (int d = 0; d < D; ++d) acc[d] += g[d] * sum;
                    if constexpr (kCorrected) {
                        f32x4 lg[D];
                        correction_.apply4(j, g, lg);
                        for (int d = 0; d < D; ++d) acc_l[d] += lg[d] * sum;
                    }
                });
                Vec<D> dv = gb_[i] * (2.0f * ki);
                const f32x4 sums = sum4_each(acc);  // sum4 of each axis, to the bit
                if constexpr (kCorrected) {
                    const f32x4 sums_l = sum4_each(acc_l);
                    Vec<D> own{}, theirs{};
                    for (int d = 0; d < D; ++d) {
                        own[d] = m * sums[d];
                        theirs[d] = m * sums_l[d];
                    }
                    dv = correction_.pair_form(i, own, theirs, dv);
                } else {
                    for (int d = 0; d < D; ++d) dv[d] += m * sums[d];
                }
                u[i].v -= dv * dt;
            });
        });
    }

    // Warm start of particle i: kappa_i <- warm * (last step's kappa_i, >= 0), `wall_warm` instead of
    // `warm` for a particle with wall neighbours (g_b != 0); dk_ <- kappa_i / rho_i, the increment the
    // solver's first apply() applies.
    void warm_start(const World<D>& w, std::vector<float>& kappa, size_t i, float warm, float wall_warm) {
        const float wi = length_squared(gb_[i]) > 0.0f ? wall_warm : warm;
        kappa[i] = wi * std::max(kappa[i], 0.0f);
        dk_[i] = kappa[i] / w.fluid.rho[i];
    }

    // The solver's last evaluation changed kappa_i by dk_i rho_i without applying it: takes it back.
    void take_back(const World<D>& w, std::vector<float>& kappa, size_t i) const { kappa[i] -= dk_[i] * w.fluid.rho[i]; }

    // The means over all ranks' owned particles (n on this rank) of the per-chunk sums partial_ (returned)
    // and partial_res_ (in `residual`): summed in chunk order, then over the ranks in rank order.
    double mean_of_partials(const World<D>& w, size_t n, double& residual) const {
        double s = 0.0, r = 0.0, count = static_cast<double>(n);
        for (double p : partial_) s += p;
        for (double p : partial_res_) r += p;
        if (w.halo()) {
            const double mine[3] = {s, r, count};
            const std::vector<double> all = w.comm->all_gather(mine, 3);
            s = r = count = 0.0;
            for (size_t k = 0; k < all.size(); k += 3) {
                s += all[k];
                r += all[k + 1];
                count += all[k + 2];
            }
        }
        residual = count > 0.0 ? r / count : 0.0;
        return count > 0.0 ? s / count : 0.0;
    }

    // One of the two solvers: relaxed Jacobi on kappa (one unknown per particle) with the projection
    // kappa >= 0. source(i, each) returns the signed residual s_i in the unit of the solver's error (kg/m^3 for
    // the density solver, kg/(m^3 s) for the divergence solver), to_kappa converts it into the kappa change
    // that would cancel it alone (s alpha / dt^2, resp. s alpha / dt). The error is the mean of max(s, 0).
    // kappa arrives warm-started (warm_start() for every particle, by the caller's pass before) and is never
    // negative. The last evaluation's kappa change is left in dk_, not applied: the caller's pass after
    // takes it back (take_back()).
    template <class Source>
    int solve(World<D>& w, std::vector<Padded<Vec<D>>>& u, std::vector<float>& kappa, float dt,
              float to_kappa_scale, double tolerance, int min_iterations, int max_iterations, Source&& source, double& error) {
        const size_t n = w.owned_count();
        // Chebyshev acceleration (chebyshev_wang2015.h). Its x_{k-1}, each particle's kappa before the last
        // evaluation, is kappa_i - dk_i rho_i (dk_ holds the last increment over rho_i): no array of its own.
        cheb_.set_rho(w.def.solver.chebyshev_rho);
        cheb_.restart();
        const float relax = relaxation_(kRelaxation, w.c.kernel.type(), w.def.fluid.kernel.support_ratio);
        apply(w, u, dt);  // the warm start
        // Stopping criterion: the mean complementarity residual (|s| where kappa > 0, max(s, 0) where
        // kappa = 0), so that an over-pushed region (s < 0 under positive kappa) counts as well as a
        // compressed one; `error` returns the mean compression max(s, 0) alone.
        double residual = 0.0;
        auto evaluate = [&]() {
            // Four particles at a time: the update's tests (the reversal, the projection, the residual's
            // case) are lane selects instead of branches that the particles take in no pattern (they cost
            // ~10% of a 3D step as branches); the sums are made particle by particle, in order, as before.
            const f32x4 zero = splat4(0.0f), no_source = splat4(kNoSource);
            const float omega = cheb_.next();
            const bool weighted = omega != 1.0f;
            const f32x4 omega4 = splat4(omega);
            parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
                double sum = 0.0, res = 0.0;
                // The sources of the chunk first (they read u and rho, not kappa or dk_), in one sweep of
                // its lists looked up once (NeighborList::for_fluid4_in).
                float sources[kGrain];
                neighbors_.for_fluid4_in(b, e, [&](size_t i, auto&& each) { sources[i - b] = source(i, each); });
                for (size_t i = b; i < e; i += 4) {
                    const size_t count = std::min<size_t>(4, e - i);
                    f32x4 s = no_source, a4 = zero, k4 = zero, d4 = zero, r4 = splat4(1.0f);
                    if (count == 4) {  // every group but a last one of n: four-lane loads
                        s = load4(sources + (i - b));
                        a4 = load4(alpha_.data() + i);
                        k4 = load4(kappa.data() + i);
                        d4 = load4(dk_.data() + i);
                        r4 = load4(w.fluid.rho.data() + i);
                    } else {
                        for (size_t l = 0; l < count; ++l) {
                            s[l] = sources[i + l - b];
                            a4[l] = alpha_[i + l];
                            k4[l] = kappa[i + l];
                            d4[l] = dk_[i + l];
                            r4[l] = w.fluid.rho[i + l];
                        }
                    }
                    const i32x4 active = s != no_source;
                    // dk_ still holds this particle's last increment (or its warm start): an increment
                    // that reverses it is halved (kReversalDamping, above).
                    f32x4 change = splat4(relax) * s * a4 * splat4(to_kappa_scale);
                    change = select4(change * d4 < zero, change * splat4(kReversalDamping), change);
                    f32x4 raised = k4 + change;
                    // Chebyshev: kappa_{k+1} = omega (kappa^_{k+1} - kappa_{k-1}) + kappa_{k-1}, then projected.
                    if (weighted) {
                        const f32x4 previous = k4 - d4 * r4;  // kappa_{k-1}
                        raised = omega4 * (raised - previous) + previous;
                    }
                    const f32x4 target = select4(active, select4(raised < zero, zero, raised), zero);
                    const f32x4 dk = (target - k4) / r4;
                    const f32x4 compression = select4(s < zero, zero, s);  // max(s, 0)
                    const f32x4 residual_i = select4(target > zero, select4(s < zero, -s, s), compression);
                    // An inactive lane (no source, or past e) has target 0 and s = kNoSource < 0, so its
                    // compression and residual are +0: added in lane order without a test, they leave the
                    // sums (>= +0) as they were, to the bit.
                    if (count == 4) {
                        store4(dk_.data() + i, dk);
                        store4(kappa.data() + i, target);
                    } else {
                        for (size_t l = 0; l < count; ++l) {
                            dk_[i + l] = dk[l];
                            kappa[i + l] = target[l];
                        }
                    }
                    for (size_t l = 0; l < 4; ++l) {
                        sum += compression[l];
                        res += residual_i[l];
                    }
                }
                partial_[b / kGrain] = sum;
                partial_res_[b / kGrain] = res;
            });
            return mean_of_partials(w, n, residual);
        };
        error = evaluate();
        const double first_residual = residual;
        int it = 0;
        while (it < max_iterations && (it < min_iterations || residual > tolerance)) {
            apply(w, u, dt);
            error = evaluate();
            // A weighted iterate worse than the solve's start: rho overestimates the spectral radius here
            // and the weighted iteration diverges, so the weights start over (kDelay plain iterations, then
            // the ramp again).
            if (cheb_.omega() != 1.0f && residual > first_residual) cheb_.restart();
            ++it;
        }
        converged_ = residual <= tolerance;
        return it;
    }

    // The factor on the last step's increment of kappa^v in the divergence solver's warm start for a step dt.
    // kappa^v is the steady pressure (dt-independent), carried by the warm start, plus each step's removal of
    // the divergence left in v*, ~ 1/dt: after a remainder step (one under half the allowed step, to land on
    // an output time: kRemainderStep, pressure_solver.h) that step's increment would be applied over the long
    // step, so it is scaled by min(1, dt_last / dt); the steady pressure it started from is kept in full.
    float divergence_warm_start(float dt) const {
        return last_remainder_ && last_dt_ > 0.0f ? std::min(last_dt_ / dt, 1.0f) : 1.0f;
    }

    // The density solver's warm start factor for a step dt (kWallDensityWarmStart times it at walls).
    // kappa ~ 1/dt^2 (a position correction over one step): after a remainder step (above) it is rescaled
    // to this dt so that the warm start asks for the same correction, at most as strong as kappa itself.
    // Without it a short step followed by a full one would apply its 1/dt^2-sized kappa over the long step.
    float density_warm_start(float dt) const {
        const float ratio = last_remainder_ && last_dt_ > 0.0f ? std::min(last_dt_ / dt, 1.0f) : 1.0f;
        return 0.5f * ratio * ratio;
    }

    int divergence_solve(World<D>& w, float dt) {
        const float rho0 = w.c.rest_density;
        const std::vector<Padded<Vec<D>>>& v = vs_;
        double error = 0.0;
        const float recovery = kExpansionRecovery / dt, largest_deficit = -kMaxCorrectionPerStep * rho0;
        // Particles with a deficient neighbourhood (free surface) get no divergence pressure; expanded ones
        // may recompress at kExpansionRecovery of their deficit per step (above).
        return solve(w, vs_, w.attribute(kappa_v_), dt, 1.0f / dt, w.def.solver.max_divergence_error * rho0 / dt,
                     1, std::max(1, w.def.solver.max_iterations),
                     [&](size_t i, auto&& each) __attribute__((always_inline)) {
                         if (neighbors_.count(i) < min_neighbors_) return kNoSource;
                         const float excess = std::max(std::min(w.fluid.rho[i] - rho0, 0.0f), largest_deficit);
                         return density_rate(w, i, v, each) + recovery * excess;
                     },
                     error);
    }

    // dt_free (s) is the step the CFL condition allows: a step shortened to land on an output time corrects
    // only dt / dt_free of the present density error rho_i - rho0 (the velocity divergence is still removed in
    // full), so that the correction speed, (rho_i - rho0) / rho0 h / dt, stays that of a full step.
    int density_solve(World<D>& w, float dt, double dt_free, double& reached) {
        const float fraction = static_cast<float>(dt / dt_free);
        const float rho0 = w.c.rest_density;
        const int min_iterations = std::max(0, w.def.solver.min_iterations);
        const int max_iterations = std::max(min_iterations, w.def.solver.max_iterations);
        double error = 0.0;
        const int it = solve(w, vs_, w.attribute(kappa_), dt, 1.0f / (dt * dt),
                             w.def.solver.max_density_error * rho0,
                             min_iterations, max_iterations,
                             [&](size_t i, auto&& each) __attribute__((always_inline)) {
                                 return fraction * (start_density(w.fluid.rho[i], rho0) - rho0) + dt * density_rate(w, i, vs_, each);
                             }, error);
        reached = error / rho0;
        return it;
    }

    size_t kappa_, kappa_v_;            // attribute indices: accumulated kappa and kappa^v (m^2/s^2)
    size_t kappa_v_start_;              // attribute index: kappa^v's warm start in the last step (m^2/s^2)
    GradientCorrection<D> correction_;  // L_i, with solver.pressure_gradient = "corrected"
    bool corrected_ = false;
    NeighborList<D> neighbors_;         // neighbours and grad W at the step's positions
    std::vector<float> alpha_;          // DFSPH factor (m^5/kg in 3D)
    std::vector<Vec<D>> gb_;            // sum_b rho0 V_b grad W_ib
    ChebyshevWang2015 cheb_;            // the weights of the Chebyshev acceleration (solver.chebyshev_rho)
    JacobiRelaxation<D> relaxation_;
    std::vector<float> dk_;             // kappa increment / rho_i of the current iteration (m^5/(kg s^2))
    std::vector<Padded<Vec<D>>> vs_;    // predicted velocity v* (padded: gathered four at a time)
    std::vector<double> partial_;       // per-chunk error sums
    std::vector<double> partial_res_;   // per-chunk residual sums
    uint32_t min_neighbors_ = 0;
    float last_dt_ = 0.0f;              // dt of the last step (s), for the density warm start
    bool last_remainder_ = false;       // the last step was a remainder step (kRemainderStep, pressure_solver.h)
    bool converged_ = true;             // the last solve() met its tolerance
    ConvergenceDtLimit dt_limit_;       // shortens the steps after solves that did not converge
};

template <int D>
std::unique_ptr<PressureSolver<D>> make(World<D>& w) { return std::make_unique<Dfsph<D>>(w); }

}  // namespace

/// Registry entry for divergence-free SPH.
SolverEntry dfsph_solver_entry() {
    return {"dfsph",
            "divergence-free SPH: constant-density and divergence-free solvers (Bender & Koschier 2015, 2017)",
            &make<2>, &make<3>};
}

}  // namespace rivulet
