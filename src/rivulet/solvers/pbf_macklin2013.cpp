// Position based fluids: M. Macklin & M. Mueller (2013), "Position based fluids", ACM Transactions on
// Graphics 32(4), 104 (SIGGRAPH), Algorithm 1.
//
// One step:
//   1. rho_i at the current positions, non-pressure accelerations a_i (gravity, the scene's viscosity,
//      surface tension, the user force), dt from the CFL condition on particle speed.
//   2. Prediction: v_i += dt a_i, x*_i = x_i + dt v_i; re-sort and search neighbours at x*.
//   3. Solver iterations until mean(max(rho_i/rho0 - 1, 0)) <= solver.max_density_error (between
//      solver.min_iterations and solver.max_iterations):
//          C_i = max(rho_i / rho0 - 1, 0)                                             (eq. 1)
//          lambda_i = -C_i / (sum_k |grad_k C_i|^2 + eps)                              (eq. 9, 11)
//          dx_i = 1/rho0 [ sum_j m (lambda_i + lambda_j + s_corr,ij) grad W_ij
//                          + sum_b rho0 V_b (2 lambda_i + s_corr,ib) grad W_ib ]       (eq. 12, 14)
//          s_corr = -k (W(r) / W(dq))^n                                               (eq. 13)
//          x*_i += dx_i
//   4. v_i = (x*_i - x_i) / dt, then vorticity confinement (eq. 15, 16)
//          omega_i = sum_j V_j (v_i - v_j) x grad W_ij,  eta_i = grad |omega|_i,  N = eta / |eta|,
//          v_i += dt eps_v (N x omega_i)
//      and XSPH viscosity (eq. 17), v_i += c sum_j V_j (v_j - v_i) W_ij, with c = fluid.viscosity.xsph
//      (the paper uses 0.01; 0 turns it off). x_i = x*_i.
//
// Choices where the paper leaves the scale open or where Rivulet's conventions differ:
// - Kernel: the scene's kernel for W and grad W (the paper uses poly6 and spiky); the paper's h is the
//   support radius, Rivulet's H, so dq = 0.2 H (in Rivulet's smoothing length h = H/2, dq = 0.4 h).
// - Units: lambda has the unit of C / |grad C|^2, m^2, so the paper's dimensionless s_corr and eps only
//   make sense in its own length unit. Here both are expressed through S0 = sum_j |m grad W_ij / rho0|^2
//   of a particle in the rest lattice: eps = 0.01 S0 (1% relaxation in the bulk, and a finite lambda for
//   isolated particles), s_corr = -k (W/W(dq))^n / S0, i.e. the lambda a compression of k (W/W(dq))^n would
//   get. With k = 0.1 and n = 4 this is 0.1% at the lattice spacing (negligible) and 10% at r = dq, where
//   it keeps particle pairs from clumping.
// - The constraint is clamped at C >= 0 (compression only), like the density error Rivulet reports: the
//   paper's two-sided C makes free-surface particles, whose neighbourhood is truncated (C ~ -0.4), pull
//   their neighbours in; with the clamp the artificial pressure only has to prevent clumping.
// - Boundaries are Akinci et al. (2012) particles: rho0 V_b W_ib in the density, rho0 V_b grad W_ib in
//   grad_i C_i, and the mirrored lambda (lambda_b = lambda_i, hence 2 lambda_i) in the correction, the
//   position-level form of the pressure mirroring of the other solvers. The consistent diagonal is
//   |grad_k C_i|^2 -> (g_f + 2 g_b) . (g_f + g_b) / rho0^2 for k = i. The hydrostatic part of the wall
//   pressure, p_b - p_i = rho0 g . (x_b - x_i) where positive, enters as an acceleration in step 1.
// - Vorticity confinement strength eps_v = 0.1 sqrt(|g| H) (m/s): the paper leaves it to the user; this
//   scales it with the only velocity the discretisation and gravity define. No gravity: off.
// - Displayed pressure: dx = -dt^2 grad p / rho gives p_i = -rho_i^2 / (rho0 dt^2) sum_iterations lambda_i.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "solvers/pressure_solver.h"

namespace rivulet {

namespace {

constexpr float kCorrK = 0.1f;          // s_corr coefficient k (paper: 0.1)
constexpr int kCorrN = 4;               // s_corr exponent n (paper: 4)
constexpr float kCorrDq = 0.2f;         // dq / support radius (paper: 0.1 to 0.3)
constexpr float kRelaxation = 0.01f;    // eps / S0
constexpr float kVorticity = 0.1f;      // eps_v / sqrt(|g| H)

template <int D>
class Pbf final : public PressureSolver<D> {
public:
    StepResult step(World<D>& w, double dt_cap) override {
        const size_t n = w.fluid.size();
        resize(n);
        w.sort_particles();
        w.compute_density();
        double avg = 0.0, max = 0.0;
        density_error(w, avg, max);
        if (max > w.def.solver.blowup_density_error) {
            char msg[160];
            std::snprintf(msg, sizeof msg, "density error %.3g exceeds solver.blowup_density_error = %.3g", max,
                          w.def.solver.blowup_density_error);
            return step_failure(w, msg);
        }
        w.compute_non_pressure_accelerations();
        add_wall_hydrostatic(w);
        const std::string bad = w.check_accelerations();
        if (!bad.empty()) return step_failure(w, bad);
        const double dt = std::min(allowed_dt(w, 0.0), dt_cap);
        if (dt < w.def.solver.dt_min) {
            char msg[160];
            std::snprintf(msg, sizeof msg, "time step %.3g s fell below solver.dt_min = %.3g s", dt, w.def.solver.dt_min);
            return step_failure(w, msg);
        }
        const float fdt = static_cast<float>(dt);

        // Prediction, then neighbours at the predicted positions.
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                w.fluid.v[i] += w.fluid.a[i] * fdt;
                w.fluid.x[i] += w.fluid.v[i] * fdt;
            }
        });
        w.sort_particles();
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                x_pred_[i] = w.fluid.x[i];
                v_pred_[i] = w.fluid.v[i];
                lambda_sum_[i] = 0.0f;
            }
        });

        set_constants(w);
        const int min_iterations = std::max(0, w.def.solver.min_iterations);
        const int max_iterations = std::max(min_iterations, w.def.solver.max_iterations);
        const double tolerance = w.def.solver.max_density_error;
        int it = 0;
        double error = evaluate(w);
        while (it < max_iterations && (it < min_iterations || error > tolerance)) {
            correct(w, fdt);
            error = evaluate(w);
            ++it;
        }
        vorticity_and_xsph(w, fdt);

        const float p_scale = -1.0f / (w.c.rest_density * fdt * fdt);
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) w.fluid.p[i] = p_scale * w.fluid.rho[i] * w.fluid.rho[i] * lambda_sum_[i];
        });
        this->report_ = SolverReport{it, 0, error};

        const std::string escaped = w.check_positions();
        if (!escaped.empty()) {
            // Back to the state at the start of the step (in the new particle order).
            parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
                for (size_t i = b; i < e; ++i) {
                    w.fluid.x[i] = x_pred_[i] - v_pred_[i] * fdt;
                    w.fluid.v[i] = v_pred_[i] - w.fluid.a[i] * fdt;
                }
            });
            return step_failure(w, escaped);
        }
        w.time += dt;
        w.dt = dt;
        ++w.steps;
        StepResult r;
        r.dt = dt;
        return r;
    }

private:
    void resize(size_t n) {
        lambda_.resize(n);
        lambda_sum_.resize(n);
        dx_.resize(n);
        x_pred_.resize(n);
        v_pred_.resize(n);
        omega_.resize(n);
        partial_.resize(chunk_count(n, kGrain));
    }

    // S0, eps, W(dq) and the vorticity strength for the current constants.
    void set_constants(const World<D>& w) {
        const Kernel<D>& W = w.c.kernel;
        const float m = w.c.mass, rho0 = w.c.rest_density;
        const int reach = static_cast<int>(std::ceil(w.c.H / w.c.spacing));
        float s0 = 0.0f;
        for (int k = (D == 3 ? -reach : 0); k <= (D == 3 ? reach : 0); ++k)
            for (int jj = -reach; jj <= reach; ++jj)
                for (int ii = -reach; ii <= reach; ++ii) {
                    const int idx[3] = {ii, jj, k};
                    Vec<D> xij;
                    for (int a = 0; a < D; ++a) xij[a] = static_cast<float>(idx[a]) * w.c.spacing;
                    const float r = length(xij);
                    if (r > 0.0f && r < w.c.H) s0 += length_squared(W.gradient(xij, r) * (m / rho0));
                }
        s0_ = s0;
        eps_ = kRelaxation * s0;
        inv_w_dq_ = 1.0f / W.value(kCorrDq * w.c.H);
        const float g = length(w.c.gravity);
        vorticity_ = kVorticity * std::sqrt(g * w.c.H);
    }

    float s_corr(float wij) const {
        float q = wij * inv_w_dq_;
        float qn = 1.0f;
        for (int k = 0; k < kCorrN; ++k) qn *= q;
        return -kCorrK * qn / s0_;
    }

    // a_i += -(rho0 / rho_i^2) sum_b V_b max(rho0 g . (x_b - x_i), 0) grad W_ib: the wall's hydrostatic
    // pressure in excess of the mirrored one.
    void add_wall_hydrostatic(World<D>& w) {
        const Kernel<D>& W = w.c.kernel;
        const float rho0 = w.c.rest_density;
        if (length_squared(w.c.gravity) == 0.0f) return;
        parallel_for(*w.jobs, w.fluid.size(), kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const Vec<D> xi = w.fluid.x[i];
                Vec<D> acc{};
                w.for_each_boundary_neighbor(xi, [&](uint32_t k, const Vec<D>& xik, float r2) {
                    if (r2 <= 0.0f) return;
                    const float dp = std::max(rho0 * dot(w.c.gravity, w.boundary.x[k] - xi), 0.0f);
                    if (dp > 0.0f) acc += W.gradient(xik, std::sqrt(r2)) * (w.boundary.volume[k] * dp);
                });
                const float rhoi = w.fluid.rho[i];
                w.fluid.a[i] -= acc * (rho0 / (rhoi * rhoi));
            }
        });
    }

    // rho_i and lambda_i at the current positions; returns the mean clamped compression.
    double evaluate(World<D>& w) {
        const Kernel<D>& W = w.c.kernel;
        const float m = w.c.mass, rho0 = w.c.rest_density, inv_rho0 = 1.0f / rho0;
        parallel_for(*w.jobs, w.fluid.size(), kGrain, [&](size_t b, size_t e) {
            double sum = 0.0;
            for (size_t i = b; i < e; ++i) {
                const Vec<D> xi = w.fluid.x[i];
                float fluid_sum = 0.0f, boundary_sum = 0.0f, sq = 0.0f;
                Vec<D> gf{}, gb{};
                w.for_each_fluid_neighbor(xi, [&](uint32_t, const Vec<D>& xij, float r2) {
                    const float r = std::sqrt(r2);
                    fluid_sum += W.value(r);
                    const Vec<D> g = W.gradient(xij, r) * (m * inv_rho0);
                    gf += g;
                    sq += length_squared(g);
                });
                w.for_each_boundary_neighbor(xi, [&](uint32_t k, const Vec<D>& xik, float r2) {
                    const float r = std::sqrt(r2);
                    boundary_sum += w.boundary.volume[k] * W.value(r);
                    gb += W.gradient(xik, r) * w.boundary.volume[k];
                });
                const float rho = m * fluid_sum + rho0 * boundary_sum;
                w.fluid.rho[i] = rho;
                const float c = std::max(rho * inv_rho0 - 1.0f, 0.0f);
                const float denom = std::max(dot(gf + gb * 2.0f, gf + gb), 0.0f) + sq + eps_;
                lambda_[i] = -c / denom;
                sum += c;
            }
            partial_[b / kGrain] = sum;
        });
        double s = 0.0;
        for (double p : partial_) s += p;
        return w.fluid.size() ? s / static_cast<double>(w.fluid.size()) : 0.0;
    }

    // One Jacobi position correction with the lambdas of the last evaluation.
    void correct(World<D>& w, float dt) {
        const Kernel<D>& W = w.c.kernel;
        const float m = w.c.mass, inv_rho0 = 1.0f / w.c.rest_density;
        parallel_for(*w.jobs, w.fluid.size(), kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const Vec<D> xi = w.fluid.x[i];
                const float li = lambda_[i];
                Vec<D> d{};
                w.for_each_fluid_neighbor(xi, [&](uint32_t j, const Vec<D>& xij, float r2) {
                    if (r2 <= 0.0f) return;
                    const float r = std::sqrt(r2);
                    d += W.gradient(xij, r) * (m * inv_rho0 * (li + lambda_[j] + s_corr(W.value(r))));
                });
                w.for_each_boundary_neighbor(xi, [&](uint32_t k, const Vec<D>& xik, float r2) {
                    if (r2 <= 0.0f) return;
                    const float r = std::sqrt(r2);
                    d += W.gradient(xik, r) * (w.boundary.volume[k] * (2.0f * li + s_corr(W.value(r))));
                });
                dx_[i] = d;
            }
        });
        const float inv_dt = 1.0f / dt;
        parallel_for(*w.jobs, w.fluid.size(), 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                w.fluid.x[i] += dx_[i];
                w.fluid.v[i] += dx_[i] * inv_dt;  // v = (x* - x) / dt, kept up to date
                lambda_sum_[i] += lambda_[i];
            }
        });
    }

    void vorticity_and_xsph(World<D>& w, float dt) {
        const Kernel<D>& W = w.c.kernel;
        const float m = w.c.mass;
        const float c_xsph = static_cast<float>(w.def.fluid.viscosity.xsph);
        const bool vort = vorticity_ > 0.0f;
        if (!vort && c_xsph <= 0.0f) return;
        const size_t n = w.fluid.size();
        if (vort) {
            parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
                for (size_t i = b; i < e; ++i) {
                    const Vec<D> vi = w.fluid.v[i];
                    Vec<3> om{};
                    w.for_each_fluid_neighbor(w.fluid.x[i], [&](uint32_t j, const Vec<D>& xij, float r2) {
                        if (r2 <= 0.0f) return;
                        const Vec<D> g = W.gradient(xij, std::sqrt(r2)) * (m / w.fluid.rho[j]);
                        const Vec<D> dv = vi - w.fluid.v[j];
                        add_cross(om, dv, g);
                    });
                    omega_[i] = om;
                }
            });
        }
        parallel_for(*w.jobs, n, kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const Vec<D> vi = w.fluid.v[i];
                const float wi = length(omega_[i]);
                Vec<D> eta{}, smooth{};
                w.for_each_fluid_neighbor(w.fluid.x[i], [&](uint32_t j, const Vec<D>& xij, float r2) {
                    const float r = std::sqrt(r2);
                    const float vj = m / w.fluid.rho[j];
                    if (vort && r2 > 0.0f) eta += W.gradient(xij, r) * (vj * (length(omega_[j]) - wi));
                    if (c_xsph > 0.0f) smooth += (w.fluid.v[j] - vi) * (vj * W.value(r));
                });
                Vec<D> dv = smooth * c_xsph;
                const float le = length(eta);
                if (vort && le > 0.0f) dv += confinement(eta * (1.0f / le), omega_[i]) * (vorticity_ * dt);
                dx_[i] = dv;  // reused as the velocity change
            }
        });
        parallel_for(*w.jobs, n, 4 * kGrain, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) w.fluid.v[i] += dx_[i];
        });
    }

    // om += a x b (om has 3 components; in 2D only z is used).
    static void add_cross(Vec<3>& om, const Vec<D>& a, const Vec<D>& b) {
        if constexpr (D == 2) {
            om[2] += a[0] * b[1] - a[1] * b[0];
        } else {
            om[0] += a[1] * b[2] - a[2] * b[1];
            om[1] += a[2] * b[0] - a[0] * b[2];
            om[2] += a[0] * b[1] - a[1] * b[0];
        }
    }

    // N x omega.
    static Vec<D> confinement(const Vec<D>& N, const Vec<3>& om) {
        Vec<D> f;
        if constexpr (D == 2) {
            f[0] = N[1] * om[2];
            f[1] = -N[0] * om[2];
        } else {
            f[0] = N[1] * om[2] - N[2] * om[1];
            f[1] = N[2] * om[0] - N[0] * om[2];
            f[2] = N[0] * om[1] - N[1] * om[0];
        }
        return f;
    }

    std::vector<float> lambda_, lambda_sum_;    // lambda of the last evaluation, and its sum over iterations
    std::vector<Vec<D>> dx_;                    // position correction (also the final velocity change)
    std::vector<Vec<D>> x_pred_, v_pred_;       // predicted state, to undo a failed step
    std::vector<Vec<3>> omega_;                 // vorticity (1/s)
    std::vector<double> partial_;               // per-chunk error sums
    float s0_ = 1.0f, eps_ = 0.0f, inv_w_dq_ = 1.0f, vorticity_ = 0.0f;
};

template <int D>
std::unique_ptr<PressureSolver<D>> make(World<D>&) { return std::make_unique<Pbf<D>>(); }

}  // namespace

/// Registry entry for position based fluids.
SolverEntry pbf_solver_entry() {
    return {"pbf", "position based fluids: density constraint, artificial pressure, vorticity confinement (Macklin & Mueller 2013)",
            &make<2>, &make<3>};
}

}  // namespace rivulet
