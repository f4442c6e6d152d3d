#!/usr/bin/python3
"""Largest eigenvalue of the projection solvers' pressure system over its diagonal on the square rest
lattice, per kernel, dimension and support ratio (docs/solvers.md, Relaxation and support): for the wave
vector k, lambda(k) = |sum_j sin(k . x_j) grad W_j|^2 / sum_j |grad W_j|^2 over the lattice sites x_j within
the support, maximised over the Brillouin zone by a scan and a local refinement. An implementation apart
from the solvers' (src/rivulet/solvers/jacobi_bound.cpp); relaxed Jacobi converges only while
omega lambda_max < 2. Prints a markdown table.

    /usr/bin/python3 validation/jacobi_bound.py
"""
import itertools

import numpy as np

RATIOS = (2.0, 2.5, 2.75, 3.0, 3.5)


def cubic_spline_derivative(r, H):
    """dW/dr of Monaghan's cubic spline with support H, up to its normalisation (which cancels)."""
    q = 2.0 * r / H
    return np.where(q < 1.0, -3.0 * q + 2.25 * q * q, np.where(q < 2.0, -0.75 * (2.0 - q) ** 2, 0.0))


def wendland_c2_derivative(r, H):
    """dW/dr of Wendland's C2 function with support H, up to its normalisation."""
    s = r / H
    return np.where(s < 1.0, -20.0 * s * (1.0 - s) ** 3, 0.0)


def bound(derivative, dim, ratio):
    reach = int(np.ceil(ratio))
    sites = np.array([x for x in itertools.product(range(-reach, reach + 1), repeat=dim)
                      if 0.0 < np.linalg.norm(x) < ratio], dtype=float)
    r = np.linalg.norm(sites, axis=1)
    grad = -sites * (derivative(r, ratio) / r)[:, None]  # grad_i W(x_i - x_j) for x_i = 0
    diag = (grad * grad).sum()

    def symbol(ks):
        s = np.sin(ks @ sites.T) @ grad
        return (s * s).sum(axis=1) / diag

    n = 33 if dim == 2 else 17
    axis = np.linspace(-np.pi, np.pi, n)
    ks = np.array(list(itertools.product(axis, repeat=dim)))
    values = symbol(ks)
    best_k, best = ks[values.argmax()], values.max()
    step = 2.0 * np.pi / (n - 1)
    for _ in range(12):
        step *= 0.5
        local = best_k + step * np.array(list(itertools.product(range(-2, 3), repeat=dim)))
        values = symbol(local)
        if values.max() > best:
            best_k, best = local[values.argmax()], values.max()
    return best


def main():
    kernels = (("cubic_spline", cubic_spline_derivative), ("wendland_c2", wendland_c2_derivative))
    head = " / ".join(f"{r:g}" for r in RATIOS)
    print(f"| kernel | 2D at support ratio {head} | 3D at {head} |")
    print("|---|---|---|")
    for name, derivative in kernels:
        cells = [" / ".join(f"{bound(derivative, dim, r):.3g}" for r in RATIOS) for dim in (2, 3)]
        print(f"| {name} | {cells[0]} | {cells[1]} |")


if __name__ == "__main__":
    main()
