#include "solvers/pressure_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "parallel/communicator.h"

namespace rivulet {

template <int D>
StepResult step_failure(const World<D>& world, const std::string& cause) {
    char head[96];
    std::snprintf(head, sizeof head, "blew up at t = %.6g s (step %llu): ", world.time,
                  static_cast<unsigned long long>(world.steps));
    StepResult r;
    r.ok = false;
    r.message = head + cause;
    return r;
}

namespace {

// A distributed run's particle count, compression sum and largest compression over all ranks, in rank order.
void combine_ranks(Communicator& comm, double& count, double& sum, double& maximum) {
    const double mine[3] = {count, sum, maximum};
    const std::vector<double> all = comm.all_gather(mine, 3);
    count = sum = 0.0;
    for (size_t r = 0; r < all.size(); r += 3) {
        count += all[r];
        sum += all[r + 1];
        maximum = std::max(maximum, all[r + 2]);
    }
}

}  // namespace

template <int D>
void density_error(const World<D>& world, double& average, double& maximum) {
    const size_t n = world.owned_count();
    const size_t chunks = chunk_count(n, kGrain);
    std::vector<double> sum(chunks, 0.0), mx(chunks, 0.0);
    const double inv_rho0 = 1.0 / world.c.rest_density;
    parallel_for(*world.jobs, n, kGrain, [&](size_t b, size_t e) {
        double s = 0.0, m = 0.0;
        for (size_t i = b; i < e; ++i) {
            const double err = std::max(0.0, world.fluid.rho[i] * inv_rho0 - 1.0);
            s += err;
            m = std::max(m, err);
        }
        sum[b / kGrain] = s;
        mx[b / kGrain] = m;
    });
    double s = 0.0, m = 0.0;
    for (size_t k = 0; k < chunks; ++k) {
        s += sum[k];
        m = std::max(m, mx[k]);
    }
    double count = static_cast<double>(n);
    if (world.comm) combine_ranks(*world.comm, count, s, m);
    average = count > 0.0 ? s / count : 0.0;
    maximum = m;
}

namespace {

// density_blowup()'s verdict on the largest compression.
template <int D>
std::string blowup_cause(const World<D>& world, double maximum) {
    if (maximum <= world.def.solver.blowup_density_error) return "";
    char msg[160];
    std::snprintf(msg, sizeof msg, "density error %.3g exceeds solver.blowup_density_error = %.3g", maximum,
                  world.def.solver.blowup_density_error);
    return msg;
}

// allowed_dt() for the largest speed and acceleration.
template <int D>
double dt_for(const World<D>& world, double signal_speed, double pressure_speed, float vmax, float amax) {
    double dt = world.common_dt_limit(amax);
    const double speed = std::max(signal_speed + vmax, pressure_speed);
    if (speed > 0.0) dt = std::min(dt, world.def.solver.cfl * world.c.h / speed);
    return dt;
}

}  // namespace

template <int D>
std::string density_blowup(const World<D>& world, double& average) {
    double maximum = 0.0;
    density_error(world, average, maximum);
    return blowup_cause(world, maximum);
}

template <int D>
double allowed_dt(const World<D>& world, double signal_speed, double pressure_speed) {
    float vmax = 0.0f, amax = 0.0f;
    world.max_speed_and_acceleration(vmax, amax);
    return dt_for(world, signal_speed, pressure_speed, vmax, amax);
}

template <int D>
double hydrostatic_speed(const World<D>& world) {
    const float g = length(world.c.gravity);
    if (!(g > 0.0f)) return 0.0;
    const Vec<D> up = world.c.gravity * (-1.0f / g);
    struct Range {
        float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
    };
    const size_t n = world.owned_count();
    std::vector<Range> part(chunk_count(n, kGrain));
    parallel_for(*world.jobs, n, kGrain, [&](size_t b, size_t e) {
        Range r;
        for (size_t i = b; i < e; ++i) {
            const float height = dot(up, world.fluid.x[i]);
            r.lo = std::min(r.lo, height);
            r.hi = std::max(r.hi, height);
        }
        part[b / kGrain] = r;
    });
    Range all;
    for (const Range& r : part) {
        all.lo = std::min(all.lo, r.lo);
        all.hi = std::max(all.hi, r.hi);
    }
    double lo = all.lo, hi = all.hi;
    if (world.comm) {
        lo = global_min(*world.comm, lo);
        hi = global_max(*world.comm, hi);
    }
    return hi > lo ? std::sqrt(static_cast<double>(g) * (hi - lo)) : 0.0;
}

template <int D>
std::string density_blowup_and_allowed_dt(const World<D>& world, double signal_speed, double pressure_speed, double& average,
                                          double& dt, double& largest) {
    // density_error() and World::max_speed_and_acceleration() per chunk, combined in the same order.
    struct Partial {
        double sum = 0.0, max = 0.0;
        float v2 = 0.0f, a2 = 0.0f;
    };
    const size_t n = world.owned_count();
    std::vector<Partial> part(chunk_count(n, kGrain));
    const double inv_rho0 = 1.0 / world.c.rest_density;
    parallel_for(*world.jobs, n, kGrain, [&](size_t b, size_t e) {
        Partial p;
        for (size_t i = b; i < e; ++i) {
            const double err = std::max(0.0, world.fluid.rho[i] * inv_rho0 - 1.0);
            p.sum += err;
            p.max = std::max(p.max, err);
            p.v2 = std::max(p.v2, length_squared(world.fluid.v[i]));
            p.a2 = std::max(p.a2, length_squared(world.fluid.a[i]));
        }
        part[b / kGrain] = p;
    });
    Partial all;
    for (const Partial& p : part) {
        all.sum += p.sum;
        all.max = std::max(all.max, p.max);
        all.v2 = std::max(all.v2, p.v2);
        all.a2 = std::max(all.a2, p.a2);
    }
    double count = static_cast<double>(n);
    if (world.comm) {
        combine_ranks(*world.comm, count, all.sum, all.max);
        const double mine[2] = {all.v2, all.a2};
        const std::vector<double> both = world.comm->all_gather(mine, 2);
        for (size_t r = 0; r < both.size(); r += 2) {
            all.v2 = std::max(all.v2, static_cast<float>(both[r]));
            all.a2 = std::max(all.a2, static_cast<float>(both[r + 1]));
        }
    }
    average = count > 0.0 ? all.sum / count : 0.0;
    largest = all.max;
    dt = dt_for(world, signal_speed, pressure_speed, std::sqrt(all.v2), std::sqrt(all.a2));
    return blowup_cause(world, all.max);
}

template <int D>
StepResult integrate_step(World<D>& world, double dt) {
    const std::string bad = world.check_accelerations();
    if (!bad.empty()) return step_failure(world, bad);
    if (dt < world.def.solver.dt_min) {
        char msg[160];
        std::snprintf(msg, sizeof msg, "time step %.3g s fell below solver.dt_min = %.3g s", dt, world.def.solver.dt_min);
        return step_failure(world, msg);
    }
    if (!world.kick_drift(static_cast<float>(dt))) {
        const std::string escaped = world.check_positions();
        world.undo_kick_drift(static_cast<float>(dt));  // keep the last good state
        return step_failure(world, escaped);
    }
    return advance_clock(world, dt);
}

template <int D>
StepResult advance_clock(World<D>& world, double dt) {
    world.time += dt;
    world.dt = dt;
    ++world.steps;
    StepResult r;
    r.dt = dt;
    return r;
}

template <int D>
StepResult finish_step(World<D>& world, double signal_speed, double dt_cap) {
    const std::string bad = world.check_accelerations();
    if (!bad.empty()) return step_failure(world, bad);
    float vmax = 0.0f, amax = 0.0f;
    world.max_speed_and_acceleration(vmax, amax);
    double dt = world.common_dt_limit(amax);
    if (signal_speed + vmax > 0.0) dt = std::min(dt, world.def.solver.cfl * world.c.h / (signal_speed + vmax));
    if (dt < world.def.solver.dt_min) {
        char msg[200];
        std::snprintf(msg, sizeof msg,
                      "time step %.3g s fell below solver.dt_min = %.3g s (max speed %.3g m/s, max acceleration %.3g m/s^2)",
                      dt, world.def.solver.dt_min, vmax, amax);
        return step_failure(world, msg);
    }
    return integrate_step(world, landing_dt(dt, dt_cap));
}

template StepResult step_failure<2>(const World<2>&, const std::string&);
template StepResult step_failure<3>(const World<3>&, const std::string&);
template std::string density_blowup<2>(const World<2>&, double&);
template std::string density_blowup<3>(const World<3>&, double&);
template void density_error<2>(const World<2>&, double&, double&);
template void density_error<3>(const World<3>&, double&, double&);
template StepResult advance_clock<2>(World<2>&, double);
template StepResult advance_clock<3>(World<3>&, double);
template double allowed_dt<2>(const World<2>&, double, double);
template double hydrostatic_speed<2>(const World<2>&);
template double hydrostatic_speed<3>(const World<3>&);
template double allowed_dt<3>(const World<3>&, double, double);
template std::string density_blowup_and_allowed_dt<2>(const World<2>&, double, double, double&, double&, double&);
template std::string density_blowup_and_allowed_dt<3>(const World<3>&, double, double, double&, double&, double&);
template StepResult integrate_step<2>(World<2>&, double);
template StepResult integrate_step<3>(World<3>&, double);
template StepResult finish_step<2>(World<2>&, double, double);
template StepResult finish_step<3>(World<3>&, double, double);

}  // namespace rivulet
