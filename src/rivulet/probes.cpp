// Pressure probes and wave gauges (see probes.h for the method and its sources). Plain loops over the fluid:
// the World's grid is sorted at the start of a step and the particles have moved since, so a grid query
// between steps could miss a neighbour that crossed a cell face. One pass per probe (O(N)); a height probe
// first keeps the particles within the support of its line and scans those.
//
// Over several ranks each rank reads its owned particles: a pressure probe's two sums are added over the
// ranks in rank order, and a height probe's line particles (a column one support radius wide) are sent to
// every rank, in rank order, which all scan the same set. Two collective calls per sample, whatever the
// number of probes.
#include "probes.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "parallel/communicator.h"
#include "world.h"

namespace rivulet {

namespace {

/// Bisection steps of a height probe's crossing: a quarter spacing halved 24 times is below float resolution.
constexpr int kBisections = 24;

/// The free-surface level of the kernel sum (see probes.h).
constexpr double kSurfaceLevel = 0.5;

/// Calls f(j, V_j W(x - x_j)) for the fluid particles within the support of x.
template <int D, class F>
void for_each_weight(const ProbeFluid<D>& fluid, const Vec<D>& x, F&& f) {
    const float H = fluid.kernel.support_radius();
    const float H2 = H * H;
    for (size_t j = 0; j < fluid.count; ++j) {
        const float r2 = length_squared(x - fluid.x[j]);
        if (r2 >= H2) continue;
        const double w = static_cast<double>(fluid.kernel.value(std::sqrt(r2)));
        f(j, static_cast<double>(fluid.mass) / fluid.rho[j] * w);
    }
}

}  // namespace

template <int D>
double probe_kernel_sum(const ProbeFluid<D>& fluid, const Vec<D>& x) {
    double sum = 0.0;
    for_each_weight(fluid, x, [&](size_t, double vw) { sum += vw; });
    return sum;
}

template <int D>
double probe_pressure(const ProbeFluid<D>& fluid, const Vec<D>& x) {
    double sum = 0.0, weighted = 0.0;
    for_each_weight(fluid, x, [&](size_t j, double vw) {
        sum += vw;
        weighted += vw * fluid.p[j];
    });
    return sum > 0.0 ? weighted / sum : 0.0;
}

namespace {

/// Appends the positions and densities of the particles within the support of the vertical line through
/// `at` (horizontal distance below H) to x and rho.
template <int D>
void line_particles(const ProbeFluid<D>& fluid, const Vec<D>& at, std::vector<Vec<D>>& x, std::vector<float>& rho) {
    const float H = fluid.kernel.support_radius();
    for (size_t j = 0; j < fluid.count; ++j) {
        float d2 = 0.0f;
        for (int a = 0; a < D; ++a)
            if (a != 1) d2 += (at[a] - fluid.x[j][a]) * (at[a] - fluid.x[j][a]);
        if (d2 >= H * H) continue;
        x.push_back(fluid.x[j]);
        rho.push_back(fluid.rho[j]);
    }
}

/// probe_height() over the particles of its line only (line.count of them).
template <int D>
double line_height(const ProbeFluid<D>& line, const Vec<D>& at, float floor, float ceiling, float step) {
    auto sum_at = [&](double y) {
        Vec<D> point = at;
        point[1] = static_cast<float>(y);
        return probe_kernel_sum(line, point);
    };

    const int steps = std::max(1, static_cast<int>(std::ceil((ceiling - floor) / step)));
    bool wet = false;
    double below = floor;  // the last height found wet
    for (int k = 0; k <= steps; ++k) {
        const double y = std::min(static_cast<double>(ceiling), static_cast<double>(floor) + k * double{step});
        if (sum_at(y) >= kSurfaceLevel) {
            wet = true;
            below = y;
            continue;
        }
        if (!wet) continue;
        double above = y;  // S(below) >= 0.5 > S(above)
        for (int b = 0; b < kBisections; ++b) {
            const double mid = 0.5 * (below + above);
            (sum_at(mid) >= kSurfaceLevel ? below : above) = mid;
        }
        return 0.5 * (below + above);
    }
    return wet ? static_cast<double>(ceiling) : static_cast<double>(floor);
}

/// The point of a probe: [x, y(, z)] for a pressure probe; x (and z) of a height probe's line, y = 0.
template <int D>
Vec<D> probe_point(const ProbeDef& probe) {
    Vec<D> at;
    if (probe.kind == "height") {
        at[0] = static_cast<float>(probe.position[0]);
        if (D == 3) at[D - 1] = static_cast<float>(probe.position[1]);  // [x, z]
    } else {
        for (int a = 0; a < D; ++a) at[a] = static_cast<float>(probe.position[a]);
    }
    return at;
}

/// The height probes' scan range and step: the domain's floor to its ceiling, in quarter spacings.
struct HeightScan {
    float floor, ceiling, step;
};
HeightScan height_scan(const BoxDef& domain, double spacing) {
    return {static_cast<float>(domain.min[1]), static_cast<float>(domain.max[1]), static_cast<float>(0.25 * spacing)};
}

/// sample_probes() over the owned particles of every rank of `comm` (see the top of this file); the same
/// values on every rank.
template <int D>
std::vector<double> sample_probes_distributed(Communicator& comm, const ProbeFluid<D>& fluid,
                                              const std::vector<ProbeDef>& probes, const BoxDef& domain,
                                              double spacing) {
    const size_t n = probes.size();
    // Pressure probes: sum_j p_j V_j W and sum_j V_j W per probe, added over the ranks.
    std::vector<double> sums(2 * n, 0.0);
    // Height probes: this rank's line particles, as (x, rho) records, probe after probe with a count first.
    std::vector<char> lines;
    auto put = [&](const void* p, size_t bytes) {
        lines.insert(lines.end(), static_cast<const char*>(p), static_cast<const char*>(p) + bytes);
    };
    for (size_t k = 0; k < n; ++k) {
        const Vec<D> at = probe_point<D>(probes[k]);
        if (probes[k].kind == "height") {
            std::vector<Vec<D>> x;
            std::vector<float> rho;
            line_particles(fluid, at, x, rho);
            const uint64_t count = x.size();
            put(&count, sizeof count);
            if (count == 0) continue;
            put(x.data(), x.size() * sizeof(Vec<D>));
            put(rho.data(), rho.size() * sizeof(float));
        } else {
            for_each_weight(fluid, at, [&](size_t j, double vw) {
                sums[2 * k] += vw * fluid.p[j];
                sums[2 * k + 1] += vw;
            });
        }
    }
    global_sums(&comm, sums.data(), sums.size());
    const std::vector<std::vector<char>> received =
        comm.exchange(std::vector<std::vector<char>>(static_cast<size_t>(comm.size()), lines));

    const HeightScan scan = height_scan(domain, spacing);
    std::vector<size_t> offset(received.size(), 0);  // read position in each rank's records
    std::vector<double> values(n, 0.0);
    for (size_t k = 0; k < n; ++k) {
        if (probes[k].kind != "height") {
            values[k] = sums[2 * k + 1] > 0.0 ? sums[2 * k] / sums[2 * k + 1] : 0.0;
            continue;
        }
        std::vector<Vec<D>> x;
        std::vector<float> rho;
        for (size_t r = 0; r < received.size(); ++r) {
            const char* c = received[r].data() + offset[r];
            uint64_t count;
            std::memcpy(&count, c, sizeof count);
            c += sizeof count;
            offset[r] += sizeof count + count * (sizeof(Vec<D>) + sizeof(float));
            if (count == 0) continue;
            const size_t first = x.size();
            x.resize(first + count);
            rho.resize(first + count);
            std::memcpy(x.data() + first, c, count * sizeof(Vec<D>));
            std::memcpy(rho.data() + first, c + count * sizeof(Vec<D>), count * sizeof(float));
        }
        ProbeFluid<D> line = fluid;
        line.x = x.data();
        line.rho = rho.data();
        line.p = nullptr;
        line.count = x.size();
        values[k] = line_height(line, probe_point<D>(probes[k]), scan.floor, scan.ceiling, scan.step);
    }
    return values;
}

}  // namespace

template <int D>
double probe_height(const ProbeFluid<D>& fluid, const Vec<D>& at, float floor, float ceiling, float step) {
    std::vector<Vec<D>> x;
    std::vector<float> rho;
    line_particles(fluid, at, x, rho);
    ProbeFluid<D> line = fluid;
    line.x = x.data();
    line.rho = rho.data();
    line.p = nullptr;
    line.count = x.size();
    return line_height(line, at, floor, ceiling, step);
}

template <int D>
std::vector<double> sample_probes(const ProbeFluid<D>& fluid, const std::vector<ProbeDef>& probes,
                                  const BoxDef& domain, double spacing) {
    const HeightScan scan = height_scan(domain, spacing);
    std::vector<double> values;
    values.reserve(probes.size());
    for (const ProbeDef& probe : probes) {
        const Vec<D> at = probe_point<D>(probe);
        values.push_back(probe.kind == "height" ? probe_height(fluid, at, scan.floor, scan.ceiling, scan.step)
                                                : probe_pressure(fluid, at));
    }
    return values;
}

template <int D>
std::vector<double> sample_probes(const World<D>& world) {
    ProbeFluid<D> fluid;
    fluid.x = world.fluid.x.data();
    fluid.rho = world.fluid.rho.data();
    fluid.p = world.fluid.p.data();
    fluid.count = world.owned_count();  // the ghosts are other ranks' particles
    fluid.mass = world.c.mass;
    fluid.kernel = world.c.kernel;
    if (world.comm && world.comm->size() > 1)
        return sample_probes_distributed(*world.comm, fluid, world.def.probes, world.def.domain,
                                         world.def.particle_spacing);
    return sample_probes(fluid, world.def.probes, world.def.domain, world.def.particle_spacing);
}

template double probe_kernel_sum<2>(const ProbeFluid<2>&, const Vec<2>&);
template double probe_kernel_sum<3>(const ProbeFluid<3>&, const Vec<3>&);
template double probe_pressure<2>(const ProbeFluid<2>&, const Vec<2>&);
template double probe_pressure<3>(const ProbeFluid<3>&, const Vec<3>&);
template double probe_height<2>(const ProbeFluid<2>&, const Vec<2>&, float, float, float);
template double probe_height<3>(const ProbeFluid<3>&, const Vec<3>&, float, float, float);
template std::vector<double> sample_probes<2>(const ProbeFluid<2>&, const std::vector<ProbeDef>&, const BoxDef&, double);
template std::vector<double> sample_probes<3>(const ProbeFluid<3>&, const std::vector<ProbeDef>&, const BoxDef&, double);
template std::vector<double> sample_probes<2>(const World<2>&);
template std::vector<double> sample_probes<3>(const World<3>&);

}  // namespace rivulet
