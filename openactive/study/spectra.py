"""A tissue's displacement spectrum mode by mode (science §4), measured and predicted.

Measured (:func:`block_spectra`): per block of a run's window, S(q) of the cell centroids and
the longitudinal and transverse parts of ``<|u_q|^2>/N`` in shells of |q| (S alone, of any
model: :func:`block_structure_factor`), and the time series
of the longitudinal amplitudes of the smallest shells' modes, whose correlation time per shell
is :func:`shell_correlation_time`. Predicted (:func:`tissue_modes`): the same spectra from the
fit-free linear response of the tiling, stationary and averaged over the frames of a run
started on the perfect tiling (:func:`openactive.theory.linear_response.transient_weights`),
with the relaxation and correlation times of the modes. Shells: :func:`shell`, width
:data:`DQ`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: Shell width of the radial averages [1/length] (science §4).
DQ = 0.01


def shell(q: np.ndarray, values: np.ndarray, q_max: float, dq: float = DQ,
          counts: bool = False) -> tuple[np.ndarray, ...]:
    """Radial average (:func:`openactive.analysis.radial_average`) of the finite ``values``
    over ``0 < |q| <= q_max``.

    Args:
        q: ``(..., 2)`` wavevectors [1/length]; values: one per wavevector.
        q_max: largest |q| [1/length]; dq: shell width [1/length].
        counts: also return the number of wavevectors per shell (float64).

    Returns:
        ``(q_centres, mean)`` or, with ``counts``, ``(q_centres, mean, n)``.
    """
    from openactive.analysis import radial_average

    q = np.asarray(q).reshape(-1, 2)
    values = np.asarray(values).reshape(-1)
    qn = np.linalg.norm(q, axis=-1)
    keep = (qn > 0) & (qn <= q_max) & np.isfinite(values)
    out = radial_average(q[keep], values[keep], dq, counts=counts)
    return (*out[:2], out[2].astype(np.float64)) if counts else out


def _shell_of(q: np.ndarray, dq: float) -> np.ndarray:
    return np.floor(np.linalg.norm(q, axis=-1) / dq + 0.5).astype(np.int64)


def first_shells(q: np.ndarray, count: int, dq: float = DQ) -> np.ndarray:
    """Boolean mask over a mode grid ``(..., 2)``: the modes of the ``count`` smallest
    nonzero shells."""
    k = _shell_of(q, dq)
    return np.isin(k, np.unique(k[k > 0])[:count]) & (k > 0)


def shell_index(q: np.ndarray, mask: np.ndarray, dq: float = DQ) -> np.ndarray:
    """Shell index (0 = the smallest shell) of each mode in ``mask``."""
    k = _shell_of(q[mask], dq)
    return np.searchsorted(np.unique(k), k)


def shell_correlation_time(series: np.ndarray, shell_of: np.ndarray, dt: float) -> np.ndarray:
    """Integrated autocorrelation time [time] of (complex) mode amplitudes, per shell.

    ``tau_int = dt (1/2 + sum_{l=1}^{M} C(l))``: C the normalised autocorrelation, its
    unbiased estimate (sums over ``n - l`` pairs) averaged over the shell's modes before
    normalising, M Sokal's window over lags below n/2
    (:func:`openactive.analysis.tau_from_autocorrelation`). A block error is honest when its
    blocks are several tau_int long.

    Args:
        series: ``(T, M)`` amplitudes of M modes at T frames, ``dt`` [time] apart.
        shell_of: ``(M,)`` shell index of each mode (:func:`shell_index`).
    """
    from openactive.analysis import tau_from_autocorrelation

    x = series - series.mean(axis=0)
    n = x.shape[0]
    f = np.fft.fft(x, n=2 * n, axis=0)
    acf = np.fft.ifft(f * np.conj(f), axis=0)[:n].real / (n - np.arange(n))[:, None]
    out = []
    for s in range(int(shell_of.max()) + 1):
        c = acf[:, shell_of == s].mean(axis=1)
        out.append(dt * tau_from_autocorrelation(c[: n // 2] / c[0]))
    return np.array(out)


def _on_grid(shape: tuple[int, ...], mask: np.ndarray, values: np.ndarray) -> np.ndarray:
    grid = np.full(shape, np.nan)
    grid[mask] = values
    return grid


def tissue_modes(lr: Any, q_max: float, times: np.ndarray) -> dict[str, Any]:
    """The linear response of a tiling's modes with ``0 < |q| <= q_max + 0.01``: stationary and
    averaged over the frames at ``times`` [time] of a run started on the perfect tiling.

    Args:
        lr: a :class:`~openactive.theory.VertexLinearResponse` (a family's
            ``linear_response`` of the run's scene).
        q_max: largest |q| of the shells [1/length].
        times: the frame times of the window [time], counted from the start.

    Returns:
        Per mode on the ``(n_y, n_x)`` grid (NaN outside the range): ``S``, and ``L``, ``T``
        the longitudinal and transverse centroid ``<|u|^2>/N`` [length^2], stationary;
        ``S_run``, ``L_run``, ``T_run`` averaged over ``times``; ``t_L``, ``t_T`` the
        relaxation times 1/Gamma [time] of the mode that moves the centroid most along q
        and across it; ``tau_num / tau_den`` the integrated correlation time [time] of the
        longitudinal amplitude. Also ``q`` (n_y, n_x, 2), ``small`` (the mask), ``nu`` (the
        noise rate [1/time]) and ``lr``.
    """
    from openactive.theory.linear_response import modal_noise, transient_weights

    q = lr.q
    qn = np.linalg.norm(q, axis=-1)
    small = (qn > 0) & (qn <= q_max + 0.01)
    qs = q[small]
    D, C, G = lr.dynamical_matrix(qs), lr.noise_covariance(qs), lr.centroid_map(qs)
    nu = lr.noise_rate
    rate, V, Ct = modal_noise(D, C, nu, lr.zeta)
    Vh = np.conj(np.swapaxes(V, -1, -2))
    Gh = np.conj(np.swapaxes(G, -1, -2))
    gk, gl = rate[..., :, None], rate[..., None, :]
    W_inf = (1.0 / (gk + gl)) * (1.0 / (gk + nu) + 1.0 / (gl + nu))
    W_run = np.mean([transient_weights(gk, gl, nu, t) for t in times], axis=0)
    qhat = qs / np.linalg.norm(qs, axis=-1, keepdims=True)
    perp = np.stack([-qhat[:, 1], qhat[:, 0]], axis=-1)
    out: dict[str, Any] = {"q": q, "small": small, "lr": lr, "nu": nu}
    for tag, W in (("", W_inf), ("_run", W_run)):
        cov = G @ (V @ (Ct * W) @ Vh) @ Gh  # (M, 2, 2) centroid <u u^+>/N
        L = np.real(np.einsum("mi,mij,mj->m", qhat, cov, qhat))
        T = np.real(np.einsum("mi,mij,mj->m", perp, cov, perp))
        for name, val in (("L", L), ("T", T), ("S", L * qn[small] ** 2)):
            out[name + tag] = _on_grid(qn.shape, small, val)
    # integrated autocorrelation time of the centroid's longitudinal amplitude y = a . U:
    # tau_int = S_yy(0) / (2 var y), S_yy(0) = a D^-1 (2 C / nu) D^-1 a^+ (the zero-frequency
    # spectrum; every vertex mode that moves the centroid along q enters, slow ones too)
    aL = np.einsum("mi,mij->mj", qhat, G)
    Dinv = np.linalg.inv(D)
    zero = np.real(np.einsum("mi,mij,mj->m", aL, Dinv @ C @ Dinv, np.conj(aL))) / nu
    var = np.real(np.einsum("mi,mij,mj->m", aL, V @ (Ct * W_inf) @ Vh, np.conj(aL)))
    out["tau_num"], out["tau_den"] = (_on_grid(qn.shape, small, v) for v in (zero, var))
    # acoustic relaxation times: of the four vertex modes (two acoustic, two optical, one of
    # them soft), the one that moves the centroid most along q (L) or across it (T)
    for name, vec in (("t_L", qhat), ("t_T", perp)):
        w = np.abs(np.einsum("mi,mij->mj", vec, G @ V)) ** 2  # (M, 4) weight of each mode
        k = np.argmax(w, axis=-1)
        out[name] = _on_grid(qn.shape, small, 1.0 / rate[np.arange(rate.shape[0]), k])
    return out


def _late_frames(traj: Any, burn_in: float, n_blocks: int) -> np.ndarray:
    late = np.flatnonzero(traj.times >= burn_in)
    if late.size < n_blocks:
        raise ValueError(f"only {late.size} frames after the burn-in {burn_in:g}, fewer than "
                         f"the {n_blocks} blocks; run longer")
    return late


def _shell_structure(traj: Any, frames: np.ndarray, q_max: float, dq: float
                     ) -> tuple[np.ndarray, np.ndarray]:
    from openactive.analysis import structure_factor

    q, S = structure_factor(traj.positions[frames], traj.box, q_max=q_max + dq)
    return shell(q, S, q_max, dq)


def block_structure_factor(traj: Any, burn_in: float, n_blocks: int, q_max: float,
                           dq: float = DQ) -> tuple[np.ndarray, np.ndarray]:
    """S(q) of a run's frames after ``burn_in`` [time] in ``n_blocks`` consecutive blocks
    (``numpy.array_split`` of the frames), in shells up to ``q_max`` [1/length].

    Returns:
        ``(q_shells, S)``, S of shape ``(n_blocks, shells)``.

    Raises:
        ValueError: fewer frames after the burn-in than blocks.
    """
    late = _late_frames(traj, burn_in, n_blocks)
    out = [_shell_structure(traj, chunk, q_max, dq) for chunk in np.array_split(late, n_blocks)]
    return out[0][0], np.array([S for _, S in out])


def block_spectra(traj: Any, burn_in: float, n_blocks: int, q_max: float, q_modes: np.ndarray,
                  n_shells: int, dq: float = DQ) -> dict[str, Any]:
    """Per block of a run's frames after ``burn_in``: S(q) of the cell centroids and the
    longitudinal and transverse ``<|u_q|^2>/N`` [length^2], in shells up to ``q_max``.

    Args:
        traj: the run's :class:`openactive.Trajectory`.
        burn_in: frames at t >= burn_in [time] are measured, in ``n_blocks`` consecutive
            blocks (``numpy.array_split`` of the frames).
        q_max: largest |q| of the shells [1/length].
        q_modes: ``(n_y, n_x, 2)`` the lattice's mode grid (the linear response's ``q``).
        n_shells: the smallest shells whose modes' longitudinal amplitudes are kept as series.
        dq: shell width [1/length].

    Returns:
        ``q_S``, ``q_u`` the shells of S and of the spectra; ``S``, ``L``, ``T`` ``(blocks,
        shells)``; ``block_times`` (first and last frame time of each block), ``times`` and
        ``n_frames`` of the frames; ``uL_series`` ``(frames, modes)`` and ``series_shell``
        (:func:`shell_index`).

    Raises:
        ValueError: fewer frames after the burn-in than blocks.
    """
    from openactive.analysis.spectrum import displacements, lattice_modes

    late = _late_frames(traj, burn_in, n_blocks)
    n = traj.n_x * traj.n_y
    qn = np.linalg.norm(q_modes, axis=-1)
    qhat = q_modes / np.where(qn > 0, qn, 1.0)[..., None]
    perp = np.stack([-qhat[..., 1], qhat[..., 0]], axis=-1)
    first = first_shells(q_modes, n_shells, dq)  # the fit shells' modes, for their series
    blocks: dict[str, list] = {"S": [], "L": [], "T": [], "t": []}
    series = []
    for chunk in np.array_split(late, n_blocks):
        qs, Ss = _shell_structure(traj, chunk, q_max, dq)
        uq = lattice_modes(displacements(traj.positions[chunk], traj.reference), traj.n_x,
                           traj.n_y)  # (T, n_y, n_x, 2), the grid of q_modes
        L = np.mean(np.abs(np.einsum("...i,t...i->t...", qhat, uq)) ** 2, axis=0) / n
        T = np.mean(np.abs(np.einsum("...i,t...i->t...", perp, uq)) ** 2, axis=0) / n
        series.append(np.einsum("mi,tmi->tm", qhat[first], uq[:, first]))
        qu, Ls = shell(q_modes, L, q_max, dq)
        blocks["S"].append(Ss)
        blocks["L"].append(Ls)
        blocks["T"].append(shell(q_modes, T, q_max, dq)[1])
        blocks["t"].append([float(traj.times[chunk[0]]), float(traj.times[chunk[-1]])])
    return {"q_S": qs, "q_u": qu, "times": traj.times[late], "S": np.array(blocks["S"]),
            "L": np.array(blocks["L"]), "T": np.array(blocks["T"]),
            "block_times": blocks["t"], "n_frames": int(late.size),
            "uL_series": np.concatenate(series),
            "series_shell": shell_index(q_modes, first, dq)}
