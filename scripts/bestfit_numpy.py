#!/usr/bin/env python3
"""numpy's SVD solution of the best-fit problem that `cargo bench --bench calib` times as
`best_fit/1000000`: 1,000,000 nominal/measured pairs, centroids, cross-covariance, SVD of
the 3x3 matrix, reflection removed, translation. Prints the median and best time of the
solve (data generation not timed) and checks the result against the true motion.

    python3 -m venv /tmp/venv-np && /tmp/venv-np/bin/pip install numpy
    /tmp/venv-np/bin/python scripts/bestfit_numpy.py
"""

import statistics
import time

import numpy as np

N = 1_000_000
RUNS = 20


def rz_ry_rx(w, p, r):
    w, p, r = np.radians([w, p, r])
    rx = np.array([[1, 0, 0], [0, np.cos(w), -np.sin(w)], [0, np.sin(w), np.cos(w)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(r), -np.sin(r), 0], [np.sin(r), np.cos(r), 0], [0, 0, 1]])
    return rz @ ry @ rx


def best_fit(nominal, measured):
    """The rigid (R, t) minimising sum |measured - (R nominal + t)|^2 (Kabsch)."""
    mean_n = nominal.mean(axis=0)
    mean_m = measured.mean(axis=0)
    h = (nominal - mean_n).T @ (measured - mean_m)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return r, mean_m - r @ mean_n


def make_pairs(n=N):
    """The bench's pairs: an 800 x 600 x 200 mm box placed in the cell, moved a little,
    touched with +-0.05 mm of noise. Returns nominal, measured, the true R and t."""
    rng = np.random.default_rng(1)
    place_r = rz_ry_rx(1.3, -0.7, 31.0)
    place_t = np.array([812.0, -243.0, 157.0])
    local = rng.uniform([0, 0, -200], [800, 600, 0], size=(n, 3))
    nominal = local @ place_r.T + place_t
    true_r = rz_ry_rx(0.3, -0.2, 0.5)
    true_t = np.array([1.2, -0.8, 0.3])
    measured = nominal @ true_r.T + true_t + rng.uniform(-0.05, 0.05, size=(n, 3))
    return nominal, measured, true_r, true_t


def main():
    nominal, measured, true_r, true_t = make_pairs()

    times = []
    for _ in range(RUNS):
        start = time.perf_counter()
        r, t = best_fit(nominal, measured)
        times.append(time.perf_counter() - start)
    err_r = np.abs(r - true_r).max()
    err_t = np.abs(t - true_t).max()
    print(f"numpy {np.__version__}: best-fit on {N} pairs: median {statistics.median(times) * 1e3:.2f} ms, "
          f"best {min(times) * 1e3:.2f} ms ({RUNS} runs); |R - R_true| {err_r:.1e}, |t - t_true| {err_t:.1e} mm")


if __name__ == "__main__":
    main()
