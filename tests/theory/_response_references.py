"""Independent references shared by the linear-response tests (tests/theory/test_*_response.py):
the periodic minimum image, a finite-difference Hessian, the Fourier blocks of a real-space
Hessian, the centred <u^2> of replicas and their mean and standard error."""

import numpy as np


def min_image(d, box):
    L = np.asarray(box)
    return d - L * np.round(d / L)


def fd_hessian(energy, x0, h=1e-4):
    """Central second differences of a scalar energy, (n, n) for x0 of size n."""
    x0 = x0.ravel().copy()
    n = x0.size
    H = np.zeros((n, n))
    for i in range(n):
        for j in range(i, n):
            val = 0.0
            for si, sj, w in ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)):
                x = x0.copy()
                x[i] += si * h
                x[j] += sj * h
                val += w * energy(x)
            H[i, j] = H[j, i] = val / (4 * h * h)
    return H


def fourier_block(H, pos_s, idx_s, pos_t, idx_t, q, N):
    """(1/N) sum_{mu in s, nu in t} e^{-i q.r_mu} H[mu, nu] e^{i q.r_nu}, 2x2 blocks."""
    out = np.zeros((2, 2), dtype=complex)
    ps = np.exp(-1j * pos_s @ q)
    pt = np.exp(1j * pos_t @ q)
    for a in range(2):
        for b in range(2):
            block = H[np.ix_(2 * idx_s + a, 2 * idx_t + b)]
            out[a, b] = ps @ block @ pt / N
    return out


def centred_u2(u):
    """``(R,)`` mean square displacement from the centre of mass, ``<|u_i - <u>|^2>_i``, of
    each replica of ``u`` ``(R, N, 2)``."""
    u = u - u.mean(axis=1, keepdims=True)
    return np.mean(np.sum(u**2, axis=-1), axis=1)


def mean_and_error(values):
    """Mean and standard error of independent replicas."""
    values = np.asarray(values)
    return values.mean(), values.std(ddof=1) / np.sqrt(len(values))
