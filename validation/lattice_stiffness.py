#!/usr/bin/env python3
"""Stiffness of a column of the square start lattice sliding along its neighbour column, per kernel and
support ratio (docs/solvers.md, Known gaps). Under a pressure the SPH pair force derives from the potential
W(r), so the stiffness is sum_j [W''(r) (y/r)^2 + (W'(r)/r) (x/r)^2] over the neighbour columns' particles j
at lattice offsets (x, y); it is printed in units of the stiffness holding a particle in its own column
(sum of W'' over that column). Negative: the square lattice is an unstable equilibrium.

    /usr/bin/python3 validation/lattice_stiffness.py
"""
import math


def cubic_spline(q):
    """Monaghan's cubic spline, support 2h, unnormalised."""
    if q < 1.0:
        return 1.0 - 1.5 * q * q + 0.75 * q ** 3
    return 0.25 * (2.0 - q) ** 3 if q < 2.0 else 0.0


def wendland_c2(q):
    """Wendland's C2 kernel in 2D, support 2h, unnormalised."""
    return (1.0 - 0.5 * q) ** 4 * (2.0 * q + 1.0) if q < 2.0 else 0.0


def relative_stiffness(kernel, support_ratio):
    """Column-sliding stiffness over own-column stiffness, lengths in spacings."""
    h = 0.5 * support_ratio
    eps = 1e-5

    def w(r):
        return kernel(r / h)

    def d1(r):
        return (w(r + eps) - w(r - eps)) / (2.0 * eps)

    def d2(r):
        return (w(r + eps) - 2.0 * w(r) + w(r - eps)) / (eps * eps)

    reach = int(math.ceil(support_ratio))
    sliding = 0.0
    for x in range(1, reach + 1):
        for y in range(-reach, reach + 1):
            r = math.hypot(x, y)
            if r < support_ratio:
                sliding += d2(r) * (y / r) ** 2 + d1(r) / r * (x / r) ** 2
    own = sum(d2(float(abs(y))) for y in range(-reach, reach + 1) if 0 < abs(y) < support_ratio)
    return sliding / own


if __name__ == "__main__":
    print("kernel        support ratio  column-sliding stiffness / own-column stiffness")
    for name, kernel in (("cubic_spline", cubic_spline), ("wendland_c2", wendland_c2)):
        for ratio in (2.0, 2.5, 3.0):
            print(f"{name:13s} {ratio:13.1f}  {relative_stiffness(kernel, ratio):+.3f}")
