// World<D>: construction (the fluid lattice, the boundary particles' grid), configuration from a
// SimulationDef, and per-particle attributes.
#include "world.h"

#include <algorithm>
#include <cmath>

#include "boundaries/boundary_akinci2012.h"
#include "parallel/communicator.h"
#include "parallel/halo.h"
#include "world_internal.h"

namespace rivulet {

template <int D>
World<D>::World(const SimulationDef& d, JobSystem& j, Communicator* communicator) : def(d), jobs(&j) {
    time = def.start_time;
    build_particles();
    if (communicator && communicator->size() > 1) {
        comm = communicator;
        grid.set_groups(2);  // owned particles, then ghosts
        halo_ = std::make_unique<Halo<D>>(*comm);
    }
    configure(def);
    sort_particles();
    compute_density();
    apply_eos();
}

template <int D>
World<D>::~World() = default;

template <int D>
void World<D>::build_particles() {
    const float dx = static_cast<float>(def.particle_spacing);
    const int layers = boundary_layers(def.fluid.kernel.support_ratio);
    const Vec<D> lower = to_vec<D>(def.domain.min), upper = to_vec<D>(def.domain.max);

    // Fluid: each block on its own lattice, minus what falls within half a spacing of an obstacle.
    const std::vector<ObstacleShape<D>> shapes = obstacle_shapes<D>(def.obstacles);
    for (const FluidBlockDef& block : def.fluid_blocks) {
        const float s = dx * static_cast<float>(block.spacing_scale);
        int n[3] = {1, 1, 1};
        for (int a = 0; a < D; ++a)
            n[a] = std::max(0, static_cast<int>(std::floor((block.max[a] - block.min[a]) / s + 1e-4)));
        const Vec<D> vel = to_vec<D>(block.velocity);
        for (int k = 0; k < (D == 3 ? n[2] : 1); ++k)
            for (int jj = 0; jj < n[1]; ++jj)
                for (int i = 0; i < n[0]; ++i) {
                    const int idx[3] = {i, jj, k};
                    Vec<D> x;
                    for (int a = 0; a < D; ++a)
                        x[a] = static_cast<float>(block.min[a]) + (static_cast<float>(idx[a]) + 0.5f) * s;
                    bool blocked = false;
                    for (const ObstacleShape<D>& o : shapes)
                        if (o.signed_distance(x) < 0.5f * dx * 0.999f) blocked = true;
                    if (blocked) continue;
                    fluid.x.push_back(x);
                    fluid.v.push_back(vel);
                }
    }
    const size_t n = fluid.x.size();
    fluid.a.assign(n, Vec<D>{});
    fluid.rho.assign(n, static_cast<float>(def.fluid.rest_density));
    fluid.p.assign(n, 0.0f);
    fluid.id.resize(n);
    for (size_t i = 0; i < n; ++i) fluid.id[i] = static_cast<uint32_t>(i);

    // Boundary: domain walls and obstacle shells (the kept layers; see sample_boundary).
    const float kept = static_cast<float>(layers) * dx;
    std::vector<Vec<D>> solid;
    sample_boundary(boundary.x, solid);

    // Grids cover the domain, the sampled wall layers and one cell of slack.
    const float H = static_cast<float>(def.fluid.kernel.support_ratio * def.particle_spacing);
    const Vec<D> margin = Vec<D>::splat(2.0f * kept + H);
    grid.init(lower - margin, upper + margin, H);
    boundary.grid = grid;
    std::vector<uint32_t> order, keys;
    boundary.grid.sort(boundary.x.data(), boundary.x.size(), order, keys);
    std::vector<Vec<D>> sorted(boundary.x.size());
    for (size_t k = 0; k < order.size(); ++k) sorted[k] = boundary.x[order[k]];
    boundary.x.swap(sorted);
    boundary.soa.resize(boundary.x.size());
    boundary.soa.copy(boundary.x.data(), 0, boundary.x.size());
    boundary.volume.assign(boundary.x.size(), 0.0f);

    fluid.x.shrink_to_fit();
    fluid.v.shrink_to_fit();
}

template <int D>
void World<D>::configure(const SimulationDef& d) {
    // Geometry stays as built; everything else may change at run time.
    const SimulationDef geometry = def;
    def = d;
    def.dimension = geometry.dimension;
    def.particle_spacing = geometry.particle_spacing;
    def.domain = geometry.domain;
    def.fluid_blocks = geometry.fluid_blocks;
    def.obstacles = geometry.obstacles;
    def.fluid.kernel.support_ratio = geometry.fluid.kernel.support_ratio;

    c.spacing = static_cast<float>(def.particle_spacing);
    c.H = static_cast<float>(def.fluid.kernel.support_ratio * def.particle_spacing);
    c.h = 0.5f * c.H;
    c.kernel = Kernel<D>(def.fluid.kernel.name == "wendland_c2" ? KernelType::wendland_c2 : KernelType::cubic_spline, c.H);
    c.kernel_table.build(c.kernel);
    c.rest_density = static_cast<float>(def.fluid.rest_density);
    c.eos.type = def.fluid.eos.name == "linear" ? EosType::linear : EosType::tait;
    c.eos.rest_density = c.rest_density;
    c.eos.speed_of_sound = static_cast<float>(def.fluid.eos.speed_of_sound);
    c.eos.gamma = static_cast<float>(def.fluid.eos.gamma);
    c.eos.clamp_negative = def.fluid.eos.clamp_negative_pressure;
    const std::string& model = def.fluid.viscosity.model;
    c.viscosity = model == "laminar" ? ViscosityModel::laminar : model == "none" ? ViscosityModel::none : ViscosityModel::artificial;
    c.alpha = static_cast<float>(def.fluid.viscosity.alpha);
    c.nu = static_cast<float>(def.fluid.viscosity.kinematic);
    c.boundary_alpha = static_cast<float>(def.fluid.viscosity.boundary_alpha);
    c.xsph = static_cast<float>(def.fluid.viscosity.xsph);
    c.surface_tension = static_cast<float>(def.fluid.surface_tension);
    c.gravity = to_vec<D>(def.gravity);
    c.lower = to_vec<D>(def.domain.min);
    c.upper = to_vec<D>(def.domain.max);

    // Mass such that a particle in a full lattice at the scene spacing has exactly the rest density
    // (the kernel sum over a lattice is within a few per cent of 1 / spacing^D, not exactly).
    const int reach = static_cast<int>(std::ceil(def.fluid.kernel.support_ratio)) + 1;
    double lattice_sum = 0.0;
    for (int k = (D == 3 ? -reach : 0); k <= (D == 3 ? reach : 0); ++k)
        for (int jj = -reach; jj <= reach; ++jj)
            for (int i = -reach; i <= reach; ++i) {
                const double r = c.spacing * std::sqrt(static_cast<double>(i * i + jj * jj + k * k));
                lattice_sum += c.kernel.value(static_cast<float>(r));
            }
    c.mass = static_cast<float>(c.rest_density / lattice_sum);
    if (c.xsph > 0.0f) xsph_dv.assign(fluid.size(), Vec<D>{});
    else xsph_dv.clear();
    compute_boundary_volumes();
}

template <int D>
size_t World<D>::add_attribute(const std::string& name, float initial) {
    extra_.emplace_back(fluid.size(), initial);
    extra_names_.push_back(name);
    return extra_.size() - 1;
}

template <int D>
void World<D>::carried_state(CarriedState& s) {
    s.scalar("time", time);
    s.scalar("step", steps);
    s.scalar("dt", dt);
    s.array("fluid.x", fluid.x);
    s.array("fluid.v", fluid.v);
    s.array("fluid.a", fluid.a);
    s.array("fluid.rho", fluid.rho);
    s.array("fluid.p", fluid.p);
    s.array("fluid.id", fluid.id);
    for (size_t k = 0; k < extra_.size(); ++k) s.array(extra_names_[k], extra_[k]);
}

template <int D>
void World<D>::hold_all_particles(size_t count) {
    for_each_particle_array([&](auto& a) { a.resize(count); });
    ghost_count_ = 0;
    if (halo_) halo_->restart();
}

template class World<2>;
template class World<3>;

}  // namespace rivulet
