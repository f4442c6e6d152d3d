#!/usr/bin/python3
"""The SPH pressure gradient's normalisation on the square and the hexagonal lattice, per kernel and support ratio.

A particle whose neighbours sit on a lattice at rest density feels, from a linear pressure p = p0 + G y,
the force of G M_yy, M_yy = -sum_j V_j y_ij dW/dy_i (V_j = m / rho0): a settled fluid whose M_yy is below 1
balances gravity with a pressure slope 1 / M_yy above rho0 g. A settled tank at support ratio 2 is close
to the hexagonal packing, the start lattice is square. For each lattice the spacing is the one at which the
summation density equals rest density (mass rho0 dx^2, dx = 1), found by bisection. Prints a markdown table.

    /usr/bin/python3 validation/hydrostatic_tank_2d/gradient_normalisation.py
"""
import numpy as np

KERNELS = ("cubic_spline", "wendland_c2")
RATIOS = (2.0, 2.5, 3.0)


def kernel(name, r, H):
    """W(r) and dW/dr in 2D for support radius H (src/rivulet/kernels/kernel.h)."""
    if name == "cubic_spline":
        h = H / 2
        q = r / h
        sigma = 10 / (7 * np.pi * h * h)
        w = sigma * np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
        dw = sigma / h * np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))
        return w, dw
    s = r / H
    sigma = 7 / (np.pi * H * H)
    t = np.clip(1 - s, 0, None)
    return sigma * t**4 * (1 + 4 * s), -sigma / H * 20 * s * t**3


def lattice(kind, a, n=12):
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    if kind == "square":
        return np.c_[(i * a).ravel(), (j * a).ravel()]
    return np.c_[((i + 0.5 * (j % 2)) * a).ravel(), (j * a * np.sqrt(3) / 2).ravel()]


def rest_spacing(name, ratio, kind):
    """Lattice constant at which sum_j W_ij dx^2 = 1 (bisection: the sum falls as the lattice widens)."""
    lo, hi = 0.8, 1.3
    for _ in range(60):
        a = 0.5 * (lo + hi)
        p = lattice(kind, a)
        if kernel(name, np.hypot(p[:, 0], p[:, 1]), ratio)[0].sum() > 1.0:
            lo = a
        else:
            hi = a
    return 0.5 * (lo + hi)


def normalisation(name, ratio, kind):
    a = rest_spacing(name, ratio, kind)
    p = lattice(kind, a)
    r = np.hypot(p[:, 0], p[:, 1])
    m = r > 0
    return a, float((p[m, 1] ** 2 / r[m] * -kernel(name, r[m], ratio)[1]).sum())


def main():
    print("| kernel | support ratio | square: spacing, M_yy | hexagonal: spacing, M_yy |")
    print("|---|---:|---:|---:|")
    for name in KERNELS:
        for ratio in RATIOS:
            sq, hx = normalisation(name, ratio, "square"), normalisation(name, ratio, "hex")
            print(f"| {name} | {ratio:g} | {sq[0]:.4f}, {sq[1]:.4f} | {hx[0]:.4f}, {hx[1]:.4f} |")


if __name__ == "__main__":
    main()
