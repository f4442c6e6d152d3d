// World<D>: checks for a blown-up state, whole-fluid statistics, display fields and memory use.
#include "world.h"

#include <algorithm>
#include <cmath>

#include "free_surface_depth.h"
#include "parallel/communicator.h"
#include "world_internal.h"

namespace rivulet {

namespace {

template <class T>
size_t bytes_of(const std::vector<T>& v) { return v.capacity() * sizeof(T); }

}  // namespace

template <int D>
std::string World<D>::check_accelerations() const {
    std::string cause;
    for (size_t i = 0; i < owned_count() && cause.empty(); ++i)
        for (int a = 0; a < D; ++a)
            if (!std::isfinite(fluid.a[i][a])) {
                cause = "non-finite acceleration (NaN or Inf) at particle " + std::to_string(fluid.id[i]);
                break;
            }
    return comm ? first_message(*comm, cause) : cause;
}

template <int D>
std::string World<D>::check_positions() const {
    const int layers = boundary_layers(def.fluid.kernel.support_ratio);
    const float slack = static_cast<float>(layers) * c.spacing;
    std::string cause;
    for (size_t i = 0; i < owned_count() && cause.empty(); ++i)
        for (int a = 0; a < D; ++a) {
            const float x = fluid.x[i][a];
            if (!std::isfinite(x)) {
                cause = "non-finite position at particle " + std::to_string(fluid.id[i]);
                break;
            }
            if (x < c.lower[a] - slack || x > c.upper[a] + slack) {
                cause = "particle " + std::to_string(fluid.id[i]) + " went through the walls of the domain";
                break;
            }
        }
    return comm ? first_message(*comm, cause) : cause;
}

template <int D>
Stats World<D>::stats() const {
    struct Partial {
        double err_sum = 0, err_max = 0, ke = 0, pe = 0, v2max = 0, mom[3] = {0, 0, 0};
    };
    const size_t owned = owned_count();
    const size_t chunks = chunk_count(owned, kGrain);
    std::vector<Partial> part(chunks);
    const double m = c.mass, rho0 = c.rest_density;
    parallel_for(*jobs, owned, kGrain, [&](size_t b, size_t e) {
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
    s.particles = owned;
    double err_sum = 0.0, v2max = 0.0;
    for (const Partial& p : part) {
        err_sum += p.err_sum;
        s.density_error_max = std::max(s.density_error_max, p.err_max);
        s.kinetic_energy += p.ke;
        s.potential_energy += p.pe;
        v2max = std::max(v2max, p.v2max);
        for (int a = 0; a < 3; ++a) s.momentum[a] += p.mom[a];
    }
    if (comm) {
        // Every rank's partial results, combined in rank order: the same numbers on every rank.
        const double mine[9] = {static_cast<double>(owned), err_sum, s.density_error_max, s.kinetic_energy,
                                s.potential_energy, v2max, s.momentum[0], s.momentum[1], s.momentum[2]};
        const std::vector<double> all = comm->all_gather(mine, 9);
        double sums[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
        for (size_t r = 0; r < all.size(); r += 9)
            for (int k = 0; k < 9; ++k) sums[k] = (k == 2 || k == 5) ? std::max(sums[k], all[r + k]) : sums[k] + all[r + k];
        s.particles = static_cast<size_t>(sums[0]);
        err_sum = sums[1];
        s.density_error_max = sums[2];
        s.kinetic_energy = sums[3];
        s.potential_energy = sums[4];
        v2max = sums[5];
        for (int a = 0; a < 3; ++a) s.momentum[a] = sums[6 + a];
    }
    s.density_error_avg = s.particles ? err_sum / static_cast<double>(s.particles) : 0.0;
    s.max_speed = std::sqrt(v2max);
    return s;
}

template <int D>
void World<D>::compute_field(Field field, float* out) const {
    const Kernel<D>& W = c.kernel;
    const float m = c.mass, rho0 = c.rest_density;
    if (field == Field::dynamic_pressure) {
        // p_i - rho0 |g| depth_i, depth below the free surface of the liquid above (free_surface_depth.h).
        const float g = length(c.gravity);
        if (g > 0.0f && owned_count() > 0) {
            free_surface_depths<D>(fluid.x.data(), owned_count(), c.gravity * (-1.0f / g), c.spacing, out);
            for (size_t i = 0; i < owned_count(); ++i) out[i] = fluid.p[i] - rho0 * g * out[i];
        } else {
            std::copy(fluid.p.begin(), fluid.p.begin() + static_cast<std::ptrdiff_t>(owned_count()), out);
        }
        return;
    }
    parallel_for(*jobs, owned_count(), kGrain, [&](size_t b, size_t e) {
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
                case Field::dynamic_pressure: break;  // above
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
