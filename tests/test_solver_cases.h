// Validation cases shared by the incompressible pressure solvers' tests
// (tests/test_solver_<name>.cpp): each function runs one case for the solver named and checks it with
// gtest assertions. Everything goes through the public API (simulation.h) and the helpers of
// test_validation_common.h. The Martin & Moyce reader and surge-front measure are those of
// test_validation_dam_break.cpp, which keeps them file-local; they are repeated here unchanged so that every
// solver is judged by the same measure (moving them into test_validation_common.h would remove the copy).
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "test_validation_common.h"

namespace rivulet_solver_cases {

using namespace rivulet_validation;

/// Sets a case's solver: "name", or "name/G" for solver.name = name with solver.pressure_gradient = G.
inline void set_solver(rivulet::SimulationDef& def, const std::string& solver) {
    const size_t slash = solver.find('/');
    def.solver.name = solver.substr(0, slash);
    if (slash != std::string::npos) def.solver.pressure_gradient = solver.substr(slash + 1);
}

/// The hydrostatic tank: 0.2 m x 0.2 m of water in a 0.2 m x 0.3 m closed box, spacing 5 mm (40 x 40 =
/// 1600 particles), artificial viscosity alpha = 0.1 as in the core's hydrostatic test.
inline rivulet::SimulationDef hydrostatic_def(const std::string& solver) {
    rivulet::SimulationDef def;
    def.description = "hydrostatic tank, solver validation";
    def.dimension = 2;
    def.particle_spacing = 0.005;
    def.gravity = {0.0, -kGravity, 0.0};
    def.domain.min = {0.0, 0.0, 0.0};
    def.domain.max = {0.2, 0.3, 0.0};
    rivulet::FluidBlockDef water;
    water.min = {0.0, 0.0, 0.0};
    water.max = {0.2, 0.2, 0.0};
    def.fluid_blocks = {water};
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.1;
    set_solver(def, solver);
    return def;
}

/// Penetration (m) of the deepest fluid particle past a domain wall plane (0 when none is past one).
inline double wall_penetration(const rivulet::Simulation& sim) { return std::max(0.0, -min_distance_to_walls(sim)); }

/// No leak: no fluid particle centre reaches the first layer of wall particles, half a spacing behind the
/// wall plane. The Akinci et al. (2012) wall force of the pressure-projection solvers acts through the
/// particle's own pressure, which is zero for a splashing particle whose neighbourhood is deficient, so
/// such particles settle into the half-spacing gap in front of the wall particles before their density
/// (which includes the wall) reaches rho0 and the solver pushes them back; measured at most 0.2 (2D, a/40)
/// to 0.4 (3D, a/10) spacings past the plane. A particle centre past the first wall layer is a leak.
inline void expect_no_leak(double max_penetration, double spacing, const std::string& what) {
    EXPECT_LT(max_penetration, 0.5 * spacing) << what << ": a fluid particle reached the wall particles ("
                                              << max_penetration / spacing << " spacings past the wall plane)";
}

/// Hydrostatic tank: the average density error at rest stays within the tolerance the solver was given
/// and, with check_pressure, the time-averaged layer pressure follows rho g (H - y) (the weight of the liquid
/// above) within 2% of rho g H, at `support_ratio`; with slope_tolerance > 0 also the least-squares slope of
/// the judged layers' pressure against height within that fraction of rho0 g. The pressure is judged on five
/// runs pooled, with gravity scaled by 1, 1 +- 1e-6 and 1 +- 2e-6: a change at round-off that leaves the
/// physics as it is and draws another settled arrangement. One run's layers near the floor carry the history
/// of a pattern the symmetric pressure force does not see (the layer checkerboard, docs/solvers.md, Known
/// gaps), so its worst layer scatters from run to run (DFSPH with the corrected gradient at support ratio 2,
/// five runs with gravity changed by up to 1e-6 or the spacing by 0.2%: 0.71-2.60% of rho g H); the pooled
/// layers judge what the arrangement gives on average. The density checks apply to every run.
inline void hydrostatic_case(const std::string& solver, double tolerance = 0.001, bool check_pressure = false,
                             double support_ratio = 2.5, double slope_tolerance = 0.0) {
    rivulet::SimulationDef def = hydrostatic_def(solver);
    def.solver.max_density_error = tolerance;  // 0.1%, the default
    // The pressure profile is judged at support radius 2.5 spacings, the core WCSPH hydrostatic validation's
    // own setup (tests/test_validation_hydrostatic.cpp: "the usual WCSPH choice"), so that every solver meets
    // the same physics case. At the default 2 spacings a layer's symmetric SPH pressure force sees only
    // p_(k+1) - p_(k-1), the odd and even layers form two chains coupled only by the wall, and the settled
    // arrangement under-resolves the gradient (the floor-layer checkerboard of docs/solvers.md, Known gaps:
    // +5.8, -3.0, +4.6% of rho g H in DFSPH's first layers). The density-at-rest case (check_pressure false)
    // stays at the default support ratio 2, the one scenes use.
    if (check_pressure) def.fluid.kernel.support_ratio = support_ratio;
    const double settle = 0.6, t_end = 1.0;  // s; settled to max speed ~0.05 m/s by 0.5 s
    // Layer sums of y and p over every step of the settled window, layers one spacing thick (as
    // tests/test_validation_hydrostatic.cpp). Time-averaged: the pressure of a projection solver is the
    // impulse of one step (p = rho kappa with kappa ~ (rho* - rho0) / dt^2), which carries the step's
    // residual compression as well as the hydrostatic load. The tolerance on that residual (0.1% of rho0)
    // leaves single steps tens of per cent off rho0 g (H - y) (measured for DFSPH: -19% to +45% in the floor
    // layer at 0.1% density error, depending on the warm start), while a tank at rest that neither rises
    // nor sinks must carry its weight on average: sum over steps of the pressure impulses = weight x time.
    // WCSPH's pressure is a function of the density, so for it the mean equals each snapshot.
    const double dx = def.particle_spacing, rho0 = def.fluid.rest_density;
    const int bins = static_cast<int>(std::ceil(0.3 / dx));
    std::vector<double> sum_y(bins, 0.0), sum_p(bins, 0.0);
    std::vector<long> count(bins, 0);
    auto accumulate_layers = [&](const rivulet::Simulation& s) {
        const float* x = s.positions();
        const float* p = s.pressures();
        for (size_t i = 0; i < s.fluid_count(); ++i) {
            const int b = std::min(std::max(static_cast<int>(std::floor(x[2 * i + 1] / dx)), 0), bins - 1);
            sum_y[b] += x[2 * i + 1];
            sum_p[b] += p[i];
            ++count[b];
        }
    };
    int samples = 0;  // settled steps over all runs
    double mass = 0.0, support_radius = 0.0;
    const std::vector<double> gravity_scales =
        check_pressure ? std::vector<double>{1.0, 1.0 + 1e-6, 1.0 - 1e-6, 1.0 + 2e-6, 1.0 - 2e-6} : std::vector<double>{1.0};
    for (const double gravity_scale : gravity_scales) {
        SCOPED_TRACE("gravity x " + std::to_string(gravity_scale));
        rivulet::SimulationDef run = def;
        run.gravity[1] *= gravity_scale;
        rivulet::ThreadPoolJobSystem pool(2);
        rivulet::Simulation sim(run, &pool);
        double err_sum = 0.0, reported_max = 0.0;
        int run_samples = 0, unconverged = 0;
        size_t worst_outside = 0;
        while (sim.time() < t_end) {
            const rivulet::StepResult r = sim.step();
            ASSERT_TRUE(r.ok) << r.message;
            if (sim.time() < settle) continue;
            const rivulet::SolverReport rep = sim.solver_report();
            reported_max = std::max(reported_max, rep.density_error);
            if (rep.iterations >= run.solver.max_iterations) ++unconverged;
            err_sum += sim.stats().density_error_avg;
            ++run_samples;
            worst_outside = std::max(worst_outside, count_outside_domain(sim));
            if (check_pressure) accumulate_layers(sim);
        }
        ASSERT_GT(run_samples, 50);
        samples += run_samples;
        mass = sim.particle_mass();
        support_radius = sim.support_radius();
        const double err_avg = err_sum / run_samples;
        std::printf("[%s hydrostatic] gravity x %.6f: %zu particles, %llu steps, mean dt %.2e s; at rest: measured "
                    "average density error %.4f%%, largest reported %.4f%%, %d of %d steps at the iteration limit\n",
                    solver.c_str(), gravity_scale, sim.fluid_count(), static_cast<unsigned long long>(sim.step_count()),
                    sim.time() / sim.step_count(), 100.0 * err_avg, 100.0 * reported_max, unconverged, run_samples);
        // The solver stops when its predicted average compression is within the tolerance, so the reported
        // error is <= tolerance on every step where it did not run out of iterations (none may).
        EXPECT_EQ(unconverged, 0) << "the solver hit solver.max_iterations in a tank at rest";
        EXPECT_LE(reported_max, tolerance);
        // The measured error is the summation density of the positions the step produced; it differs from the
        // solver's first-order prediction by second-order terms (a few % of the error itself): 5% of slack.
        EXPECT_LE(err_avg, 1.05 * tolerance) << "average density error at rest above solver.max_density_error";
        EXPECT_EQ(worst_outside, 0u);
    }
    if (!check_pressure) return;

    // The free surface is the highest layer at least half full on average, plus half a spacing.
    int top = -1;
    for (int b = 0; b < bins; ++b)
        if (count[b] >= 20L * samples) top = b;  // 40 columns: at least half full
    ASSERT_GE(top, 0);
    const double H = sum_y[top] / count[top] + 0.5 * dx;
    // Reference: rho g (H - y) with the fluid's own density, i.e. the weight of the liquid above the layer's
    // centre per unit width, g m (N_above + N_layer / 2) / width, from the time-averaged layer counts. It is
    // what a column at rest must carry whatever its compression, and needs no estimate of where the free
    // surface is (H from the top layer is uncertain by about half a spacing, 1.2% of H here); rho0 g (H - y)
    // is printed beside it. Tolerance 2% of the floor's reference, rho g H. Layers within one
    // support radius plus one spacing of the surface are not judged: the summation density is truncated
    // there, so the solver's pressure, which only counts compression, is zero in the top layer by
    // construction.
    const double width = def.domain.max[0] - def.domain.min[0];
    const double weight_per_particle = kGravity * mass / width;  // Pa per particle above
    std::vector<double> above(bins + 1, 0.0);  // time-averaged particles above the bottom of layer b
    for (int b = bins - 1; b >= 0; --b) above[b] = above[b + 1] + static_cast<double>(count[b]) / samples;
    const double scale = weight_per_particle * above[0];
    double worst = 0.0;
    int judged = 0;
    double sy = 0.0, sp = 0.0, syy = 0.0, syp = 0.0;  // least squares of the layers' p against y
    for (int b = 0; b <= top; ++b) {
        if (count[b] == 0) continue;
        const double y = sum_y[b] / count[b];
        if (H - y <= support_radius + dx) continue;
        const double p_sph = sum_p[b] / count[b];
        const double p_ref = weight_per_particle * (above[b + 1] + 0.5 * static_cast<double>(count[b]) / samples);
        std::printf("[%s hydrostatic] layer y = %.4f m: p = %8.2f Pa, weight above %8.2f Pa (%+.2f%% of rho g H), "
                    "rho0 g (H - y) = %8.2f Pa\n",
                    solver.c_str(), y, p_sph, p_ref, 100.0 * (p_sph - p_ref) / scale, rho0 * kGravity * (H - y));
        worst = std::max(worst, std::abs(p_sph - p_ref));
        ++judged;
        sy += y;
        sp += p_sph;
        syy += y * y;
        syp += y * p_sph;
        EXPECT_LE(std::abs(p_sph - p_ref), 0.02 * scale) << "layer at y = " << y << " m: p = " << p_sph
                                                          << " Pa, weight of the liquid above = " << p_ref << " Pa";
    }
    std::printf("[%s hydrostatic] surface H = %.4f m, rho g H = %.2f Pa; worst layer pressure error %.2f%% of rho g H over %d layers\n",
                solver.c_str(), H, scale, 100.0 * worst / scale, judged);
    EXPECT_GE(judged, 30);
    const double slope = -(judged * syp - sy * sp) / (judged * syy - sy * sy) / (rho0 * kGravity) - 1.0;
    std::printf("[%s hydrostatic] support ratio %.1f: layer pressure slope %+.2f%% off rho0 g\n", solver.c_str(),
                support_ratio, 100.0 * slope);
    if (slope_tolerance > 0.0) {
        EXPECT_LE(std::abs(slope), slope_tolerance) << "pressure slope against rho0 g";
    }
}

/// 2D dam break at a / 40 (3200 particles): the surge front within 10% of Martin & Moyce (1952) for T in
/// [0.8, 3.0] with one global time shift |dT| <= 0.2, and no leak or explosion up to t = 1 s (the surge
/// hits the far wall at T ~ 3.3 and sloshes back).
inline void dam_break_2d_case(const std::string& solver) {
    const double a = 0.146;
    rivulet::SimulationDef def = dam_break_2d(a, 40, 0.4);
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.02;
    set_solver(def, solver);
    const double spacing = def.particle_spacing;
    const std::vector<FrontPoint> experiment = read_martin_moyce();
    ASSERT_GE(experiment.size(), 10u) << "could not read martin_moyce_1952_front.csv";

    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    const double T_of_t = std::sqrt(2.0 * kGravity / a);
    const double T_compare_end = 3.0 + 0.2 + 0.05;
    std::vector<FrontPoint> front;
    size_t worst_outside = 0;
    double vmax = 0.0, err_max = 0.0, err_sum = 0.0, err_avg_max = 0.0, iterations = 0.0, penetration = 0.0;
    int samples = 0;
    const double E0 = total_energy(sim.stats());
    double E_max = E0;
    const std::string err = run_until(sim, 1.0, 1, [&](const rivulet::Simulation& s) {
        const rivulet::Stats st = s.stats();
        if (s.time() * T_of_t <= T_compare_end) front.push_back({s.time() * T_of_t, surge_front(s, 1.5 * spacing, spacing) / a});
        worst_outside = std::max(worst_outside, count_outside_domain(s));
        penetration = std::max(penetration, wall_penetration(s));
        vmax = std::max(vmax, st.max_speed);
        err_max = std::max(err_max, st.density_error_max);
        err_sum += st.density_error_avg;
        err_avg_max = std::max(err_avg_max, st.density_error_avg);
        iterations += s.solver_report().iterations;
        E_max = std::max(E_max, total_energy(st));
        ++samples;
    });
    ASSERT_EQ(err, "") << "the dam break blew up";
    ASSERT_NEAR(front.front().Z, 1.0, 1e-4);
    // Best global shift, as the core's dam-break test (the allowance for the gate's release instant).
    const FrontFit fit = fit_front(front, experiment);
    const double best_shift = fit.shift, best_error = fit.error;
    const double v_fall = std::sqrt(2.0 * kGravity * 2.0 * a);
    std::printf("[%s dam break 2D] %zu particles, %llu steps to 1 s, mean %.1f iterations/step; front: shift dT = "
                "%+.3f, worst error %.1f%%; max speed %.2f m/s (free fall %.2f); density error mean %.3f%%, largest "
                "average %.3f%%, largest single %.2f%%; energy max %+.3f%% of E0; deepest wall penetration %.2f spacings (%zu particles past a wall plane)\n",
                solver.c_str(), sim.fluid_count(), static_cast<unsigned long long>(sim.step_count()), iterations / samples,
                best_shift, 100.0 * best_error, vmax, v_fall, 100.0 * err_sum / samples, 100.0 * err_avg_max, 100.0 * err_max,
                100.0 * (E_max - E0) / E0, penetration / spacing, worst_outside);
    for (const FrontPoint& e : experiment)
        if (e.T >= 0.8 && e.T <= 3.0)
            std::printf("[%s dam break 2D] T = %.2f: Z_exp = %.2f, Z_sph = %.3f\n", solver.c_str(), e.T, e.Z,
                        interpolate(front, e.T + best_shift));
    // 10%: resolution a/40 resolves the front to 2.5% of Z = 1; the rest covers the experiment's
    // run-to-run scatter and the free-slip floor (see tests/test_validation_dam_break.cpp).
    EXPECT_LE(best_error, 0.10) << "surge front off Martin & Moyce by more than 10% (best shift " << best_shift << ")";
    expect_no_leak(penetration, spacing, "2D dam break");
    // No explosion: the jet of the impact on the far wall runs up at up to ~2.9x the free-fall speed
    // sqrt(2 g 2a) at this resolution in every solver (measured: WCSPH 6.98 m/s, PCISPH 6.22, IISPH 6.10;
    // free fall 2.39); 3.5x is a blow-up, not physics. The closed tank cannot gain energy beyond the 1% of
    // the energy test.
    EXPECT_LE(vmax, 3.5 * v_fall);
    EXPECT_LE(E_max - E0, 0.01 * E0);
    // Incompressible: the average compression, over the run, stays within twice the tolerance, and at every
    // instant within 10x (the impact on the far wall is a few steps where the iteration limit is reached).
    // The largest single-particle compression (printed) is not judged: one particle hit by the jet reaches
    // 10-20% in WCSPH as well.
    EXPECT_LE(err_sum / samples, 2.0 * def.solver.max_density_error);
    EXPECT_LE(err_avg_max, 10.0 * def.solver.max_density_error);
}

/// The 3D dam break of the solver cases: the core's column (dam_break_3d, a = 0.146 m at a/10, 2000 particles)
/// with artificial viscosity alpha = 0.02.
inline rivulet::SimulationDef dam_break_3d_def(const std::string& solver) {
    rivulet::SimulationDef def = dam_break_3d(0.146, 10, 0.35);
    def.description = "3D dam break, solver validation";
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.02;
    set_solver(def, solver);
    return def;
}

/// A small 3D dam break (the core's case: a / 10, 2000 particles, 0.6 s): no leak, no explosion.
inline void dam_break_3d_case(const std::string& solver) {
    const rivulet::SimulationDef def = dam_break_3d_def(solver);
    const double a = def.domain.max[2];  // the column's width (m)
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    ASSERT_EQ(sim.fluid_count(), 2000u);
    const double E0 = total_energy(sim.stats());
    double E_max = E0, v_max = 0.0, err_sum = 0.0, x_max = 0.0, penetration = 0.0;
    size_t worst_outside = 0;
    int samples = 0;
    const std::string err = run_until(sim, 0.6, 1, [&](const rivulet::Simulation& s) {
        const rivulet::Stats st = s.stats();
        E_max = std::max(E_max, total_energy(st));
        v_max = std::max(v_max, st.max_speed);
        err_sum += st.density_error_avg;
        ++samples;
        worst_outside = std::max(worst_outside, count_outside_domain(s));
        penetration = std::max(penetration, wall_penetration(s));
        const float* x = s.positions();
        for (size_t i = 0; i < s.fluid_count(); ++i) x_max = std::max(x_max, double(x[3 * i]));
    });
    ASSERT_EQ(err, "") << "the 3D dam break blew up";
    const double v_fall = std::sqrt(2.0 * kGravity * 2.0 * a);
    std::printf("[%s dam break 3D] %zu fluid + %zu boundary particles, %llu steps; max speed %.2f m/s; mean density "
                "error %.3f%%; energy max %+.3f%% of E0; front x = %.3f m; deepest wall penetration %.2f spacings (%zu "
                "particles past a wall plane)\n",
                solver.c_str(), sim.fluid_count(), sim.boundary_count(), static_cast<unsigned long long>(sim.step_count()),
                v_max, 100.0 * err_sum / samples, 100.0 * (E_max - E0) / E0, x_max, penetration / def.particle_spacing,
                worst_outside);
    std::vector<float> rho(sim.densities(), sim.densities() + sim.fluid_count());
    std::nth_element(rho.begin(), rho.begin() + rho.size() / 2, rho.end());
    const double median_density = rho[rho.size() / 2];
    std::printf("[%s dam break 3D] median density at t = 0.6 s %.1f kg/m^3\n", solver.c_str(), median_density);
    expect_no_leak(penetration, def.particle_spacing, "3D dam break");
    // Volume: an incompressible solver keeps the liquid near rest density. In this coarse case (10 particles
    // across the column) many particles sit in the splash or at the free surface, whose kernel sums are
    // deficient, so the median ends below rest even for solvers that hold their volume: measured PCISPH 959,
    // DFSPH 968, IISPH 970, PBF 1000.5 kg/m^3. A DFSPH whose expanded regions never recompress ends at 894.7:
    // 0.94 rho0 lies between the two, 2% below the lowest volume-holding solver.
    EXPECT_GE(median_density, 0.94 * def.fluid.rest_density);
    // The impact jet: measured 6.1 m/s for PCISPH and IISPH, 5.5 m/s for WCSPH (2.3 to 2.6x free fall);
    // 3.5x, as in 2D, is an explosion.
    EXPECT_LE(v_max, 3.5 * v_fall);
    EXPECT_LE(E_max - E0, 0.01 * E0);
    EXPECT_LE(err_sum / samples, 2.0 * def.solver.max_density_error);  // as in 2D
    EXPECT_GT(x_max, 3.5 * a);  // the surge really crossed the tank
}

/// The core's closed-tank slosh (0.1 m x 0.15 m column in a closed 0.3 m x 0.2 m box, 600 particles,
/// viscosity on, 3 s): mechanical energy never rises by more than 1% of E0.
inline void energy_case(const std::string& solver) {
    rivulet::SimulationDef def;
    def.description = "closed-tank slosh, solver validation";
    def.dimension = 2;
    def.particle_spacing = 0.005;
    def.gravity = {0.0, -kGravity, 0.0};
    def.domain.min = {0.0, 0.0, 0.0};
    def.domain.max = {0.3, 0.2, 0.0};
    rivulet::FluidBlockDef column;
    column.min = {0.0, 0.0, 0.0};
    column.max = {0.1, 0.15, 0.0};
    def.fluid_blocks = {column};
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.02;
    set_solver(def, solver);
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    const double E0 = total_energy(sim.stats());
    double E_max = E0, t_at_max = 0.0, penetration = 0.0;
    const std::string err = run_until(sim, 3.0, 1, [&](const rivulet::Simulation& s) {
        const double E = total_energy(s.stats());
        if (E > E_max) {
            E_max = E;
            t_at_max = s.time();
        }
        penetration = std::max(penetration, wall_penetration(s));
    });
    ASSERT_EQ(err, "") << "the closed tank blew up";
    const double E_end = total_energy(sim.stats());
    std::printf("[%s energy] %llu steps; max %+.3f%% of E0 at t = %.3f s, end %+.2f%%\n", solver.c_str(),
                static_cast<unsigned long long>(sim.step_count()), 100.0 * (E_max - E0) / E0, t_at_max,
                100.0 * (E_end - E0) / E0);
    // 1% of E0 is 1.5% of the energy the collapse releases (see test_validation_energy.cpp); an
    // incompressible solver stores no elastic energy, so any gain is numerical.
    EXPECT_LE(E_max - E0, 0.01 * E0) << "the closed tank gained energy at t = " << t_at_max << " s";
    EXPECT_LT(E_end, 0.9 * E0) << "no dissipation: did the column collapse?";
    expect_no_leak(penetration, def.particle_spacing, "closed tank");
}

/// Convergence: from the same state (the 2D dam break at t = 0.12 s, the surge running along the floor),
/// one step with an increasing iteration limit reaches a lower density error until the tolerance is met.
inline void convergence_case(const std::string& solver) {
    const double a = 0.146;
    rivulet::SimulationDef def = dam_break_2d(a, 40, 0.4);
    set_solver(def, solver);
    const double tolerance = def.solver.max_density_error;
    const int limits[] = {1, 3, 9, 27, 81};
    std::vector<double> reached;
    std::vector<int> used;
    rivulet::ThreadPoolJobSystem pool(2);
    for (int limit : limits) {
        rivulet::Simulation sim(def, &pool);  // deterministic: every run reaches the same state
        ASSERT_EQ(run_until(sim, 0.12, 1000), "");
        rivulet::SimulationDef d = sim.def();
        d.solver.min_iterations = 1;
        d.solver.max_iterations = limit;
        sim.update(d);
        ASSERT_TRUE(sim.step().ok);
        reached.push_back(sim.solver_report().density_error);
        used.push_back(sim.solver_report().iterations);
        std::printf("[%s convergence] max_iterations %3d: %3d used, density error %.4f%%\n", solver.c_str(), limit,
                    used.back(), 100.0 * reached.back());
    }
    // One iteration must not suffice (else the test could not fail), the error must fall strictly while
    // the limit binds, and the largest limit must reach the tolerance.
    EXPECT_GT(reached.front(), tolerance);
    for (size_t k = 1; k < reached.size(); ++k) {
        // The previous run had converged (below its limit, or exactly at it: then the run with the larger
        // limit stops at the same iteration): nothing left to lower.
        if (used[k - 1] < limits[k - 1] || used[k] == used[k - 1]) break;
        EXPECT_LT(reached[k], reached[k - 1]) << "raising max_iterations to " << limits[k] << " did not lower the error";
    }
    EXPECT_LE(reached.back(), tolerance);
}

/// The 2D dam break (a/25) against a box obstacle on the floor, run past the impact on the far wall: no
/// particle leaks into the walls or enters the obstacle, and no particle is compressed anywhere near
/// solver.blowup_density_error.
inline void obstacle_2d_case(const std::string& solver) {
    const double a = 0.146;
    rivulet::SimulationDef def = dam_break_2d(a, 25, 0.4);
    rivulet::ObstacleDef box;
    box.shape = "box";
    box.min = {2.2 * a, 0.0, 0.0};
    box.max = {2.5 * a, 0.3 * a, 0.0};
    def.obstacles = {box};
    set_solver(def, solver);
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    size_t worst_outside = 0;
    double worst_density = 0.0, deepest = 0.0;  // deepest: penetration (m) past the box surface
    const std::string err = run_until(sim, 0.8, 5, [&](const rivulet::Simulation& s) {
        worst_outside = std::max(worst_outside, count_leaked_through_walls(s));
        worst_density = std::max(worst_density, s.stats().density_error_max);
        const float* x = s.positions();
        for (size_t i = 0; i < s.fluid_count(); ++i)
            if (x[2 * i] > box.min[0] && x[2 * i] < box.max[0] && x[2 * i + 1] < box.max[1])
                deepest = std::max(deepest, std::min({x[2 * i] - box.min[0], box.max[0] - x[2 * i], box.max[1] - x[2 * i + 1]}));
    });
    ASSERT_EQ(err, "");
    EXPECT_EQ(worst_outside, 0u);
    std::printf("[%s obstacle] deepest fluid particle %.2f spacings past the box surface; largest single compression %.2f%%\n",
                solver.c_str(), deepest / def.particle_spacing, 100.0 * worst_density);
    // The same leak criterion as the domain walls (expect_no_leak): a centre in the half-spacing gap between
    // the surface and the box's first particle layer touches the obstacle; one past that layer is inside it.
    expect_no_leak(deepest, def.particle_spacing, "box obstacle");
    // Explosion: the largest single-particle compression stays well below solver.blowup_density_error (0.3).
    // At the impact it is chaotic, as the solves converge on the mean compression: gravity scaled by
    // 1 +- 1e-6 or 1 + 1e-5 moves it over 5-17% (DFSPH, IISPH, PCISPH; measured 2026-12-24). Bound: two
    // thirds of the blow-up threshold.
    EXPECT_LT(worst_density, 2.0 / 3.0 * def.solver.blowup_density_error);
}

/// solver.cache_gradients = false (W'(r)/r recomputed at every visit instead of kept per listed pair) must
/// give the run that the kept factors give, with less memory: a 3D dam break (a/10, 2000 particles, walls
/// and the collapse) for 150 steps both ways. The recomputation evaluates the same expression on the same
/// offsets (Kernel::value_and_factor4 on the distance summed over the axes in order), so on this build the
/// runs are identical to the bit; the tolerance, 1e-6 of a spacing, only leaves room for a compiler that
/// contracts the two sites' multiply-adds differently (differences of a float ulp that the dynamics may
/// amplify over the steps). A wrong factor (a missing lane, a stale offset) moves particles by far more.
inline void recomputed_gradients_case(const std::string& solver) {
    rivulet::SimulationDef def = dam_break_3d_def(solver);
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation kept(def, &pool);
    def.solver.cache_gradients = false;
    rivulet::Simulation recomputed(def, &pool);
    for (int k = 0; k < 150; ++k) {
        const rivulet::StepResult r1 = kept.step(), r2 = recomputed.step();
        ASSERT_TRUE(r1.ok) << r1.message;
        ASSERT_TRUE(r2.ok) << r2.message;
    }
    ASSERT_EQ(kept.fluid_count(), recomputed.fluid_count());
    double worst = 0.0;
    for (size_t k = 0; k < 3 * kept.fluid_count(); ++k)
        worst = std::max(worst, static_cast<double>(std::abs(kept.positions()[k] - recomputed.positions()[k])));
    std::printf("[%s gradients] after %llu steps (t = %.3f s): largest position difference %.3e m; memory %zu B kept, "
                "%zu B recomputed\n",
                solver.c_str(), static_cast<unsigned long long>(kept.step_count()), kept.time(), worst,
                kept.memory_bytes(), recomputed.memory_bytes());
    EXPECT_DOUBLE_EQ(kept.time(), recomputed.time());
    EXPECT_LE(worst, 1e-6 * def.particle_spacing);
    EXPECT_LT(recomputed.memory_bytes(), kept.memory_bytes());
}

/// Steps shortened to land on output times (what `rivulet run` and the web page do every frame) must not
/// disturb the next full step: frames every 0.02 s to t = 2 s of the 5 mm dam break (past the impact on the
/// far wall and the run-up), no particle out of the box, largest single compression below 10%. Measured for
/// DFSPH: with its density warm start (kappa ~ 1/dt^2) applied unscaled over a step 100x longer the run blew up
/// at t = 0.82 s (density error 0.42). For PCISPH it guards the rescaling of the steady pressure's warm start
/// by dt_last / dt.
inline void short_steps_case(const std::string& solver) {
    rivulet::SimulationDef def = dam_break_2d(0.146, 29, 0.4);
    def.particle_spacing = 0.005;  // scenes/dam_break_2d.json at --set particle_spacing=0.005
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.02;
    set_solver(def, solver);
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    for (int frame = 1; frame <= 100; ++frame) {
        const rivulet::StepResult r = sim.advance_to(0.02 * frame);
        ASSERT_TRUE(r.ok) << r.message;
    }
    EXPECT_EQ(count_outside_domain(sim), 0u);
    EXPECT_LT(sim.stats().density_error_max, 0.1);
}

/// The same, isolated: the settled hydrostatic tank (0.6 s), one step of 1 us, then 20 free steps, against a
/// control run of the same tank without the 1 us step (runs are deterministic, so the two are the same state
/// up to the short step). The short step may not raise the largest speed of the 20 steps above twice the
/// control's: the tank is not exactly still at support ratio 2 (DFSPH's largest speed rises from 0.015 to
/// 0.027 m/s in those 20 steps without the short step, a slow oscillation that decays by t = 2 s), so the
/// short step's effect is measured against the tank itself. Measured (the ratios to the control are in the
/// solvers' test files): DFSPH 1.55x, 15x with the warm starts applied unscaled after the short step; PCISPH
/// 0.75-1.15x, 55x without the dt / dt_free scaling of its density correction.
inline void tiny_step_case(const std::string& solver) {
    rivulet::SimulationDef def = hydrostatic_def(solver);
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool), control(def, &pool);
    ASSERT_TRUE(sim.advance_to(0.6).ok);
    ASSERT_TRUE(control.advance_to(0.6).ok);
    ASSERT_TRUE(sim.advance_to(sim.time() + 1e-6).ok);
    double fastest = 0.0, fastest_control = 0.0;
    for (int k = 0; k < 20; ++k) {
        const rivulet::StepResult r = sim.step();
        ASSERT_TRUE(r.ok) << r.message;
        ASSERT_TRUE(control.step().ok);
        fastest = std::max(fastest, sim.stats().max_speed);
        fastest_control = std::max(fastest_control, control.stats().max_speed);
    }
    std::printf("[%s tiny step] largest speed of the 20 steps after the 1 us step %.4f m/s, without it %.4f m/s\n",
                solver.c_str(), fastest, fastest_control);
    EXPECT_LT(fastest, 2.0 * std::max(fastest_control, 0.01));
}

/// The validation tank at the default support ratio 2 (validation/hydrostatic_tank_2d/scene.json: 0.2 m of
/// water across the dam_break_2d tank, 7.3 mm spacing, 2,160 particles, artificial viscosity alpha = 0.02)
/// from rest to t = 2 s, five times, with gravity scaled by 1, 1 +- 1e-6 and 1 +- 2e-6 (each a rounding-only
/// change that draws another settled arrangement): in the last half second no particle may be faster than
/// sqrt(2 g dx) = 0.38 m/s, the speed of a free fall through one spacing (deep_tank_case below). The deep
/// tanks run at support ratio 2.5; this tank is the scenes' default, where DFSPH without the damping of its
/// reversing Jacobi increments pops at 0.33-0.51 m/s (docs/solvers.md, Known gaps, DFSPH's rules). The solvers'
/// test files give their measured largest speeds.
inline void default_support_tank_case(const std::string& solver) {
    for (const double gravity_scale : {1.0, 1.0 + 1e-6, 1.0 - 1e-6, 1.0 + 2e-6, 1.0 - 2e-6}) {
        SCOPED_TRACE("gravity x " + std::to_string(gravity_scale));
        rivulet::SimulationDef def =
            rivulet::load_scene(std::string(RIVULET_TEST_DATA_DIR) + "/../../validation/hydrostatic_tank_2d/scene.json", {});
        set_solver(def, solver);
        def.gravity[1] *= gravity_scale;
        rivulet::ThreadPoolJobSystem pool(2);
        rivulet::Simulation sim(def, &pool);
        const double limit = std::sqrt(2.0 * kGravity * def.particle_spacing);
        double fastest = 0.0;
        while (sim.time() < 2.0) {
            const rivulet::StepResult r = sim.step();
            ASSERT_TRUE(r.ok) << r.message;
            if (sim.time() >= 1.5) fastest = std::max(fastest, sim.stats().max_speed);
        }
        std::printf("[%s default-support tank, gravity x %.6f] largest speed over t = 1.5-2 s: %.4f m/s (limit %.3f m/s)\n",
                    solver.c_str(), gravity_scale, fastest, limit);
        EXPECT_LT(fastest, limit) << "a particle of the tank at rest left its layer";
    }
}

/// The shipped scenes/hydrostatic_2d.json (4 mm, 50 x 50 particles, artificial viscosity alpha = 0.05,
/// support ratio 2.5), run as `rivulet run` does to its end time of 2 s with a frame every 0.05 s (steps
/// that land on output times included). It must not blow up, and in the last half second no particle may
/// be faster than sqrt(2 g dx) = 0.28 m/s, the speed a particle gains falling freely through one particle
/// spacing: a particle of a tank at rest that reaches it is leaving its layer, the disorder that grows into
/// a blow-up (DFSPH's at t = 1.1 s without the damping of its Jacobi reversals). Run three times: as shipped, at
/// 3.99 mm (50 x 50 particles leaving a 0.5 mm gap at the right wall; every rounding changes) and with gravity scaled by
/// 1 + 1e-6 (a rounding-only change), each of which must pass: a tank whose rest depends on the last bit of
/// its rounding is marginal, not at rest (DFSPH with a density warm start at walls: 0.028, 0.63 and 0.61
/// m/s, and 7 of 12 such variants failed). Two more start with a wall gap: at 4.01 and 4.02 mm the tank holds 49
/// particles per row and column, a gap of 3.5-4.5 mm (about one spacing) at the right wall and the top,
/// so the block first collapses into it; it must then settle as well, and stay at rest density: the mean
/// density of the particles below y = 0.15 m (away from the free surface, whose kernel sums are deficient)
/// within 1% of rest at t = 2 s. 1% is ten times the solvers' mean-compression tolerance (0.1%): a
/// disordered arrangement at rest spacing sums to within a few tenths of a per cent of rest (measured
/// 997-1000 kg/m^3 for the passing solvers), and the failure it catches is a tank that stays expanded
/// (a DFSPH whose expanded regions never recompress: 948-958 kg/m^3, 0.64 and 0.73 m/s). The solvers' test
/// files give their measured largest speeds. The variants run at the default solver.max_divergence_error
/// (1e-3) but one: 3.98 mm (a 1 mm gap at the right wall) at the shipped scene's 1e-4, where DFSPH's
/// divergence solve once diverged and blew the tank up at t = 0.0135 s.
/// Run for DFSPH, PCISPH and IISPH; PBF (0.104 m/s, shipped variant) passes too
/// but takes 108 s (2 threads, loaded machine): its step costs ~60 iterations here.
inline void deep_tank_case(const std::string& solver) {
    struct Variant {
        const char* name;
        double spacing;               // m
        double gravity_scale;         // on kGravity
        double max_divergence_error;  // solver.max_divergence_error (DFSPH only)
    };
    const Variant variants[] = {{"shipped", 0.004, 1.0, 1e-3},
                                {"3.99 mm", 0.00399, 1.0, 1e-3},
                                {"g x (1 + 1e-6)", 0.004, 1.0 + 1e-6, 1e-3},
                                {"4.01 mm, wall gap", 0.00401, 1.0, 1e-3},
                                {"4.02 mm, wall gap", 0.00402, 1.0, 1e-3},
                                {"3.98 mm, max_divergence_error 1e-4", 0.00398, 1.0, 1e-4}};
    for (const Variant& variant : variants) {
        SCOPED_TRACE(variant.name);
        rivulet::SimulationDef def = hydrostatic_def(solver);
        def.particle_spacing = variant.spacing;
        def.gravity = {0.0, -kGravity * variant.gravity_scale, 0.0};
        def.fluid.viscosity.alpha = 0.05;
        def.fluid.kernel.support_ratio = 2.5;
        def.solver.max_divergence_error = variant.max_divergence_error;
        rivulet::ThreadPoolJobSystem pool(2);
        rivulet::Simulation sim(def, &pool);
        const double limit = std::sqrt(2.0 * kGravity * def.particle_spacing);
        double fastest = 0.0;
        for (int frame = 1; frame <= 40; ++frame) {
            const rivulet::StepResult r = sim.advance_to(0.05 * frame);
            ASSERT_TRUE(r.ok) << r.message;
            if (sim.time() > 1.5) fastest = std::max(fastest, sim.stats().max_speed);
        }
        double interior = 0.0;
        size_t counted = 0;
        for (size_t i = 0; i < sim.fluid_count(); ++i)
            if (sim.positions()[2 * i + 1] < 0.15) {
                interior += sim.densities()[i];
                ++counted;
            }
        ASSERT_GT(counted, 0u);
        interior /= static_cast<double>(counted) * def.fluid.rest_density;
        const double penetration = wall_penetration(sim);
        std::printf("[%s deep tank, %s] largest speed over t = 1.5-2 s: %.4f m/s (limit %.3f m/s); mean density "
                    "below y = 0.15 m %.4f of rest; deepest particle %.2f spacings past a wall plane\n",
                    solver.c_str(), variant.name, fastest, limit, interior, penetration / def.particle_spacing);
        EXPECT_LT(fastest, limit);
        EXPECT_NEAR(interior, 1.0, 0.01);
        // The leak criterion of the other wall cases (expect_no_leak, above): a centre in the half-spacing gap
        // in front of the first wall layer touches the wall. A stricter test, no centre past the wall plane
        // (count_outside_domain), fails a corner particle of IISPH's 4.02 mm variant at t = 2 s by a fraction
        // of that gap while the tank is at rest by every other measure.
        expect_no_leak(penetration, def.particle_spacing, "deep tank");
    }
}

}  // namespace rivulet_solver_cases

namespace rivulet_solver_cases {

/// A compressed start: scenes/pressure_wave_2d.json (5 mm; a 0.25 m x 0.2 m block packed at 0.95 of the
/// spacing, 11% above rest density, beside 0.1 m of water at rest spacing; artificial viscosity alpha = 0.05)
/// with the solver named, to t = 0.3 s: the block expands and drives a wave into the shallow water. It must
/// not blow up, leak (expect_no_leak), bring the mean compression back to within twice the
/// tolerance once the start is relaxed (t >= 0.1 s) and stay below 3.5 x the free-fall speed of the block's
/// height, sqrt(2 g 0.2 m) (the dam breaks' explosion bound). Measured to 2 s (`rivulet run pressure_wave_2d
/// --set solver.name=...`): largest speeds PCISPH 2.14, IISPH 1.96, DFSPH 3.39 m/s. A projection solver that
/// removes the whole 11% in one step blows up in step 1 (start_density(), pressure_solver.h).
inline void compressed_start_case(const std::string& solver) {
    rivulet::SimulationDef def;
    def.description = "compressed start (pressure_wave_2d), solver validation";
    def.dimension = 2;
    def.particle_spacing = 0.005;
    def.gravity = {0.0, -kGravity, 0.0};
    def.domain.min = {0.0, 0.0, 0.0};
    def.domain.max = {1.0, 0.4, 0.0};
    rivulet::FluidBlockDef block, shallow;
    block.min = {0.0, 0.0, 0.0};
    block.max = {0.25, 0.2, 0.0};
    block.spacing_scale = 0.95;
    shallow.min = {0.25, 0.0, 0.0};
    shallow.max = {1.0, 0.1, 0.0};
    def.fluid_blocks = {block, shallow};
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.05;
    set_solver(def, solver);
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    double start_max = 0.0, start_avg = 0.0, vmax = 0.0, relaxed_avg = 0.0;
    {
        const rivulet::Stats st = sim.stats();
        start_max = st.density_error_max;
        start_avg = st.density_error_avg;
    }
    double penetration = 0.0;
    const std::string err = run_until(sim, 0.3, 1, [&](const rivulet::Simulation& s) {
        const rivulet::Stats st = s.stats();
        vmax = std::max(vmax, st.max_speed);
        if (s.time() >= 0.1) relaxed_avg = std::max(relaxed_avg, st.density_error_avg);
        penetration = std::max(penetration, wall_penetration(s));
    });
    std::printf("[%s compressed start] %zu particles, start compression %.2f%% largest, %.2f%% mean; %llu steps to "
                "t = %.3f s; largest speed %.2f m/s; largest mean compression after 0.1 s %.3f%%; deepest wall penetration %.2f spacings\n",
                solver.c_str(), sim.fluid_count(), 100.0 * start_max, 100.0 * start_avg,
                static_cast<unsigned long long>(sim.step_count()), sim.time(), vmax, 100.0 * relaxed_avg, penetration / def.particle_spacing);
    ASSERT_EQ(err, "") << "the compressed start blew up";
    ASSERT_GT(start_max, 0.1);  // the case really starts compressed
    expect_no_leak(penetration, def.particle_spacing, "compressed start");
    EXPECT_LE(relaxed_avg, 2.0 * def.solver.max_density_error);
    EXPECT_LE(vmax, 3.5 * std::sqrt(2.0 * kGravity * 0.2));
}

/// A deep column at the default solver.dt_max = 2 ms: the 2D dam break at a / 100 (1.46 mm, a column 200
/// particle layers high, 20,000 particles), the scene's viscosity, run to t = 0.05 s (the collapse under
/// way). A Jacobi pressure solve carries pressure about one support radius per iteration, so with 2 ms steps
/// the column compresses faster than 100 iterations can push back: without solver.adaptive_dt (measured:
/// `--set solver.adaptive_dt=false`, on the shipped dam_break_2d at this spacing) DFSPH blew up at
/// t = 0.020 s (step 13) and IISPH at t = 0.021 s (step 14), both at solver.blowup_density_error = 30% compression, after density solves that ended at
/// solver.max_iterations for several steps. The limit of solvers/convergence_dt.h must carry the start:
/// no blow-up, the mean compression at the end within 2x the tolerance (the solve's reach: it may end a
/// step at max_iterations, and the next steps are shortened until it converges), and no particle faster
/// than free fall from the column's top, sqrt(2 g 2a) = 2.39 m/s (the potential energy bounds every speed
/// of a fluid that does not gain energy; at t = 0.05 s a free fall reaches only g t = 0.49 m/s).
inline void deep_column_case(const std::string& solver, int layers_per_a = 100) {
    const double a = 0.146;
    rivulet::SimulationDef def = dam_break_2d(a, layers_per_a, 0.4);
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.02;
    set_solver(def, solver);
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    double vmax = 0.0, dt_min = 1.0;
    int unconverged = 0;
    const std::string err = run_until(sim, 0.05, 1, [&](const rivulet::Simulation& s) {
        vmax = std::max(vmax, s.stats().max_speed);
        if (s.step_count() > 0) dt_min = std::min(dt_min, s.last_dt());
        if (s.solver_report().iterations >= def.solver.max_iterations) ++unconverged;
    });
    const double end_avg = sim.stats().density_error_avg;
    std::printf("[%s deep column] %zu particles, %llu steps to t = %.3f s (shortest %.3g s), %d steps at max_iterations; "
                "mean compression at the end %.3f%%; largest speed %.2f m/s\n",
                solver.c_str(), sim.fluid_count(), static_cast<unsigned long long>(sim.step_count()), sim.time(), dt_min,
                unconverged, 100.0 * end_avg, vmax);
    ASSERT_EQ(err, "") << "the deep column blew up";
    EXPECT_LE(end_avg, 2.0 * def.solver.max_density_error);
    EXPECT_LE(vmax, std::sqrt(2.0 * kGravity * 2.0 * a));
}

/// The iterations a solver's solves took on a column 60 layers deep (the Martin & Moyce tank, 7,200 particles)
/// from rest to t = 0.05 s, at solver.chebyshev_rho = rho (the Chebyshev tests of DFSPH and IISPH). Checks
/// that the run reaches the end and ends within 2x the solver's tolerance (as deep_column_case).
struct DeepColumnIterations {
    long iterations = 0;         ///< SolverReport::iterations summed over the steps (the density solve).
    long second_iterations = 0;  ///< SolverReport::divergence_iterations summed (DFSPH's divergence, IISPH's steady solve).
    long steps = 0;
    double end_error = 0.0;      ///< Mean compression at the end (fraction).
};
inline DeepColumnIterations deep_column_iterations(const std::string& solver, double rho) {
    rivulet::SimulationDef def = dam_break_2d(0.146, 60, 0.4);
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.02;
    set_solver(def, solver);
    def.solver.chebyshev_rho = rho;
    rivulet::ThreadPoolJobSystem pool(2);
    rivulet::Simulation sim(def, &pool);
    DeepColumnIterations out;
    const std::string err = run_until(sim, 0.05, 1, [&](const rivulet::Simulation& s) {
        if (s.step_count() == 0) return;
        out.iterations += s.solver_report().iterations;
        out.second_iterations += s.solver_report().divergence_iterations;
        ++out.steps;
    });
    EXPECT_EQ(err, "") << solver << ", rho = " << rho;
    out.end_error = sim.stats().density_error_avg;
    EXPECT_LE(out.end_error, 2.0 * def.solver.max_density_error) << solver << ", rho = " << rho;
    return out;
}

}  // namespace rivulet_solver_cases
