#include "solvers/jacobi_bound.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rivulet {

namespace {

/// lambda(k) of the lattice whose sites are `x` with kernel gradients `g` (D values per site), over their
/// diagonal `diag` = sum_j |g_j|^2.
template <int D>
double symbol(const std::vector<double>& x, const std::vector<double>& g, double diag, const double* k) {
    double s[D] = {};
    for (size_t j = 0; j < x.size() / D; ++j) {
        double phase = 0.0;
        for (int a = 0; a < D; ++a) phase += k[a] * x[j * D + a];
        const double w = std::sin(phase);
        for (int a = 0; a < D; ++a) s[a] += w * g[j * D + a];
    }
    double s2 = 0.0;
    for (int a = 0; a < D; ++a) s2 += s[a] * s[a];
    return s2 / diag;
}

/// Calls f(k) for the points of a grid of n points per axis and step `step` around `centre`.
template <int D, class F>
void for_each_grid_point(const double* centre, int n, double step, F&& f) {
    int index[D] = {};
    for (;;) {
        double k[D];
        for (int a = 0; a < D; ++a) k[a] = centre[a] + (index[a] - (n - 1) / 2) * step;
        f(k);
        int a = 0;
        while (a < D && ++index[a] == n) index[a++] = 0;
        if (a == D) return;
    }
}

}  // namespace

template <int D>
double rest_lattice_jacobi_bound(KernelType type, double support_ratio) {
    // Sites of the unit lattice within the support, and grad W at each (in double: the bound is a ratio).
    const Kernel<D> W(type, static_cast<float>(support_ratio));
    const int reach = static_cast<int>(std::ceil(support_ratio));
    std::vector<double> x, g;
    double diag = 0.0;
    int index[3] = {-reach, -reach, D == 3 ? -reach : 0};
    for (;;) {
        double r2 = 0.0;
        for (int a = 0; a < D; ++a) r2 += static_cast<double>(index[a]) * index[a];
        const double r = std::sqrt(r2);
        if (r > 0.0 && r < support_ratio) {
            const double f = W.derivative(static_cast<float>(r)) / r;  // grad_i W(x_i - x_j) = -x_j f for x_i = 0
            for (int a = 0; a < D; ++a) {
                x.push_back(index[a]);
                g.push_back(-index[a] * f);
                diag += index[a] * f * index[a] * f;
            }
        }
        int a = 0;
        while (a < D && ++index[a] > reach) index[a++] = -reach;
        if (a == D) break;
    }
    if (!(diag > 0.0)) return 0.0;
    // A scan of the zone [-pi, pi]^D (lambda(-k) = lambda(k)), then a local grid around the best point,
    // its step halved each round: the maximum lies inside the zone, not at a symmetry point.
    constexpr double pi = 3.14159265358979323846;
    const int n = D == 2 ? 33 : 17;
    double step = 2.0 * pi / (n - 1);
    double best = 0.0, best_k[D] = {};
    const double origin[D] = {};
    for_each_grid_point<D>(origin, n, step, [&](const double* k) {
        const double v = symbol<D>(x, g, diag, k);
        if (v > best) {
            best = v;
            std::copy(k, k + D, best_k);
        }
    });
    for (int round = 0; round < 12; ++round) {
        step *= 0.5;
        double centre[D];
        std::copy(best_k, best_k + D, centre);
        for_each_grid_point<D>(centre, 5, step, [&](const double* k) {
            const double v = symbol<D>(x, g, diag, k);
            if (v > best) {
                best = v;
                std::copy(k, k + D, best_k);
            }
        });
    }
    return best;
}

template double rest_lattice_jacobi_bound<2>(KernelType, double);
template double rest_lattice_jacobi_bound<3>(KernelType, double);

}  // namespace rivulet
