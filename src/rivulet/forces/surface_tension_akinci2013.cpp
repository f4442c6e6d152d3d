#include "forces/surface_tension_akinci2013.h"

#include <cmath>

#include "parallel/halo.h"
#include "world.h"

namespace rivulet {

template <int D>
float cohesion_kernel_akinci2013(float r, float H) {
    if (r <= 0.0f || r > H) return 0.0f;
    constexpr float pi = 3.14159265358979323846f;
    // 3D: 32 / (pi H^9) (eq. 2). 2D: sigma / H^8 with sigma = 12.834, from the condition that
    // int C 2 pi r dr = int C_3D 4 pi r^2 dr (= 0.23512, both evaluated by quadrature).
    const float H3 = H * H * H;
    const float H6 = H3 * H3;
    const float sigma = D == 3 ? 32.0f / (pi * H6 * H3) : 12.834f / (H6 * H * H);
    const float t = (H - r) * r;
    const float t3 = t * t * t;
    if (2.0f * r > H) return sigma * t3;
    return sigma * (2.0f * t3 - H6 / 64.0f);
}

template <int D>
void add_surface_tension_akinci2013(World<D>& w, std::vector<Vec<D>>& normals) {
    // The owned particles' normals, then the ghosts' from their owners (their own neighbourhoods are cut
    // at the halo's edge); the accelerations of the owned particles read both.
    const size_t n = w.owned_count();
    normals.resize(w.fluid.size());
    const Kernel<D>& W = w.c.kernel;
    const float m = w.c.mass, rho0 = w.c.rest_density, H = w.c.H, gamma = w.c.surface_tension;
    parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            Vec<D> ni{};
            w.for_each_fluid_neighbor(w.fluid.x[i], [&](uint32_t j, const Vec<D>& xij, float r2) {
                if (r2 > 0.0f) ni += W.gradient(xij, std::sqrt(r2)) * (m / w.fluid.rho[j]);
            });
            normals[i] = ni * H;
        }
    });
    exchange_ghosts(w.halo(), normals);
    parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const Vec<D> ni = normals[i];
            const float rhoi = w.fluid.rho[i];
            Vec<D> acc{};
            w.for_each_fluid_neighbor(w.fluid.x[i], [&](uint32_t j, const Vec<D>& xij, float r2) {
                if (r2 <= 0.0f) return;
                const float r = std::sqrt(r2);
                const float K = 2.0f * rho0 / (rhoi + w.fluid.rho[j]);
                const Vec<D> cohesion = xij * (m * cohesion_kernel_akinci2013<D>(r, H) / r);
                acc += (cohesion + (ni - normals[j])) * K;
            });
            w.fluid.a[i] -= acc * gamma;
        }
    });
}

template float cohesion_kernel_akinci2013<2>(float, float);
template float cohesion_kernel_akinci2013<3>(float, float);
template void add_surface_tension_akinci2013<2>(World<2>&, std::vector<Vec<2>>&);
template void add_surface_tension_akinci2013<3>(World<3>&, std::vector<Vec<3>>&);

}  // namespace rivulet
