// Shared helpers of the physics validation tests (tests/test_validation_*.cpp). Everything goes through
// the public API in src/rivulet/simulation.h; nothing here reaches into the core's internals.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "simulation.h"

namespace rivulet_validation {

/// Free-fall acceleration used by every validation case (m/s^2).
constexpr double kGravity = 9.81;

/// Total mechanical energy (kinetic + potential, J/m in 2D, J in 3D) of a Stats record.
inline double total_energy(const rivulet::Stats& s) { return s.kinetic_energy + s.potential_energy; }

/// Number of fluid particles outside the closed domain box (strictly: any coordinate below min or above
/// max). Walls are boundary particles; a correct solver keeps every fluid particle inside by the physics
/// alone.
inline size_t count_outside_domain(const rivulet::Simulation& sim) {
    const int D = sim.dimension();
    const rivulet::BoxDef& box = sim.def().domain;
    const float* x = sim.positions();
    size_t outside = 0;
    for (size_t i = 0; i < sim.fluid_count(); ++i) {
        bool out = false;
        for (int k = 0; k < D; ++k) {
            const double v = x[i * D + k];
            if (!(v >= box.min[k] && v <= box.max[k])) out = true;  // also catches NaN
        }
        if (out) ++outside;
    }
    return outside;
}

/// Number of fluid particles that have leaked into or through a wall: centre more than half a spacing
/// beyond a wall face, i.e. past the centre plane of the first layer of wall particles (which sit half a
/// spacing behind the face). In violent impacts a splash particle can touch the face itself, overlapping
/// the wall by less than its own radius; that is contact, not a leak.
inline size_t count_leaked_through_walls(const rivulet::Simulation& sim) {
    const int D = sim.dimension();
    const rivulet::BoxDef& box = sim.def().domain;
    const double half = 0.5 * sim.def().particle_spacing;
    const float* x = sim.positions();
    size_t leaked = 0;
    for (size_t i = 0; i < sim.fluid_count(); ++i) {
        bool out = false;
        for (int k = 0; k < D; ++k) {
            const double v = x[i * D + k];
            if (!(v >= box.min[k] - half && v <= box.max[k] + half)) out = true;  // also catches NaN
        }
        if (out) ++leaked;
    }
    return leaked;
}

/// Pressure averaged over a probe band one support radius deep centred at height y (2D), and the band's
/// mean height: the smallest depth over which SPH resolves a field (see the core hydrostatic test).
inline void probe_pressure(const rivulet::Simulation& sim, double y, double& band_y, double& band_p) {
    const double half = 0.5 * sim.support_radius();
    const float* x = sim.positions();
    const float* p = sim.pressures();
    double sy = 0.0, sp = 0.0;
    int n = 0;
    for (size_t i = 0; i < sim.fluid_count(); ++i)
        if (std::abs(x[2 * i + 1] - y) < half) {
            sy += x[2 * i + 1];
            sp += p[i];
            ++n;
        }
    band_y = n ? sy / n : y;
    band_p = n ? sp / n : 0.0;
}

/// The q-quantile (0..1) of the fluid particles' speeds (m/s).
inline double speed_quantile(const rivulet::Simulation& sim, double q) {
    const int D = sim.dimension();
    const float* v = sim.velocities();
    std::vector<double> s(sim.fluid_count());
    for (size_t i = 0; i < s.size(); ++i) {
        double v2 = 0.0;
        for (int k = 0; k < D; ++k) v2 += double(v[i * D + k]) * v[i * D + k];
        s[i] = std::sqrt(v2);
    }
    if (s.empty()) return 0.0;
    const size_t k = std::min(s.size() - 1, static_cast<size_t>(q * static_cast<double>(s.size())));
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k), s.end());
    return s[k];
}

/// Smallest distance (m) from a fluid particle to a domain wall plane.
inline double min_distance_to_walls(const rivulet::Simulation& sim) {
    const int D = sim.dimension();
    const rivulet::BoxDef& box = sim.def().domain;
    const float* x = sim.positions();
    double d = 1e300;
    for (size_t i = 0; i < sim.fluid_count(); ++i)
        for (int k = 0; k < D; ++k) d = std::min({d, x[i * D + k] - box.min[k], box.max[k] - x[i * D + k]});
    return d;
}

/// Fluid positions (or any per-particle vector field) reordered by stable id: out[id * D + k].
inline std::vector<float> by_id(const rivulet::Simulation& sim, const float* field) {
    const int D = sim.dimension();
    const uint32_t* ids = sim.ids();
    std::vector<float> out(sim.fluid_count() * D);
    for (size_t i = 0; i < sim.fluid_count(); ++i)
        for (int k = 0; k < D; ++k) out[size_t(ids[i]) * D + k] = field[i * D + k];
    return out;
}

/// FNV-1a 64-bit hash of the fluid state (positions then velocities, in id order, raw float bits).
inline uint64_t state_hash(const rivulet::Simulation& sim) {
    uint64_t h = 1469598103934665603ull;
    auto mix = [&](const std::vector<float>& v) {
        const unsigned char* p = reinterpret_cast<const unsigned char*>(v.data());
        for (size_t i = 0; i < v.size() * sizeof(float); ++i) {
            h ^= p[i];
            h *= 1099511628211ull;
        }
    };
    mix(by_id(sim, sim.positions()));
    mix(by_id(sim, sim.velocities()));
    return h;
}

/// Steps `sim` until time() >= t_end, calling `each(sim)` after every `every`-th step (and once at the
/// start). Returns "" on success, else the blow-up message of the failing step.
inline std::string run_until(rivulet::Simulation& sim, double t_end, int every,
                             const std::function<void(const rivulet::Simulation&)>& each = nullptr) {
    if (each) each(sim);
    int n = 0;
    while (sim.time() < t_end) {
        const rivulet::StepResult r = sim.step();
        if (!r.ok) return r.message.empty() ? std::string("step failed without a message") : r.message;
        if (each && ++n % every == 0) each(sim);
    }
    return "";
}

/// The 2D dam break of Martin & Moyce (1952): a column a wide and 2a high against the left wall of a tank
/// 4a wide (floor y = 0, left wall x = 0), at spacing a / `layers_per_a`.
inline rivulet::SimulationDef dam_break_2d(double a, int layers_per_a, double tank_height) {
    rivulet::SimulationDef def;
    def.solver.name = "wcsph";  // the core (WCSPH) validation; the default solver is DFSPH
    def.description = "Martin & Moyce (1952) dam break, validation";
    def.dimension = 2;
    def.particle_spacing = a / layers_per_a;
    def.gravity = {0.0, -kGravity, 0.0};
    def.domain.min = {0.0, 0.0, 0.0};
    def.domain.max = {4.0 * a, tank_height, 0.0};
    rivulet::FluidBlockDef column;
    column.min = {0.0, 0.0, 0.0};
    column.max = {a, 2.0 * a, 0.0};
    def.fluid_blocks = {column};
    return def;
}

/// The 3D Martin & Moyce column: a x 2a x a of water in a closed tank 4a long, `tank_height` high and a deep,
/// spacing a / layers_per_a (at a / 10: 10 x 20 x 10 = 2000 fluid particles).
inline rivulet::SimulationDef dam_break_3d(double a, int layers_per_a, double tank_height) {
    rivulet::SimulationDef def = dam_break_2d(a, layers_per_a, tank_height);
    def.description = "3D dam break, validation";
    def.dimension = 3;
    def.domain.max[2] = a;
    def.fluid_blocks[0].max[2] = a;
    return def;
}

/// One (T, Z) sample of the surge front.
struct FrontPoint {
    double T, Z;
};

/// Martin & Moyce (1952), Table 2, from tests/data/martin_moyce_1952_front.csv.
inline std::vector<FrontPoint> read_martin_moyce() {
    std::ifstream in(std::string(RIVULET_TEST_DATA_DIR) + "/martin_moyce_1952_front.csv");
    std::vector<FrontPoint> table;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || line[0] == 'T') continue;
        std::istringstream row(line);
        FrontPoint pt{};
        char comma = 0;
        if (row >> pt.T >> comma >> pt.Z) table.push_back(pt);
    }
    return table;
}

/// Surge-front position (m): the largest x among fluid particles that have at least two other fluid
/// particles within `radius` (isolated spray ahead of the front is not the front), plus half a spacing
/// (each particle stands for a cell of side `spacing`, so the column's edge at t = 0 is x = a exactly).
inline double surge_front(const rivulet::Simulation& sim, double radius, double spacing) {
    const size_t n = sim.fluid_count();
    const float* x = sim.positions();
    std::vector<size_t> order(n);
    for (size_t i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return x[2 * a] > x[2 * b]; });
    const double r2 = radius * radius;
    for (size_t k = 0; k < n; ++k) {
        const size_t i = order[k];
        int near = 0;
        for (size_t l = k + 1; l < n && x[2 * i] - x[2 * order[l]] < radius; ++l) {
            const double dx = x[2 * i] - x[2 * order[l]], dy = x[2 * i + 1] - x[2 * order[l] + 1];
            if (dx * dx + dy * dy < r2) ++near;
        }
        for (size_t l = k; l-- > 0 && x[2 * order[l]] - x[2 * i] < radius;) {
            const double dx = x[2 * i] - x[2 * order[l]], dy = x[2 * i + 1] - x[2 * order[l] + 1];
            if (dx * dx + dy * dy < r2) ++near;
        }
        if (near >= 2) return x[2 * i] + 0.5 * spacing;
    }
    return 0.0;
}

/// Linear interpolation of sampled Z(T), clamped outside the samples.
inline double interpolate(const std::vector<FrontPoint>& s, double T) {
    if (T <= s.front().T) return s.front().Z;
    if (T >= s.back().T) return s.back().Z;
    const auto it = std::lower_bound(s.begin(), s.end(), T, [](const FrontPoint& p, double t) { return p.T < t; });
    const FrontPoint& b = *it;
    const FrontPoint& a = *(it - 1);
    return a.Z + (b.Z - a.Z) * (T - a.T) / (b.T - a.T);
}

/// The surge front against Martin & Moyce (1952) with one global time shift: the shift dT in [-0.2, 0.2]
/// (steps of 0.005) that minimises the worst relative error |Z_sph(T + dT) - Z_exp(T)| / Z_exp over the
/// experiment's points with T in [0.8, 3.0] (the simulation instant is T_exp + dT: the experiment's release
/// instant is uncertain, its gate was not removed instantly).
struct FrontFit {
    double shift = 0.0;  ///< dT of the best fit.
    double error = 1e300;  ///< Its worst relative error.
};
inline FrontFit fit_front(const std::vector<FrontPoint>& front, const std::vector<FrontPoint>& experiment) {
    FrontFit best;
    for (int k = -40; k <= 40; ++k) {
        const double dT = 0.005 * k;
        double worst = 0.0;
        for (const FrontPoint& e : experiment)
            if (e.T >= 0.8 && e.T <= 3.0) worst = std::max(worst, std::abs(interpolate(front, e.T + dT) - e.Z) / e.Z);
        if (worst < best.error - 1e-12) best = {dT, worst};
    }
    return best;
}

}  // namespace rivulet_validation
