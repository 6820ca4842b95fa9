"""First-order linear recursions ``q[i] = p q[i-1] + f[i]`` over long signals, in numpy.

The exact discretisation of a linear time-invariant system (a quarter car, a half-car)
splits, in the eigenbasis of its state matrix, into such recursions, one per mode, with
``p = exp(lambda dt)``. `scipy.signal.lfilter` runs one in C, but importing
`scipy.signal` was most of a survey worker's start (it imports `scipy.stats`,
`scipy.interpolate` and more). This module runs the recursion in a few numpy operations
per block of samples.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

__all__ = ["first_order", "MAX_GROWTH", "TAIL"]

#: Largest ``|ln |p|| L`` of a block of ``L`` samples: within a block the forcing is scaled
#: by ``p^-i``, which grows to ``exp(MAX_GROWTH)`` and must stay far from overflow.
MAX_GROWTH = 300.0
#: Below this block length a mode decays too fast for the scaled sum (it would take many
#: short blocks); its response is the convolution with ``p^k``, cut where ``|p|^k`` is
#: below `TAIL`: far below the rounding of its largest term.
MIN_BLOCK = 64
TAIL = 2.0**-64
#: Longest block: its power tables (cached per pole) stay at most 2 MiB each, whatever the
#: length of the signal.
MAX_BLOCK = 2**16


def first_order(poles: np.ndarray, forcing: np.ndarray) -> np.ndarray:
    """``q[i] = p q[i-1] + f[i]`` from rest (``q[-1] = 0``), for each pole ``p``.

    Parameters
    ----------
    poles : numpy.ndarray
        ``p`` of each mode, complex, ``|p| <= 1`` (a stable mode; else ValueError),
        shape ``(m,)``.
    forcing : numpy.ndarray
        ``f``: one signal of ``n`` samples shared by every mode, shape ``(n,)``, or one
        per mode, shape ``(m, n)``. Not modified.

    Returns
    -------
    numpy.ndarray
        ``q``, complex, shape ``(m, n)``.

    Notes
    -----
    The signal is cut into blocks of ``L`` samples. Within a block from ``j0``,
    ``q[j0 + i] = p^i (p q[j0 - 1] + sum[k <= i] p^-k f[j0 + k])``: the scaled sums of
    every block are one cumulative sum along the rows of an (blocks x L) array, with
    ``p^i = exp(i ln p)`` evaluated (a few ulp), not accumulated; only the value at each
    block's end is carried to the next block, in a loop over the blocks. ``L`` keeps
    ``|p|^-L`` below ``exp(MAX_GROWTH)``, and is at most `MAX_BLOCK`. A mode that decays
    within a few samples (``|p|^MIN_BLOCK < exp(-MAX_GROWTH)``) is instead the
    convolution of its forcing with ``p^k``, ``k`` up to where ``|p|^k < TAIL``: the terms
    left out are below the rounding of the sum. The result equals the plain recursion to
    rounding, as does `scipy.signal.lfilter` on the same mode (closer than its direct
    form, whose coefficients move lightly damped poles by their rounding).
    """
    poles = np.asarray(poles, dtype=complex).ravel()
    if not np.all(np.abs(poles) <= 1.0):
        raise ValueError(f"poles: expected |p| <= 1 (stable modes), got {poles.tolist()}")
    forcing = np.asarray(forcing)
    n = forcing.shape[-1]
    if forcing.ndim > 2 or (forcing.ndim == 2 and forcing.shape[0] != poles.size):
        raise ValueError(f"forcing: expected ({poles.size}, n) or (n,), got {forcing.shape}")
    out = np.empty((poles.size, n), dtype=complex)
    for j, pole in enumerate(poles.tolist()):
        out[j] = _mode(pole, forcing[j] if forcing.ndim == 2 else forcing)
    return out


def _mode(pole: complex, forcing: np.ndarray) -> np.ndarray:
    n = forcing.size
    if n == 0 or pole == 0:
        return forcing.astype(complex)
    decay = -math.log(abs(pole))  # per sample, > 0 for a stable mode
    if decay * MIN_BLOCK > MAX_GROWTH:
        return _convolved(pole, forcing)
    length = max(1, min(n, MAX_BLOCK, int(MAX_GROWTH / decay) if decay > 0 else n))
    blocks = -(-n // length)
    power, inverse = _powers(pole, length)
    work = np.zeros(blocks * length, dtype=complex)
    work[:n] = forcing
    work = work.reshape(blocks, length)
    np.multiply(work, inverse, out=work)
    np.cumsum(work, axis=1, out=work)
    if blocks > 1:  # p q[j0 - 1] of each block: q at the previous block's end, times p
        scale, ends = pole * complex(power[-1]), (work[:, -1] * power[-1]).tolist()
        carry, value = [0j] * blocks, 0j
        for b in range(1, blocks):
            value = ends[b - 1] + scale * value  # = q at the end of block b - 1
            carry[b] = pole * value
        work += np.asarray(carry)[:, None]
    np.multiply(work, power, out=work)
    return work.ravel()[:n]


def _convolved(pole: complex, forcing: np.ndarray) -> np.ndarray:
    """``sum[k] p^k f[i - k]`` over the ``k`` with ``|p|^k >= TAIL``: a fast mode."""
    taps = max(1, int(math.ceil(math.log(TAIL) / math.log(abs(pole)))))
    kernel = pole ** np.arange(taps)
    return np.convolve(forcing.astype(complex), kernel)[: forcing.size]


@lru_cache(maxsize=16)
def _powers(pole: complex, length: int) -> tuple[np.ndarray, np.ndarray]:
    """``p^i`` and ``p^-i`` for ``i < length``, read-only; cached, as a survey runs the same
    car at the same step over every file.

    ``p^i = exp(i r)`` with ``r = ln p``; ``i r`` rounded would err by up to
    ``|i r| eps``, that is ``MAX_GROWTH eps`` relative in ``exp``. So ``r`` is split into
    ``r_hi`` (26 bits of each part: ``i r_hi`` is exact for ``i < 2^26``) and
    ``r_lo = r - r_hi``, and ``p^i = exp(i r_hi) exp(i r_lo)``: a few ulp (`length` is at
    most `MAX_BLOCK`).
    """
    rate = complex(np.log(complex(pole)))
    high = complex(_high(rate.real), _high(rate.imag))
    low = rate - high
    steps = np.arange(length, dtype=float)
    tables = tuple(
        np.exp(sign * high * steps) * np.exp(sign * low * steps) for sign in (1.0, -1.0)
    )
    for table in tables:
        table.flags.writeable = False
    return tables


def _high(value: float) -> float:
    """`value` rounded to its 26 leading bits (Dekker's split)."""
    if value == 0.0 or not math.isfinite(value):
        return value
    mantissa, exponent = math.frexp(value)
    return math.ldexp(round(mantissa * 2.0**26), exponent - 26)
