// Implicit incompressible SPH: M. Ihmsen, J. Cornelis, B. Solenthaler, C. Horvath and M. Teschner (2014),
// "Implicit incompressible SPH", IEEE Transactions on Visualization and Computer Graphics 20(3), 426-435.
// Boundary terms in the boundary-aware form of Koschier, Bender, Solenthaler & Teschner (2019), "Smoothed
// particle hydrodynamics techniques for the physics based simulation of fluids and solids", Eurographics
// tutorial, section 3.3 (static Akinci boundary particles b with psi_b = rho0 V_b). The boundary particles
// carry pressures p_b of their own, extrapolated from the fluid in every Jacobi iteration (Band et al. 2018,
// "Pressure boundaries for implicit incompressible SPH", in the Shepard form of Adami et al. 2012, see
// boundaries/pressure_boundary_band2018.h), and the force is the pair force
// a_i -= psi_b (p_i + p_b) / rho_i^2 grad W_ib, used consistently in the solve and in the force. (Before,
// mirrored: p_b = p_i, gamma = 2 below; the floor layer then carried twice one layer's pressure step.)
//
// Per step (dt chosen first from the CFL condition on particle speed, dt <= cfl h / v_max; see allowed_dt):
//   rho_i      = sum_j m W_ij + sum_b psi_b W_ib
//   v_i^adv    = v_i + dt a_i^np                                            (gravity + viscosity)
//   d_ii       = -dt^2 (sum_j m / rho_i^2 grad W_ij + gamma sum_b psi_b / rho_i^2 grad W_ib)   (paper eq. 9,
//                gamma = 1: the particle's own share of the boundary pair force)
//   rho_i^adv  = rho0 + (dt / dt_free) (rho_i - rho0)
//                + dt (sum_j m (v_i^adv - v_j^adv) . grad W_ij + sum_b psi_b v_i^adv . grad W_ib)
//                (dt_free: the step the CFL and common limits allow; dt < dt_free only for a step shortened
//                to land on an output time, below; a full step has rho_i + dt (...), as the paper)
//   a_ii       = sum_j m (d_ii - d_ji) . grad W_ij + sum_b psi_b d_ii . grad W_ib,
//                d_ji = -dt^2 m / rho_i^2 grad W_ji = dt^2 m / rho_i^2 grad W_ij             (eq. 12)
//   p_i^0      = p_i(previous step) / 2                                     (warm start, kept in cell order
//                                                                            with World::add_attribute;
//                times min(1, dt_last / dt) after a step shortened to land on an output time, below)
//   relaxed Jacobi, omega = 0.5 (eq. 13), iteration l:
//     p_b^l    = max(0, (sum_f p_f^l W_bf + rho0 g . sum_f (x_b - x_f) W_bf) / sum_f W_bf)
//     S_i      = sum_j d_ij p_j^l + sum_b e_ib p_b^l = -dt^2 (sum_j m p_j^l / rho_j^2 grad W_ij
//                + sum_b psi_b p_b^l / rho_i^2 grad W_ib)           (p_b^l frozen within the sweep: a_ii
//                is that of the fluid unknowns; measured, counting the mirror's share in a_ii changes
//                a floor particle's a_ii by 0.2% only)
//     o_i      = sum_j m (S_i - d_jj p_j^l - (S_j - d_ji p_i^l)) . grad W_ij + sum_b psi_b S_i . grad W_ib
//     rho_i^l  = rho_i^adv + a_ii p_i^l + o_i                               (density the pressures give)
//     p_i^l+1  = max(0, (1 - omega) p_i^l + omega (rho0 - rho_i^adv - o_i) / a_ii)
//   until the mean residual of the complementarity problem (|rho_i^l / rho0 - 1| where p_i^l > 0,
//   max(0, rho_i^l / rho0 - 1) where p_i^l = 0) is <= solver.max_density_error and l >= solver.min_iterations,
//   or l = solver.max_iterations. The reported error is the mean compression max(0, rho_i^l / rho0 - 1).
//   (A criterion on compression alone accepts a warm-started pressure that is too high: the fluid it
//   over-expands shows no compression, and the excess pressure launched particles in our measurements.)
//   a_i = a_i^np + a_i^p with dt^2 a_i^p = d_ii p_i + S_i (p_b from the final p), then v += dt a,
//   x += dt v (symplectic Euler).
//
// Steps shortened to land on an output time (`rivulet run --every`, Simulation::advance_to, the web page's
// frames) correct only dt / dt_free of the present density error, and the next step's warm start is scaled
// by min(1, dt_last / dt), as DFSPH and PCISPH do. The paper's step removes the whole present error in any
// dt, with a pressure ~ 1/dt^2 and a velocity of the error's displacement over dt; half of that pressure,
// warm-starting the next, full-length step, is then applied over a step up to hundreds of times longer.
// Measured (Release, 2 threads): the comparison's 2D dam break (39,903 particles, spacing 1.03 mm,
// dt_max 0.5 ms, frames every 5 ms, scripts/compare-solvers.sh) blew up at t = 0.0301 s (step 62): step 61,
// 2.9 us long, landed on t = 0.03 s, raised the largest speed from 0.78 to 3.06 m/s, and the next step ran
// 100 iterations to a largest compression of 69%; now it runs its 0.1 s (290 steps, 20.8 iterations per
// step, mean density error 0.096%). The shipped dam_break_2d at dt_max 1 ms blew up at t = 0.1003 s after a
// 7.1 us step onto t = 0.1 s (pressures up to 10 MPa in that step), and now runs. A 1 us step in the settled
// tank sent a particle through the wall; now the 20 steps after it reach 1.5 to 2.04 times the largest
// speed of a control run without it (tests/test_solver_iisph.cpp). Full steps are unchanged to the bit.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "boundaries/pressure_boundary_band2018.h"
#include "solvers/neighbor_list.h"
#include "solvers/pressure_solver.h"

namespace rivulet {

namespace {

constexpr float kOmega = 0.5f;      // Jacobi relaxation (Ihmsen et al. 2014, section 3.3)
constexpr float kWarmStart = 0.5f;  // p^0 = kWarmStart * p(previous step) (ibid., section 3.4)
constexpr float kGamma = 1.0f;      // own-pressure share of the boundary pair force (the boundary's p_b is separate)

template <int D>
class Iisph final : public PressureSolver<D> {
public:
    explicit Iisph(World<D>& w) : previous_pressure_(w.add_attribute(0.0f)) {}

    StepResult step(World<D>& w, double dt_cap) override {
        double dt = 0.0;
        StepResult early;
        if (!begin_projection_step(w, neighbors_, dt_cap, dt, this->report_, early)) return early;
        const double dt_free = allowed_dt(w, 0.0);  // the step the CFL condition allows (dt may be shorter)

        const size_t n = w.fluid.size();
        const size_t chunks = chunk_count(n, kGrain);
        d_ii_.resize(n);
        boundary_grad_.resize(n);
        v_adv_.resize(n);
        S_.resize(n);
        a_ii_.resize(n);
        b_.resize(n);
        p_next_.resize(n);
        err_sum_.resize(chunks);
        residual_sum_.resize(chunks);

        const float fdt = static_cast<float>(dt), dt2 = fdt * fdt;
        const float m = w.c.mass, rho0 = w.c.rest_density, inv_rho0 = 1.0f / rho0;
        const std::vector<Vec<D>>& v = w.fluid.v;
        std::vector<Vec<D>>& a = w.fluid.a;
        const std::vector<float>& rho = w.fluid.rho;
        const std::vector<float>& volume = w.boundary.volume;
        std::vector<float>& warm = w.attribute(previous_pressure_);
        std::vector<float>& p = w.fluid.p;
        // After a step shortened to land on an output time, the warm start is scaled by dt_last / dt (see
        // the header comment).
        const float warm_scale = kWarmStart * (last_short_ ? std::min(1.0f, last_dt_ / fdt) : 1.0f);
        // Share of the present density error rho_i - rho0 this step corrects: dt / dt_free (a step shortened
        // to land on an output time corrects only its share; see the header comment).
        const float fraction = static_cast<float>(std::min(1.0, dt / dt_free));
        // d_ii and the advected velocity.
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                Vec<D> fluid_grad{}, boundary_grad{};
                neighbors_.for_fluid(i, [&](uint32_t, const Vec<D>& g) { fluid_grad += g; });
                neighbors_.for_boundary(i, [&](uint32_t k, const Vec<D>& g) { boundary_grad += g * volume[k]; });
                const float inv_rho2 = 1.0f / (rho[i] * rho[i]);
                d_ii_[i] = (fluid_grad * m + boundary_grad * (kGamma * rho0)) * (-dt2 * inv_rho2);
                boundary_grad_[i] = boundary_grad;
                v_adv_[i] = v[i] + a[i] * fdt;
            }
        });
        // Advected density, diagonal a_ii, warm start.
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const Vec<D> vi = v_adv_[i], dii = d_ii_[i];
                const float dji_scale = dt2 * m / (rho[i] * rho[i]);
                float div = 0.0f, aii = 0.0f;
                neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) {
                    div += m * dot(vi - v_adv_[j], g);
                    aii += m * dot(dii - g * dji_scale, g);
                });
                // Static boundary: sum_b psi_b x . grad W_ib = rho0 x . sum_b V_b grad W_ib.
                div += rho0 * dot(vi, boundary_grad_[i]);
                aii += rho0 * dot(dii, boundary_grad_[i]);
                // rho0 - rho_adv with rho_adv = rho0 + fraction (rho_i - rho0) + dt div (rho_i itself for a
                // full step, so that full steps compute what they did before, to the bit)
                const float rho_start = fraction < 1.0f ? rho0 + fraction * (rho[i] - rho0) : rho[i];
                b_[i] = rho0 - (rho_start + fdt * div);
                a_ii_[i] = aii;
                p[i] = warm_scale * warm[i];
            }
        });

        boundary_pressure_.build(w);
        const SolverDef& s = w.def.solver;
        int iterations = 0;
        double reached = 0.0;
        while (iterations < s.max_iterations) {
            // S_i = sum_j d_ij p_j + the boundary pressures' share, -dt^2 rho0 / rho_i^2 sum_b V_b p_b grad W_ib.
            boundary_pressure_.update(p);
            parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
                for (size_t i = b; i < e; ++i) {
                    Vec<D> sum{}, bsum{};
                    neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) { sum += g * (p[j] / (rho[j] * rho[j])); });
                    neighbors_.for_boundary(i, [&](uint32_t k, const Vec<D>& g) {
                        bsum += g * (volume[k] * boundary_pressure_.pressure(k));
                    });
                    S_[i] = sum * (-dt2 * m) + bsum * (-dt2 * rho0 / (rho[i] * rho[i]));
                }
            });
            // Jacobi update into p_next, residual per chunk.
            parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
                double es = 0.0, rs = 0.0;
                for (size_t i = b; i < e; ++i) {
                    const Vec<D> Si = S_[i];
                    const float pi = p[i];
                    const float dji_scale = dt2 * m / (rho[i] * rho[i]);
                    float o = 0.0f;
                    neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) {
                        // S_i - d_jj p_j - (S_j - d_ji p_i), with d_ji = dji_scale g.
                        const Vec<D> t = Si - d_ii_[j] * p[j] - S_[j] + g * (dji_scale * pi);
                        o += m * dot(t, g);
                    });
                    o += rho0 * dot(Si, boundary_grad_[i]);
                    const float aii = a_ii_[i];
                    const float rho_l = rho0 - b_[i] + aii * pi + o;
                    const float compression = std::max(0.0f, rho_l * inv_rho0 - 1.0f);
                    es += compression;
                    rs += pi > 0.0f ? std::fabs(rho_l * inv_rho0 - 1.0f) : compression;
                    p_next_[i] = std::fabs(aii) > 1e-30f ? std::max(0.0f, (1.0f - kOmega) * pi + kOmega * (b_[i] - o) / aii)
                                                         : 0.0f;
                }
                err_sum_[b / kGrain] = es;
                residual_sum_[b / kGrain] = rs;
            });
            p.swap(p_next_);
            double total = 0.0, residual = 0.0;
            for (size_t k = 0; k < chunks; ++k) {
                total += err_sum_[k];
                residual += residual_sum_[k];
            }
            reached = n ? total / static_cast<double>(n) : 0.0;
            residual = n ? residual / static_cast<double>(n) : 0.0;
            ++iterations;
            if (residual <= s.max_density_error && iterations >= s.min_iterations) break;
        }

        // Pressure accelerations (from the cached gradients) and the warm start.
        boundary_pressure_.update(p);
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const float inv_rho2 = 1.0f / (rho[i] * rho[i]);
                const float pi_term = p[i] * inv_rho2;
                Vec<D> ai{};
                neighbors_.for_fluid(i, [&](uint32_t j, const Vec<D>& g) {
                    ai -= g * (m * (pi_term + p[j] / (rho[j] * rho[j])));
                });
                neighbors_.for_boundary(i, [&](uint32_t k, const Vec<D>& g) {
                    ai -= g * (rho0 * volume[k] * boundary_pressure_.pressure(k) * inv_rho2);
                });
                a[i] += ai - boundary_grad_[i] * (rho0 * kGamma * pi_term);
                warm[i] = p[i];
            }
        });
        last_dt_ = fdt;
        last_short_ = dt < dt_free;
        this->report_ = SolverReport{iterations, 0, reached};
        return integrate_step(w, dt);
    }

    size_t memory_bytes() const override {
        return neighbors_.memory_bytes() + boundary_pressure_.memory_bytes() +
               vector_bytes(d_ii_, v_adv_, S_, boundary_grad_, a_ii_, b_, p_next_, err_sum_, residual_sum_);
    }

private:
    size_t previous_pressure_;  // World attribute: last step's pressure (Pa), for the warm start
    float last_dt_ = 0.0f;      // the last step (s), 0 before the first
    bool last_short_ = false;   // the last step was shorter than the CFL step (it landed on an output time)
    NeighborList<D> neighbors_;
    PressureBoundary<D> boundary_pressure_;
    std::vector<Vec<D>> d_ii_, v_adv_, S_, boundary_grad_;  // boundary_grad_ = sum_b V_b grad W_ib
    std::vector<float> a_ii_, b_, p_next_;
    std::vector<double> err_sum_, residual_sum_;
};

template <int D>
std::unique_ptr<PressureSolver<D>> make(World<D>& w) { return std::make_unique<Iisph<D>>(w); }

}  // namespace

/// Registry entry for the implicit incompressible solver.
SolverEntry iisph_solver_entry() {
    return {"iisph", "implicit incompressible SPH, relaxed Jacobi on the pressure Poisson equation (Ihmsen et al. 2014)",
            &make<2>, &make<3>};
}

}  // namespace rivulet
