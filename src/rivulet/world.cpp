#include "world.h"

#include <type_traits>
#include <utility>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "boundaries/boundary_akinci2012.h"
#include "forces/surface_tension_akinci2013.h"
#include "viscosity/viscosity_monaghan1992.h"
#include "viscosity/viscosity_morris1997.h"
#include "viscosity/xsph_monaghan1989.h"

namespace rivulet {

namespace {

template <int D>
Vec<D> to_vec(const Vec3d& v) {
    Vec<D> r;
    for (int a = 0; a < D; ++a) r[a] = static_cast<float>(v[a]);
    return r;
}

template <class T>
size_t bytes_of(const std::vector<T>& v) { return v.capacity() * sizeof(T); }

// Gathers v into cell order: out[k] = v[order[k]].
template <class T>
void gather(JobSystem& jobs, std::vector<T>& v, const std::vector<uint32_t>& order, std::vector<T>& scratch) {
    scratch.resize(v.size());
    parallel_for(jobs, v.size(), 4 * kGrain, [&](size_t b, size_t e) {
        for (size_t k = b; k < e; ++k) scratch[k] = v[order[k]];
    });
    v.swap(scratch);
}

// The bits of a 4-byte value as a float and back (no conversion), to keep entries of any 4-byte type in
// float storage: through a float store, not a byte store, which the compiler would have to assume changes
// every other value in memory (and reload them all).
template <class T>
float float_bits(T v) {
    static_assert(sizeof(T) == 4, "4-byte values");
    float f;
    std::memcpy(&f, &v, 4);
    return f;
}
template <class T>
T from_float_bits(float f) {
    T v;
    std::memcpy(&v, &f, 4);
    return v;
}

// The same as gather() for attributes of n 4-byte entries each (`attrs`: their data), D at a time through
// the D floats per entry of a scratch array of n vectors (attribute a of a batch in its floats
// [a n, (a + 1) n)): gathered into it, then copied back; two parallel loops per D attributes, not per one.
template <int D>
void gather_through(JobSystem& jobs, const std::vector<void*>& attrs, size_t n, const std::vector<uint32_t>& order,
                    std::vector<Vec<D>>& scratch) {
    static_assert(sizeof(Vec<D>) == D * sizeof(float), "D floats per scratch entry");
    scratch.resize(std::max(scratch.size(), n));
    float* out = reinterpret_cast<float*>(scratch.data());
    for (size_t first = 0; first < attrs.size(); first += D) {
        const size_t batch = std::min(attrs.size() - first, static_cast<size_t>(D));
        parallel_for(jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t a = 0; a < batch; ++a) {
                const char* v = static_cast<const char*>(attrs[first + a]);
                float* o = out + a * n;
                for (size_t k = b; k < e; ++k) {
                    float f;  // the entry's bits, stored as a float (see float_bits)
                    std::memcpy(&f, v + 4 * size_t{order[k]}, 4);
                    o[k] = f;
                }
            }
        });
        parallel_for(jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t a = 0; a < batch; ++a) std::memcpy(static_cast<char*>(attrs[first + a]) + 4 * b, out + a * n + b, 4 * (e - b));
        });
    }
}

}  // namespace

template <int D>
World<D>::World(const SimulationDef& d, JobSystem& j) : def(d), jobs(&j) {
    time = def.start_time;
    build_particles();
    configure(def);
    sort_particles();
    compute_density();
    apply_eos();
}

// Number of boundary layers: enough to fill the kernel support behind a wall.
static int boundary_layers(double support_ratio) { return std::max(1, static_cast<int>(std::ceil(support_ratio - 1e-6))); }

template <int D>
void World<D>::build_particles() {
    const float dx = static_cast<float>(def.particle_spacing);
    const int layers = boundary_layers(def.fluid.kernel.support_ratio);
    const Vec<D> lower = to_vec<D>(def.domain.min), upper = to_vec<D>(def.domain.max);

    // Fluid: each block on its own lattice, minus what falls within half a spacing of an obstacle.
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
                    for (const ObstacleDef& o : def.obstacles)
                        if (obstacle_signed_distance<D>(o, x) < 0.5f * dx * 0.999f) blocked = true;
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

// Domain walls and obstacle shells, sampled twice as thick as kept: the kept layers go to `kept_out`, the
// outer half to `solid`, which only serves as virtual solid completing the kept layers' neighbourhoods when
// their volumes are computed.
template <int D>
void World<D>::sample_boundary(std::vector<Vec<D>>& kept_out, std::vector<Vec<D>>& solid) const {
    const float dx = static_cast<float>(def.particle_spacing);
    const int layers = boundary_layers(def.fluid.kernel.support_ratio);
    const Vec<D> lower = to_vec<D>(def.domain.min), upper = to_vec<D>(def.domain.max);
    const float kept = static_cast<float>(layers) * dx;
    for (const Vec<D>& x : sample_box_walls<D>(lower, upper, dx, 2 * layers)) {
        float outside = 0.0f;
        for (int a = 0; a < D; ++a) outside = std::max(outside, std::max(lower[a] - x[a], x[a] - upper[a]));
        (outside < kept ? kept_out : solid).push_back(x);
    }
    for (const ObstacleDef& o : def.obstacles)
        for (const Vec<D>& x : sample_obstacle<D>(o, dx, 2 * layers))
            (obstacle_signed_distance<D>(o, x) > -kept ? kept_out : solid).push_back(x);
}

// The virtual rest-lattice fluid in a band of one support radius along walls and obstacles, plus the
// virtual solid behind the kept wall layers (flagged in is_solid), sorted into `vgrid`. Only the boundary
// volumes need it; it is rebuilt for them instead of being kept (it was ~22 B per fluid particle).
template <int D>
void World<D>::build_virtual_band(std::vector<Vec<D>>& virtual_fluid, std::vector<char>& is_solid,
                                  UniformGrid<D>& vgrid) const {
    const float dx = static_cast<float>(def.particle_spacing);
    const float H = c.H;
    const Vec<D> lower = to_vec<D>(def.domain.min), upper = to_vec<D>(def.domain.max);
    std::vector<Vec<D>> kept, solid;
    sample_boundary(kept, solid);
    std::vector<uint32_t> order, keys;
    int cells[3] = {1, 1, 1};
    for (int a = 0; a < D; ++a) cells[a] = std::max(1, static_cast<int>(std::lround((upper[a] - lower[a]) / dx)));
    std::vector<Vec<D>> band;
    for (int k = 0; k < (D == 3 ? cells[2] : 1); ++k)
        for (int jj = 0; jj < cells[1]; ++jj)
            for (int i = 0; i < cells[0]; ++i) {
                const int idx[3] = {i, jj, k};
                Vec<D> x;
                float wall = 1e30f;
                for (int a = 0; a < D; ++a) {
                    const float s = (upper[a] - lower[a]) / static_cast<float>(cells[a]);
                    x[a] = lower[a] + (static_cast<float>(idx[a]) + 0.5f) * s;
                    wall = std::min(wall, std::min(x[a] - lower[a], upper[a] - x[a]));
                }
                bool near = wall < H, blocked = false;
                for (const ObstacleDef& o : def.obstacles) {
                    const float d = obstacle_signed_distance<D>(o, x);
                    if (d < 0.5f * dx * 0.999f) blocked = true;
                    if (d < H) near = true;
                }
                if (near && !blocked) band.push_back(x);
            }
    const size_t fluid_band = band.size();
    band.insert(band.end(), solid.begin(), solid.end());
    vgrid = grid;
    vgrid.sort(band.data(), band.size(), order, keys);
    virtual_fluid.resize(band.size());
    is_solid.resize(band.size());
    for (size_t k = 0; k < order.size(); ++k) {
        virtual_fluid[k] = band[order[k]];
        is_solid[k] = order[k] >= fluid_band;
    }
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
void World<D>::compute_boundary_volumes() {
    const Kernel<D>& W = c.kernel;
    std::vector<Vec<D>> virtual_fluid;
    std::vector<char> virtual_is_solid;
    UniformGrid<D> virtual_grid;
    build_virtual_band(virtual_fluid, virtual_is_solid, virtual_grid);
    parallel_for(*jobs, boundary.size(), kGrain, [&](size_t b0, size_t b1) {
        for (size_t b = b0; b < b1; ++b) {
            // Akinci et al. (2012), eq. (4): V_b = 1 / sum_k W_bk over boundary neighbours, here with the
            // rest-lattice fluid side included (see build_virtual_band).
            const Vec<D> xb = boundary.x[b];
            float sum = 0.0f;
            for_each_boundary_neighbor(xb, [&](uint32_t, const Vec<D>&, float r2) { sum += W.value(std::sqrt(r2)); });
            const float H2 = c.H * c.H;
            virtual_grid.for_each_range(xb, [&](uint32_t v0, uint32_t v1) {
                for (uint32_t v = v0; v < v1; ++v) {
                    const float r2 = length_squared(xb - virtual_fluid[v]);
                    if (r2 < H2) sum += W.value(std::sqrt(r2));
                }
            });
            boundary.volume[b] = 1.0f / sum;
        }
    });
    if (wall_density_) compute_wall_rest_parts(virtual_fluid, virtual_is_solid, virtual_grid);
}

template <int D>
void World<D>::use_wall_density(bool on) {
    wall_density_ = on;
    if (!on) {
        for (std::vector<float>* a : {&boundary.rest_fluid_part, &boundary.gain, &boundary.hydrostatic_offset, &boundary.pressure_term})
            std::vector<float>().swap(*a);
        return;
    }
    std::vector<Vec<D>> virtual_fluid;
    std::vector<char> virtual_is_solid;
    UniformGrid<D> virtual_grid;
    build_virtual_band(virtual_fluid, virtual_is_solid, virtual_grid);
    compute_wall_rest_parts(virtual_fluid, virtual_is_solid, virtual_grid);
}

template <int D>
void World<D>::compute_wall_rest_parts(const std::vector<Vec<D>>& virtual_fluid, const std::vector<char>& virtual_is_solid,
                                       const UniformGrid<D>& virtual_grid) {
    const Kernel<D>& W = c.kernel;
    // Rest fluid part of each boundary particle's density, from the virtual rest-lattice fluid.
    boundary.rest_fluid_part.assign(boundary.size(), 0.0f);
    boundary.gain.assign(boundary.size(), 0.0f);
    boundary.hydrostatic_offset.assign(boundary.size(), 0.0f);
    boundary.pressure_term.assign(boundary.size(), 0.0f);
    parallel_for(*jobs, boundary.size(), kGrain, [&](size_t b0, size_t b1) {
        const float H2 = c.H * c.H;
        for (size_t b = b0; b < b1; ++b) {
            const Vec<D> xb = boundary.x[b];
            float sum = 0.0f, head = 0.0f;
            virtual_grid.for_each_range(xb, [&](uint32_t v0, uint32_t v1) {
                for (uint32_t v = v0; v < v1; ++v) {
                    if (virtual_is_solid[v]) continue;
                    const Vec<D> xbv = xb - virtual_fluid[v];
                    const float r2 = length_squared(xbv);
                    if (r2 >= H2) continue;
                    const float w = W.value(std::sqrt(r2));
                    sum += w;
                    head += dot(c.gravity, xbv) * w;
                }
            });
            boundary.rest_fluid_part[b] = c.mass * sum;
            const float c0 = c.eos.speed_of_sound;
            boundary.hydrostatic_offset[b] = sum > 0.0f ? std::max(0.0f, c.rest_density * head / sum) / (c0 * c0) : 0.0f;
            boundary.gain[b] = boundary.rest_fluid_part[b] * kMaxBoundaryGain > c.rest_density
                                   ? c.rest_density / boundary.rest_fluid_part[b]
                                   : kMaxBoundaryGain;
        }
    });
}

template <int D>
void World<D>::compute_boundary_density() {
    if (!wall_density_) use_wall_density(true);
    const KernelTable<D>& T = c.kernel_table;
    const float m = c.mass, H2 = c.H * c.H;
    // The vectorised test on the per-axis positions when compute_density() has refreshed them for the
    // current positions (the usual order of a step), else the plain grid query.
    const bool soa_current = list_valid_;
    // p_b = max(EoS(rho_b), 0) where rho_b > rho0, else 0, and the pressure pass's s_b p_b / rho_b^2.
    auto store = [&](size_t b, float rho) {
        const float p = rho > c.rest_density ? std::max(0.0f, c.eos.pressure(rho)) : 0.0f;
        boundary.pressure_term[b] = p > 0.0f ? boundary.gain[b] * p / (rho * rho) : 0.0f;
    };
    parallel_for(*jobs, boundary.size(), kGrain, [&](size_t b0, size_t b1) {
        for (size_t b = b0; b < b1; ++b) {
            float sum = 0.0f;
            const Vec<D> xb = boundary.x[b];
            if (soa_current) {
                // No fluid particle listed this wall particle: none is within H (the test is symmetric to
                // the bit), so its sum is 0 without a grid query. Most wall particles of a tank are dry.
                if (!boundary_wet_[b]) {
                    store(b, c.rest_density - boundary.gain[b] * boundary.rest_fluid_part[b] + boundary.hydrostatic_offset[b]);
                    continue;
                }
                grid.for_each_range(xb, [&](uint32_t rb, uint32_t re) {
                    scan_range(fluid_soa_, rb, re, xb, H2, [&](uint32_t, float r2) { sum += T.value(r2); });
                });
            } else {
                for_each_fluid_neighbor(xb, [&](uint32_t, const Vec<D>&, float r2) { sum += T.value(r2); });
            }
            store(b, c.rest_density + boundary.gain[b] * (m * sum - boundary.rest_fluid_part[b]) +
                         boundary.hydrostatic_offset[b]);
        }
    });
}

template <int D>
void World<D>::sort_particles() {
    list_valid_ = false;
    // Cell keys in parallel (the arithmetic of the sort) into the scratch array's bytes, then the serial
    // counting sort; then every attribute through the same scratch array.
    const size_t n = fluid.size();
    scratch_.resize(n);
    float* keys = reinterpret_cast<float*>(scratch_.data());
    parallel_for(*jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) keys[i] = float_bits(grid.cell_of(fluid.x[i]));
    });
    grid.sort_by_keys(n, [&](size_t i) { return from_float_bits<uint32_t>(keys[i]); }, order_);
    gather(*jobs, fluid.x, order_, scratch_);
    gather(*jobs, fluid.v, order_, scratch_);
    gather(*jobs, fluid.a, order_, scratch_);
    std::vector<void*> attrs = {fluid.rho.data(), fluid.p.data(), fluid.id.data()};
    for (auto& attr : extra_) attrs.push_back(attr.data());
    gather_through(*jobs, attrs, n, order_, scratch_);
}

template <int D>
size_t World<D>::add_attribute(float initial) {
    extra_.emplace_back(fluid.size(), initial);
    return extra_.size() - 1;
}

// The kernel part of the density pass for the pairs (i, index[k]), k in [k0, k1), four at a time:
// returns sum_k weight_k W(r_k) summed pair by pair in k order (weight = 1 without `weights`), and where
// asked stores F = W'(r)/r at factor[k - k0], or the gradient (x_i - x_j) F (0 for the particle itself)
// per axis at grad[a].tail()[k - k0]; the stores are four lanes wide (the buffers hold 3 entries of room
// past k1), with zero gradients in the lanes past k1 (the padding of the kept lists, list_pad_). The offsets are made from the per-axis positions as the distance test made them, so r, W and F are
// the values the test's lanes would have given, to the bit.
template <int D>
float World<D>::listed_pairs_spline(const SoaPositions<D>& p, const uint32_t* index, uint32_t k0, uint32_t k1,
                                    const Vec<D>& xi, const float* weights, float* factor, ListBuffer<float>* grad) const {
    // Local copies of the kernel and the array pointers: the float stores below could otherwise alias them,
    // and the compiler reloaded (and re-splatted) the kernel's constants and the pointers for every group.
    const Kernel<D> W = c.kernel;
    const f32x4 r_min = splat4(1e-12f * c.H), zero = splat4(0.0f);
    f32x4 centre[D];
    const float* xs[D];
    float* g[D] = {};
    for (int a = 0; a < D; ++a) {
        centre[a] = splat4(xi[a]);
        xs[a] = p.axis[a].data();
        if (grad) g[a] = grad[a].tail();
    }
    float sum = 0.0f;
    const i32x4 all = i32x4{-1, -1, -1, -1};
    for (uint32_t k = k0; k < k1; k += 4) {
        // Lanes past k1 in the last group (the list keeps 3 entries of room): a valid index, and W = 0
        // below, so that the four-lane sum adds +0, which leaves it unchanged (no branch per lane or per
        // tail length). The full groups read their indices in place, unmasked.
        uint32_t tail[4];
        const uint32_t* j = index + k;
        i32x4 lanes = all;
        if (k1 - k < 4) {
            lanes = tail_lanes(index + k, k1 - k, tail);
            j = tail;
        }
        f32x4 d[D];
        for (int a = 0; a < D; ++a) d[a] = centre[a] - gather4(xs[a], j);
        f32x4 r2 = d[0] * d[0];
        for (int a = 1; a < D; ++a) r2 += d[a] * d[a];
        const f32x4 r = sqrt4(r2);
        f32x4 f;
        f32x4 w = W.value_and_factor4(r, f);
        if (weights) w *= gather4(weights, j);
        w = select4(lanes, w, zero);
        for (int l = 0; l < 4; ++l) sum += w[l];  // pair by pair in list order
        if (factor) store4(factor + (k - k0), f);  // boundary pairs: r > 0, walls are apart from fluid
        if (grad) {
            f = select4((r > r_min) & lanes, f, zero);  // the particle itself and the lanes past k1: no gradient
            for (int a = 0; a < D; ++a) store4(g[a] + (k - k0), d[a] * f);
        }
    }
    return sum;
}

template <int D>
void World<D>::compute_density(bool cache_gradient_factors) {
    const float m = c.mass, rho0 = c.rest_density;
    // The same pass records every particle's fluid neighbours for the force passes of this step.
    const size_t n = fluid.size();
    list_chunks_.resize(chunk_count(n, kGrain));
    list_end_.resize(n);
    boundary_list_chunks_.resize(chunk_count(n, kGrain));
    boundary_list_end_.resize(n);
    exact_factors_ = cache_gradient_factors;
    const bool store = cache_gradient_factors && def.solver.cache_gradients;
    if (factors_stored_ && !store) {  // switched off: give the memory back
        for (auto& l : boundary_list_f_) l = ListBuffer<float>();
        for (auto& axis : list_g_) std::vector<ListBuffer<float>>().swap(axis);
    }
    factors_stored_ = store;
    list_pad_ = store ? 3u : 0u;
    if (cache_gradient_factors) {  // one (possibly empty) factor buffer per chunk, for the visitors' pointers
        boundary_list_f_.resize(chunk_count(n, kGrain));
    }
    if (store)
        for (auto& axis : list_g_) axis.resize(chunk_count(n, kGrain));
    fluid_soa_.resize(n);
    parallel_for(*jobs, n, 4 * kGrain, [&](size_t b, size_t e) { fluid_soa_.copy(fluid.x.data(), b, e); });
    boundary_wet_.assign(boundary.size(), 0);
    uint8_t* wet = boundary_wet_.data();
    const float H2 = c.H * c.H;
    // Fluid neighbours (self included) of a particle inside a rest lattice: the support's volume over the
    // spacing^D (33.5 in 3D, 12.6 in 2D at support ratio 2).
    const double ratio = c.H / c.spacing;
    const size_t rest_count = static_cast<size_t>(D == 3 ? 4.18879 * ratio * ratio * ratio : 3.14159 * ratio * ratio);
    parallel_for(*jobs, n, kGrain, [&](size_t b, size_t e) {
        // Filled through local buffers: the chunk buffers' sizes sit next to each other, and two threads
        // appending to neighbouring chunks would share their cache line on every append.
        const size_t chunk = b / kGrain;
        ListBuffer<uint32_t> list, blist;
        ListBuffer<float> blf, lg[D];
        std::swap(list, list_chunks_[chunk]);
        std::swap(blist, boundary_list_chunks_[chunk]);
        list.clear();
        blist.clear();
        // A first fill starts at 3/4 of the rest lattice's count (a no-op once the capacity has settled).
        list.reserve_total((e - b) * rest_count * 3 / 4);
        if (store) {
            std::swap(blf, boundary_list_f_[chunk]);
            blf.clear();
            for (int a = 0; a < D; ++a) {
                std::swap(lg[a], list_g_[a][chunk]);
                lg[a].clear();
                lg[a].reserve_total((e - b) * rest_count * 3 / 4);
            }
        }
        // W and F = W'(r) / r: from the r^2 tables (no square root) for WCSPH, from the spline itself when the
        // gradient factors are cached for a projection solver. The tables' 1e-6 differences were measured to
        // flip PCISPH's and IISPH's tank at rest (0.1% tolerance) into steps stuck at the iteration limit (109
        // and 121 of 201) and DFSPH's box-obstacle case over its 10% compression bound (10.33%): those solvers
        // sit on knife edges there (docs/solvers.md). The spline is evaluated for the four candidates of a
        // group with a hit at once (Kernel::value_and_factor4: no branch per pair, whose two pieces the pairs
        // take about equally often); the sums are made hit by hit, in the candidates' order.
        const KernelTable<D>& T = c.kernel_table;
        // The candidate ranges of both grids, gathered once per cell (the particles come in cell order).
        NeighborRanges<D> fluid_ranges, boundary_ranges;
        for (size_t i = b; i < e; ++i) {
            const Vec<D> xi = fluid.x[i];
            grid.neighbor_ranges(xi, fluid_ranges);
            boundary.grid.neighbor_ranges(xi, boundary_ranges);
            float fluid_sum = 0.0f, boundary_sum = 0.0f;
            if (cache_gradient_factors) {
                // Two phases: the distance test lists the hits (indices only, list_hits: no branch per
                // group), then the spline, F and the gradients are made for the listed pairs four at a time
                // (every lane a hit; about half of the candidate groups have one) and the sums pair by pair
                // in list order, which is the candidates' order, as before.
                const uint32_t k0 = static_cast<uint32_t>(list.size());
                list.reserve_more(fluid_ranges.candidates + (store ? 4 : 3));  // 4: the padding's store below
                list.resize_to(list.size() + list_hits(fluid_soa_, fluid_ranges, xi, H2, list.tail()));
                const uint32_t k1 = static_cast<uint32_t>(list.size());
                if (store)
                    for (int a = 0; a < D; ++a) lg[a].reserve_more(k1 - lg[a].size() + 3);
                fluid_sum = listed_pairs_spline(fluid_soa_, list.data(), k0, k1, xi, nullptr, nullptr, store ? lg : nullptr);
                list_end_[i] = k1;
                if (store) {
                    // Padded to a whole group of four (list_pad_; k0 is a multiple of four from the chunk
                    // start) with entries (i, zero gradient): the spline's last group stored the zeros, one
                    // four-lane store here the indices, without a branch on the count. The sweeps then run
                    // whole groups only; list_end_ keeps k1.
                    const uint32_t k1p = (k1 + 3u) & ~3u;
                    const i32x4 self = splat4i(static_cast<int32_t>(i));
                    std::memcpy(list.tail(), &self, sizeof self);
                    list.resize_to(k1p);
                    for (int a = 0; a < D; ++a) lg[a].resize_to(k1p);
                }
                const uint32_t b0 = static_cast<uint32_t>(blist.size());
                blist.reserve_more(boundary_ranges.candidates + 3);
                blist.resize_to(blist.size() + list_hits(boundary.soa, boundary_ranges, xi, H2, blist.tail()));
                const uint32_t b1 = static_cast<uint32_t>(blist.size());
                const uint32_t* bindex = blist.data();
                for (uint32_t k = b0; k < b1; ++k)
                    __atomic_store_n(wet + bindex[k], uint8_t{1}, __ATOMIC_RELAXED);  // other threads store the same 1
                if (store) blf.reserve_more(b1 - blf.size() + 3);
                boundary_sum = listed_pairs_spline(boundary.soa, bindex, b0, b1, xi, boundary.volume.data(),
                                                   store ? blf.tail() : nullptr, nullptr);
                if (store) blf.resize_to(b1);
            } else {
                // WCSPH: the table per hit. (The two phases here cost 4% more instructions for 40% fewer
                // mispredicted branches: the same time, measured.)
                list.reserve_more(fluid_ranges.candidates);
                scan_ranges(fluid_soa_, fluid_ranges, xi, H2, [&](uint32_t j, float r2) {
                    fluid_sum += T.value(r2);
                    list.append(j);
                });
                list_end_[i] = static_cast<uint32_t>(list.size());
                blist.reserve_more(boundary_ranges.candidates);
                scan_ranges(boundary.soa, boundary_ranges, xi, H2, [&](uint32_t k, float r2) {
                    boundary_sum += boundary.volume[k] * T.value(r2);
                    blist.append(k);
                    __atomic_store_n(wet + k, uint8_t{1}, __ATOMIC_RELAXED);  // other threads store the same 1
                });
            }
            boundary_list_end_[i] = static_cast<uint32_t>(blist.size());
            fluid.rho[i] = m * fluid_sum + rho0 * boundary_sum;
        }
        list.reserve_more(3);  // room past the last entry for the sweeps' four-lane loads
        blist.reserve_more(3);
        std::swap(list, list_chunks_[chunk]);
        std::swap(blist, boundary_list_chunks_[chunk]);
        if (store) {
            std::swap(blf, boundary_list_f_[chunk]);
            for (int a = 0; a < D; ++a) std::swap(lg[a], list_g_[a][chunk]);
        }
    });
    list_valid_ = true;
}

template <int D>
void World<D>::apply_eos() {
    parallel_for(*jobs, fluid.size(), 4 * kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) fluid.p[i] = c.eos.pressure(fluid.rho[i]);
    });
}

// The artificial-viscosity pass of compute_non_pressure_accelerations() from the cached gradient factors:
// the same terms without a square root or a spline evaluation per pair, four listed pairs at a time
// (math/simd.h lanes; the sign test on v_ij . x_ij is a lane select instead of a branch that the pairs
// take about half of the time each way). Per pair (Monaghan 1992):
//   a_i -= m Pi_ij grad W_ij,  Pi_ij = -alpha c0 h (v_ij . x_ij) / ((r^2 + 0.01 h^2) (rho_i + rho_j) / 2)
// where v_ij . x_ij < 0, else 0; walls: rho0 V_b in place of m, v_b = 0, rho_i in place of the mean.
// from_gradients (DFSPH): the fluid pairs' grad W_ij as the solver sweeps get them, times the rest of the
// term, instead of x_ij times F Pi_ij (F remade per pair); other rounding, same terms.
template <int D>
void World<D>::compute_artificial_viscosity_cached(bool from_gradients) {
    const float m = c.mass, rho0 = c.rest_density, h = c.h;
    const float c0 = c.eos.speed_of_sound;
    const f32x4 zero = splat4(0.0f), eps = splat4(0.01f * h * h), half = splat4(0.5f);
    const f32x4 fluid_scale = splat4(-c.alpha * c0 * h * m), wall_scale = splat4(-c.boundary_alpha * c0 * h * rho0);
    // The path is chosen once per pass, not per particle (in the loop its branch cost WCSPH's pass 4%):
    // 0 F x_ij Pi_ij, 1 the gradients remade (solver.cache_gradients = false), 2 the gradients kept.
    auto pass = [&](auto path) {
    parallel_for(*jobs, fluid.size(), kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            f32x4 vi[D], acc[D];
            for (int d = 0; d < D; ++d) {
                vi[d] = splat4(fluid.v[i][d]);
                acc[d] = zero;
            }
            const f32x4 rhoi = splat4(fluid.rho[i]);
            if constexpr (decltype(path)::value != 0) {
                // The pairs' gradients grad W_ij = x_ij F as the sweeps get them (kept per pair by
                // compute_density(true), or remade from the offset with solver.cache_gradients = false: the
                // same bits): m Pi_ij grad W_ij from v_ij . x_ij / (r^2 + 0.01 h^2) times the gradient,
                // without remaking F (a square root and a spline per pair) where it was kept. Not the same
                // bits as the F x_ij Pi_ij of the path below: (x_ij F) Pi_ij.
                f32x4 xi[D];
                for (int d = 0; d < D; ++d) xi[d] = splat4(fluid.x[i][d]);
                auto pair = [&](const uint32_t* j, const f32x4 (&g)[D]) {
                    f32x4 xj[D], vj[D];
                    gather4<D>(fluid.x.data(), j, xj);
                    gather4<D>(fluid.v.data(), j, vj);
                    const f32x4 rhoj = gather4(fluid.rho.data(), j);
                    f32x4 vx = zero, r2 = zero;
                    for (int d = 0; d < D; ++d) {
                        const f32x4 dx = xi[d] - xj[d];
                        vx += (vi[d] - vj[d]) * dx;
                        r2 += dx * dx;
                    }
                    const f32x4 w = fluid_scale * vx / ((r2 + eps) * (half * (rhoi + rhoj)));
                    const f32x4 wv = select4(vx < zero, w, zero);
                    for (int d = 0; d < D; ++d) acc[d] -= g[d] * wv;
                };
                if constexpr (decltype(path)::value == 2) for_each_kept_fluid_gradient4(i, pair);
                else for_each_listed_fluid_gradient4(i, pair);
            } else for_each_listed_fluid_pair4(i, [&](const uint32_t* j, const f32x4 (&dx)[D], f32x4 F) {
                               f32x4 vj[D];
                               gather4<D>(fluid.v.data(), j, vj);
                               const f32x4 rhoj = gather4(fluid.rho.data(), j);
                               f32x4 vx = zero, r2 = zero;
                               for (int d = 0; d < D; ++d) {
                                   vx += (vi[d] - vj[d]) * dx[d];
                                   r2 += dx[d] * dx[d];
                               }
                               // m Pi_ij F, with m and -alpha c0 h folded into fluid_scale.
                               const f32x4 w = fluid_scale * vx * F / ((r2 + eps) * (half * (rhoi + rhoj)));
                               const f32x4 wv = select4(vx < zero, w, zero);
                               for (int d = 0; d < D; ++d) acc[d] -= dx[d] * wv;
                           });
            if (c.boundary_alpha > 0.0f) {
                for_each_listed_boundary_pair4(i, [&](const uint32_t* k, const f32x4 (&dx)[D], f32x4 F) {
                                   const f32x4 vol = gather4(boundary.volume.data(), k);
                                   f32x4 vx = zero, r2 = zero;
                                   for (int d = 0; d < D; ++d) {
                                       vx += vi[d] * dx[d];
                                       r2 += dx[d] * dx[d];
                                   }
                                   const f32x4 w = wall_scale * vol * vx * F / ((r2 + eps) * rhoi);
                                   const f32x4 wv = select4(vx < zero, w, zero);
                                   for (int d = 0; d < D; ++d) acc[d] -= dx[d] * wv;
                               });
            }
            Vec<D> ai = c.gravity;
            const f32x4 sums = sum4_each(acc);  // sum4 of each axis, to the bit
            for (int d = 0; d < D; ++d) ai[d] += sums[d];
            fluid.a[i] = ai;
        }
    });
    };
    if (!from_gradients || !exact_factors_) pass(std::integral_constant<int, 0>{});
    else if (factors_stored_) pass(std::integral_constant<int, 2>{});
    else pass(std::integral_constant<int, 1>{});
}

template <int D>
void World<D>::compute_non_pressure_accelerations(bool viscosity_from_gradients) {
    const KernelTable<D>& T = c.kernel_table;
    const float m = c.mass, rho0 = c.rest_density, h = c.h;
    const float c0 = c.eos.speed_of_sound;
    const ViscosityModel model = c.viscosity;
    const bool xsph = c.xsph > 0.0f;
    if (xsph && xsph_dv.size() != fluid.size()) xsph_dv.assign(fluid.size(), Vec<D>{});
    // The four-lane pass whenever the lists hold (every solver's step builds them first): with F kept or
    // made by the spline in the lanes (WCSPH and PBF, whose lists keep no factors; their force passes used
    // the r^2 table before, and the spline moved WCSPH's 3D 7k step from 301.8 to 241.0 M instructions
    // together with the four-lane pressure pass).
    if (model == ViscosityModel::artificial && !xsph && neighbor_lists_valid()) {
        compute_artificial_viscosity_cached(viscosity_from_gradients);
    } else parallel_for(*jobs, fluid.size(), kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const Vec<D> vi = fluid.v[i];
            const float rhoi = fluid.rho[i];
            Vec<D> ai = c.gravity;
            Vec<D> dv{};
            if (model != ViscosityModel::none || xsph) {
                for_each_listed_fluid_neighbor(i, [&](uint32_t j, const Vec<D>& xij, float r2) {
                    if (r2 <= 0.0f) return;
                    const Vec<D> vij = vi - fluid.v[j];
                    if (model == ViscosityModel::artificial) {
                        const float pi = artificial_viscosity_pi(xij, vij, r2, h, c.alpha, c0, 0.5f * (rhoi + fluid.rho[j]));
                        if (pi != 0.0f) ai -= xij * (T.gradient_factor(r2) * m * pi);
                    } else if (model == ViscosityModel::laminar) {
                        ai += laminar_viscosity_morris1997(xij, vij, xij * T.gradient_factor(r2), r2, h, c.nu, m, rhoi, fluid.rho[j]);
                    }
                    if (xsph) dv += xsph_term(-vij, T.value(r2), m, rhoi, fluid.rho[j]);
                });
            }
            if (c.boundary_alpha > 0.0f) {
                for_each_listed_boundary_neighbor(i, [&](uint32_t k, const Vec<D>& xik, float r2) {
                    if (r2 <= 0.0f) return;
                    const float pi = artificial_viscosity_pi(xik, vi, r2, h, c.boundary_alpha, c0, rhoi);
                    if (pi != 0.0f) ai -= xik * (T.gradient_factor(r2) * rho0 * boundary.volume[k] * pi);
                });
            }
            fluid.a[i] = ai;
            if (xsph) xsph_dv[i] = dv * c.xsph;
        }
    });
    // Surface tension (Akinci et al. 2013), for every solver; its normals are allocated only when on.
    if (c.surface_tension > 0.0f) add_surface_tension_akinci2013(*this, surface_normals);
    else if (!surface_normals.empty()) std::vector<Vec<D>>().swap(surface_normals);
    if (user_force) {
        UserForceArgs args;
        args.dimension = D;
        args.count = fluid.size();
        args.positions = reinterpret_cast<const float*>(fluid.x.data());
        args.velocities = reinterpret_cast<const float*>(fluid.v.data());
        args.accelerations = reinterpret_cast<float*>(fluid.a.data());
        args.time = time;
        user_force(args);
    }
}

template <int D>
void World<D>::add_pressure_accelerations() {
    const float m = c.mass, rho0 = c.rest_density;
    // p/rho^2 once per particle (fluid in the scratch array's first n floats, boundary in
    // BoundaryParticles::pressure_term) instead of once per pair: the same expressions, so the same values.
    const size_t n = fluid.size();
    scratch_.resize(n);
    float* term = reinterpret_cast<float*>(scratch_.data());
    parallel_for(*jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) term[i] = fluid.p[i] / (fluid.rho[i] * fluid.rho[i]);
    });
    if (!wall_density_) compute_boundary_density();
    // Monaghan (1992) symmetric form: a_i = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad W_ij.
    // Boundary: the symmetric pair force with the boundary particle's own pressure,
    //   a_i -= sum_b rho0 V_b (p_i/rho_i^2 + s_b p_b/rho_b^2) grad W_ib,
    // where rho_b = rho0 + s_b (sum_j m W_bj - rest fluid part). Both terms are exact gradients of internal
    // energies (the fluid's through rho_i, the wall particle's through rho_b), so walls do no net work, and
    // since s_b scales the fluid part of rho_b to a full neighbourhood, p_b follows the adjacent fluid's
    // pressure and the bottom layer is held at its hydrostatic pressure. (Pressure mirroring, p_b = p_i, was
    // measured to add 13% to the mechanical energy of a sloshing tank at the first wall impact; Akinci's
    // single p_i term alone under-supports the bottom layer, which then sits at twice the hydrostatic
    // pressure.) Four listed pairs at a time (math/simd.h), F = W'(r)/r from the spline in the lanes.
    const f32x4 fluid_scale = splat4(-m), wall_scale = splat4(-rho0);
    parallel_for(*jobs, n, kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const f32x4 pi_term = splat4(term[i]);
            f32x4 acc[D];
            for (int d = 0; d < D; ++d) acc[d] = splat4(0.0f);
            for_each_listed_fluid_pair4(i, [&](const uint32_t* j, const f32x4 (&dx)[D], f32x4 F) {
                const f32x4 w = fluid_scale * F * (pi_term + gather4(term, j));
                for (int d = 0; d < D; ++d) acc[d] += dx[d] * w;
            });
            for_each_listed_boundary_pair4(i, [&](const uint32_t* k, const f32x4 (&dx)[D], f32x4 F) {
                const f32x4 w = wall_scale * gather4(boundary.volume.data(), k) * F *
                                (pi_term + gather4(boundary.pressure_term.data(), k));
                for (int d = 0; d < D; ++d) acc[d] += dx[d] * w;
            });
            Vec<D> ai = fluid.a[i];
            const f32x4 sums = sum4_each(acc);  // sum4 of each axis, to the bit
            for (int d = 0; d < D; ++d) ai[d] += sums[d];
            fluid.a[i] = ai;
        }
    });
}

template <int D>
void World<D>::max_speed_and_acceleration(float& vmax, float& amax) const {
    const size_t chunks = chunk_count(fluid.size(), kGrain);
    std::vector<float> v2(chunks, 0.0f), a2(chunks, 0.0f);
    parallel_for(*jobs, fluid.size(), kGrain, [&](size_t b, size_t e) {
        float mv = 0.0f, ma = 0.0f;
        for (size_t i = b; i < e; ++i) {
            mv = std::max(mv, length_squared(fluid.v[i]));
            ma = std::max(ma, length_squared(fluid.a[i]));
        }
        v2[b / kGrain] = mv;
        a2[b / kGrain] = ma;
    });
    float mv = 0.0f, ma = 0.0f;
    for (size_t k = 0; k < chunks; ++k) {
        mv = std::max(mv, v2[k]);
        ma = std::max(ma, a2[k]);
    }
    vmax = std::sqrt(mv);
    amax = std::sqrt(ma);
}

template <int D>
double World<D>::common_dt_limit(float amax) const {
    double limit = def.solver.dt_max;
    // Force condition, Monaghan (1992): dt <= 0.25 sqrt(h / |a|_max).
    if (amax > 0.0f) limit = std::min(limit, 0.25 * std::sqrt(static_cast<double>(c.h) / amax));
    // Viscous diffusion condition: dt <= 0.125 h^2 / nu.
    if (c.viscosity == ViscosityModel::laminar && c.nu > 0.0f)
        limit = std::min(limit, 0.125 * static_cast<double>(c.h) * c.h / c.nu);
    return limit;
}

template <int D>
std::string World<D>::check_accelerations() const {
    for (size_t i = 0; i < fluid.size(); ++i)
        for (int a = 0; a < D; ++a)
            if (!std::isfinite(fluid.a[i][a])) return "non-finite acceleration (NaN or Inf) at particle " + std::to_string(fluid.id[i]);
    return "";
}

template <int D>
bool World<D>::kick_drift(float step) {
    list_valid_ = false;
    const bool xsph = c.xsph > 0.0f && xsph_dv.size() == fluid.size();
    // check_positions()'s test on the new positions, in the same pass: lo <= x <= hi fails for NaN and Inf.
    const float slack = static_cast<float>(boundary_layers(def.fluid.kernel.support_ratio)) * c.spacing;
    const Vec<D> lo = c.lower - Vec<D>::splat(slack), hi = c.upper + Vec<D>::splat(slack);
    std::atomic<bool> inside{true};
    parallel_for(*jobs, fluid.size(), 4 * kGrain, [&](size_t b, size_t e) {
        bool ok = true;
        for (size_t i = b; i < e; ++i) {
            fluid.v[i] += fluid.a[i] * step;
            Vec<D> move = fluid.v[i];
            if (xsph) move += xsph_dv[i];
            const Vec<D> x = fluid.x[i] + move * step;
            fluid.x[i] = x;
            for (int a = 0; a < D; ++a) ok &= x[a] >= lo[a] && x[a] <= hi[a];
        }
        if (!ok) inside.store(false, std::memory_order_relaxed);
    });
    return inside.load(std::memory_order_relaxed);
}

template <int D>
void World<D>::undo_kick_drift(float step) {
    list_valid_ = false;
    const bool xsph = c.xsph > 0.0f && xsph_dv.size() == fluid.size();
    parallel_for(*jobs, fluid.size(), 4 * kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            Vec<D> move = fluid.v[i];
            if (xsph) move += xsph_dv[i];
            fluid.x[i] -= move * step;
            fluid.v[i] -= fluid.a[i] * step;
        }
    });
}

template <int D>
std::string World<D>::check_positions() const {
    const int layers = boundary_layers(def.fluid.kernel.support_ratio);
    const float slack = static_cast<float>(layers) * c.spacing;
    for (size_t i = 0; i < fluid.size(); ++i)
        for (int a = 0; a < D; ++a) {
            const float x = fluid.x[i][a];
            if (!std::isfinite(x)) return "non-finite position at particle " + std::to_string(fluid.id[i]);
            if (x < c.lower[a] - slack || x > c.upper[a] + slack)
                return "particle " + std::to_string(fluid.id[i]) + " went through the walls of the domain";
        }
    return "";
}

template <int D>
Stats World<D>::stats() const {
    struct Partial {
        double err_sum = 0, err_max = 0, ke = 0, pe = 0, v2max = 0, mom[3] = {0, 0, 0};
    };
    const size_t chunks = chunk_count(fluid.size(), kGrain);
    std::vector<Partial> part(chunks);
    const double m = c.mass, rho0 = c.rest_density;
    parallel_for(*jobs, fluid.size(), kGrain, [&](size_t b, size_t e) {
        Partial p;
        for (size_t i = b; i < e; ++i) {
            const double err = std::max(0.0, fluid.rho[i] / rho0 - 1.0);
            p.err_sum += err;
            p.err_max = std::max(p.err_max, err);
            double v2 = 0.0, gx = 0.0;
            for (int a = 0; a < D; ++a) {
                v2 += static_cast<double>(fluid.v[i][a]) * fluid.v[i][a];
                gx += static_cast<double>(c.gravity[a]) * fluid.x[i][a];
                p.mom[a] += m * fluid.v[i][a];
            }
            p.ke += 0.5 * m * v2;
            p.pe -= m * gx;
            p.v2max = std::max(p.v2max, v2);
        }
        part[b / kGrain] = p;
    });
    Stats s;
    s.time = time;
    s.step = steps;
    s.dt = dt;
    s.particles = fluid.size();
    double err_sum = 0.0, v2max = 0.0;
    for (const Partial& p : part) {
        err_sum += p.err_sum;
        s.density_error_max = std::max(s.density_error_max, p.err_max);
        s.kinetic_energy += p.ke;
        s.potential_energy += p.pe;
        v2max = std::max(v2max, p.v2max);
        for (int a = 0; a < 3; ++a) s.momentum[a] += p.mom[a];
    }
    s.density_error_avg = fluid.size() ? err_sum / static_cast<double>(fluid.size()) : 0.0;
    s.max_speed = std::sqrt(v2max);
    return s;
}

template <int D>
void World<D>::compute_field(Field field, float* out) const {
    const Kernel<D>& W = c.kernel;
    const float m = c.mass, rho0 = c.rest_density;
    parallel_for(*jobs, fluid.size(), kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            switch (field) {
                case Field::density: out[i] = fluid.rho[i]; break;
                case Field::pressure: out[i] = fluid.p[i]; break;
                case Field::speed: out[i] = length(fluid.v[i]); break;
                case Field::divergence: {
                    // div v_i = (1/rho_i) sum_j m_j (v_j - v_i) . grad W_ij, boundary at rest.
                    const Vec<D> xi = fluid.x[i], vi = fluid.v[i];
                    float s = 0.0f;
                    for_each_fluid_neighbor(xi, [&](uint32_t j, const Vec<D>& xij, float r2) {
                        if (r2 > 0.0f) s += m * dot(fluid.v[j] - vi, W.gradient(xij, std::sqrt(r2)));
                    });
                    for_each_boundary_neighbor(xi, [&](uint32_t k, const Vec<D>& xik, float r2) {
                        if (r2 > 0.0f) s -= rho0 * boundary.volume[k] * dot(vi, W.gradient(xik, std::sqrt(r2)));
                    });
                    out[i] = s / fluid.rho[i];
                    break;
                }
                case Field::neighbor_count: {
                    int count = 0;
                    for_each_fluid_neighbor(fluid.x[i], [&](uint32_t, const Vec<D>&, float) { ++count; });
                    for_each_boundary_neighbor(fluid.x[i], [&](uint32_t, const Vec<D>&, float) { ++count; });
                    out[i] = static_cast<float>(count - 1);  // excluding itself
                    break;
                }
            }
        }
    });
}

template <int D>
size_t World<D>::memory_bytes() const {
    size_t total = bytes_of(fluid.x) + bytes_of(fluid.v) + bytes_of(fluid.a) + bytes_of(fluid.rho) + bytes_of(fluid.p) +
                   bytes_of(fluid.id) + bytes_of(boundary.x) + bytes_of(boundary.volume) + bytes_of(boundary.rest_fluid_part) + bytes_of(boundary.gain) + bytes_of(boundary.hydrostatic_offset) +
                   bytes_of(boundary.pressure_term) +
                   grid.memory_bytes() +
                   boundary.grid.memory_bytes() + boundary.soa.memory_bytes() + fluid_soa_.memory_bytes() + bytes_of(xsph_dv) + bytes_of(order_) + bytes_of(scratch_);
    for (const auto& attr : extra_) total += bytes_of(attr);
    for (const auto& list : list_chunks_) total += list.memory_bytes();
    for (const auto& list : boundary_list_chunks_) total += list.memory_bytes();
    for (const auto& list : boundary_list_f_) total += list.memory_bytes();
    for (const auto& axis : list_g_) {
        for (const auto& list : axis) total += list.memory_bytes();
        total += bytes_of(axis);
    }
    total += bytes_of(boundary_list_f_);
    total += bytes_of(boundary_list_chunks_) + bytes_of(boundary_list_end_) + bytes_of(boundary_wet_);
    total += bytes_of(list_chunks_) + bytes_of(list_end_);
    total += bytes_of(surface_normals);
    return total;
}

template class World<2>;
template class World<3>;

}  // namespace rivulet
