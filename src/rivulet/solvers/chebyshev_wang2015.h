// Chebyshev semi-iterative acceleration of a Jacobi-type iteration: H. Wang (2015), "A Chebyshev
// semi-iterative approach for accelerating projective and position-based dynamics", ACM Transactions on
// Graphics 34(6), 246 (SIGGRAPH Asia 2015).
//
//     ChebyshevWang2015 cheb(def.solver.chebyshev_rho);   // a solver's member
//     cheb.restart();                                    // at the start of each solve
//     for (each iteration) {
//         const float omega = cheb.next();               // 1 while plain
//         x_new = omega * (plain_update(x) - x_prev) + x_prev;   // per unknown; then x_prev = x, x = x_new
//         if (residual > residual_at_start) cheb.restart();  // the estimate was too high here
//     }
//
// Each iterate is pushed further along the change of the last two (Wang 2015):
//     x_{k+1} = omega_{k+1} (xhat_{k+1} - x_{k-1}) + x_{k-1},
//     omega_k = 1 for k < S,  omega_S = 2 / (2 - rho^2),  omega_{k+1} = 4 / (4 - rho^2 omega_k),
// xhat_{k+1} the plain iteration's result from x_k, rho an estimate of the plain iteration's spectral
// radius (lower than the true one: less acceleration; higher: divergence) and S the iterations run plain
// first (Wang's delay). For a linear iteration with a symmetric iteration matrix this is the Chebyshev
// semi-iterative method (Golub & Van Loan, Matrix Computations); the DFSPH and IISPH solves are projected
// (kappa, p >= 0) and DFSPH's is damped where an increment reverses, so they are only nearly linear, and
// the guards of the usage above (start the weights over when the residual grows: DFSPH against the solve's
// first, IISPH against the last sweep's) are ours.
#pragma once

namespace rivulet {

/// The Chebyshev weights omega_k of Wang (2015) for one iterative solve (see the file comment).
class ChebyshevWang2015 {
public:
    /// Weights of a solve that are 1 before the acceleration starts (S). A DFSPH solve's first evaluation
    /// follows its warm start, so with 3 its first two iterations run plain and a solve that converges in
    /// solver.min_iterations (2) is the plain one to the bit (tanks at rest, most steps of small scenes:
    /// the 3D dam break at 7k particles runs as without the acceleration). Measured with
    /// solver.chebyshev_rho = 0.95 on the 3D dam break from t = 0.1 s: 5.0 density iterations per step
    /// with S = 2 and 5.9 with S = 3 at 40k particles (14.7 plain), 4.0 and 5.8 at 160k (15.3).
    static constexpr int kDelay = 3;

    /// rho: the estimated spectral radius of the plain iteration, in [0, 1); 0 turns the acceleration off.
    explicit ChebyshevWang2015(double rho = 0.0) : rho2_(static_cast<float>(rho * rho)) {}
    /// Sets rho (solver.chebyshev_rho), for the next restart().
    void set_rho(double rho) { rho2_ = static_cast<float>(rho * rho); }
    /// Starts a solve: the next kDelay weights are 1.
    void restart() {
        k_ = 0;
        omega_ = 1.0f;
    }
    /// The weight of the next iterate: 1 while plain (and with rho = 0).
    float next() {
        if (rho2_ <= 0.0f || k_ < kDelay) omega_ = 1.0f;
        else if (k_ == kDelay) omega_ = 2.0f / (2.0f - rho2_);
        else omega_ = 4.0f / (4.0f - rho2_ * omega_);
        ++k_;
        return omega_;
    }
    /// The weight next() returned last.
    float omega() const { return omega_; }

private:
    float rho2_ = 0.0f;  // rho^2
    float omega_ = 1.0f;
    int k_ = 0;          // weights handed out since restart()
};

}  // namespace rivulet
