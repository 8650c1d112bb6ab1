"""Exact dynamic time warping (symmetric1, |x − y| local cost), compiled kernel with a numpy fallback.

``D(x, y) = min over warping paths P of Σ_(i,j)∈P |x[i] − y[j]|`` with steps (1,0), (0,1), (1,1) of
weight 1, from (0, 0) to (n−1, m−1), no window, no normalisation (see docs/specs/metrics.md). The unit of D
is the unit of the inputs (metres for foot heights).

Two exact implementations walk the same anti-diagonals with the same floating-point operations, so
they agree bit for bit with each other and with the textbook row scan:

- ``"c"``: ``dtw_kernel.c`` beside this file, compiled on first use with the system C compiler
  (``$CC``, else ``cc``/``gcc``/``clang``) into a user cache directory (``$QUADSHAKE_CACHE_DIR``, else
  ``$XDG_CACHE_HOME/quadshake``, else ``~/.cache/quadshake``) and loaded with ctypes;
- ``"numpy"``: one vectorized numpy step per anti-diagonal, used when no compiler is available.

The path length |P| (cells on the optimal path, for the mean deviation D/|P|) follows the optimal
predecessor of every cell, choosing among equal costs in the order diagonal, (i−1, j), (i, j−1):
the diagonal unless (i−1, j) is strictly cheaper, then (i, j−1) if strictly cheaper than that. Both
backends apply this rule: numpy carries a length per cell, the C kernel records the two comparisons
of every cell (2 bits) and walks the optimal path back, which makes |P| cost ~1.2× D alone.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import platform
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

BACKENDS = ("auto", "c", "numpy")
_SOURCE = Path(__file__).with_name("dtw_kernel.c")
_BASE_FLAGS = ("-O3", "-std=c99", "-shared", "-fPIC")


class KernelUnavailable(RuntimeError):
    """The compiled DTW kernel was asked for explicitly but cannot be built or loaded."""


def _as_series(a: np.ndarray, name: str) -> np.ndarray:
    arr = np.ascontiguousarray(a, dtype=np.float64)
    if arr.ndim != 1 or arr.shape[0] == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


def cache_dir() -> Path:
    """Where the compiled kernel is kept (created on demand)."""
    explicit = os.environ.get("QUADSHAKE_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "quadshake"


def _compiler() -> str | None:
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def _compile(
    compiler: str, directory: Path, variants: tuple[tuple[str, ...], ...] = ((), ("-DQS_NO_SIMD",))
) -> Path | None:
    """Build the kernel into ``directory``: the first of ``variants`` (extra compiler flags) that
    compiles; by default with the AVX2 loops, then with the portable loops only."""
    source = _SOURCE.read_bytes()
    for extra in variants:
        flags = (*_BASE_FLAGS, *extra)
        key = hashlib.sha256(
            source + "\0".join((compiler, platform.machine(), *flags)).encode()
        ).hexdigest()[:16]
        target = directory / f"dtw-{key}.so"
        if target.exists():
            return target
        directory.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(prefix=".dtw-", suffix=".so", dir=directory)
        os.close(fd)
        try:
            done = subprocess.run(
                [compiler, *flags, "-o", tmp_name, str(_SOURCE), "-lm"],
                capture_output=True,
                timeout=120,
                check=False,
            )
            if done.returncode == 0:
                os.replace(tmp_name, target)  # atomic: concurrent builders race harmlessly
                return target
        except (OSError, subprocess.SubprocessError):
            pass
        finally:
            if os.path.exists(tmp_name):
                os.unlink(tmp_name)
    return None


def _bind(path: Path):
    """(the ctypes entry point of the kernel at path, whether it runs its AVX2 loops here)."""
    lib = ctypes.CDLL(str(path))
    fn = lib.qs_dtw
    dbl_p = ctypes.POINTER(ctypes.c_double)
    fn.argtypes = [dbl_p, ctypes.c_long, dbl_p, ctypes.c_long, ctypes.c_int, dbl_p, dbl_p]
    fn.restype = ctypes.c_int
    lib.qs_dtw_simd.restype = ctypes.c_int
    return fn, bool(lib.qs_dtw_simd())


@functools.cache
def _load(directory: str):
    """_bind of the kernel built in directory, or None (memoized per cache directory)."""
    compiler = _compiler()
    if compiler is None:
        return None
    try:
        path = _compile(compiler, Path(directory))
        return None if path is None else _bind(path)
    except (OSError, AttributeError):
        return None


def kernel_available() -> bool:
    """True when the compiled kernel can be used on this machine (builds it if needed)."""
    return _load(str(cache_dir())) is not None


def kernel_simd() -> bool:
    """True when the compiled kernel runs its AVX2 loops on this CPU (False: portable loops, or
    no kernel)."""
    loaded = _load(str(cache_dir()))
    return loaded is not None and loaded[1]


def _call(fn, x: np.ndarray, y: np.ndarray, with_length: bool) -> tuple[float, float]:
    """(D, |P| or NaN) from a bound kernel entry point; x, y contiguous float64."""
    dbl_p = ctypes.POINTER(ctypes.c_double)
    cost, length = ctypes.c_double(), ctypes.c_double()
    status = fn(
        x.ctypes.data_as(dbl_p),
        x.shape[0],
        y.ctypes.data_as(dbl_p),
        y.shape[0],
        int(with_length),
        ctypes.byref(cost),
        ctypes.byref(length),
    )
    if status != 0:
        raise MemoryError(f"DTW kernel failed with status {status}")
    return cost.value, length.value


def _dtw_c(x: np.ndarray, y: np.ndarray, with_length: bool) -> tuple[float, float]:
    loaded = _load(str(cache_dir()))
    if loaded is None:
        raise KernelUnavailable("no working C compiler: the compiled DTW kernel is unavailable")
    return _call(loaded[0], x, y, with_length)


def _dtw_numpy(x: np.ndarray, y: np.ndarray, with_length: bool) -> tuple[float, float]:
    """The same anti-diagonal recurrence as the C kernel, one numpy step per diagonal."""
    n, m = x.shape[0], y.shape[0]
    yr = y[::-1].copy()
    inf = np.inf
    dd = [np.full(n + 2, inf) for _ in range(3)]
    ll = [np.full(n + 2, inf) for _ in range(3)]
    dd[0][0] = 0.0  # diagonal −2 holds the virtual origin (−1, −1)
    ll[0][0] = 0.0
    best = np.empty(n)
    mask = np.empty(n, dtype=bool)
    for d in range(n + m - 1):
        d2, d1, d0 = dd[d % 3], dd[(d + 1) % 3], dd[(d + 2) % 3]
        lo = max(0, d - m + 1)
        hi = min(n - 1, d)
        k = hi - lo + 1
        off = m - 1 - d
        b = best[:k]
        if with_length:
            l2, l1, l0 = ll[d % 3], ll[(d + 1) % 3], ll[(d + 2) % 3]
            mk = mask[:k]
            np.less(d1[lo : hi + 1], d2[lo : hi + 1], out=mk)
            np.minimum(d1[lo : hi + 1], d2[lo : hi + 1], out=b)
            blen = l0[lo + 1 : hi + 2]
            blen[:] = l2[lo : hi + 1]
            np.copyto(blen, l1[lo : hi + 1], where=mk)
            np.less(d1[lo + 1 : hi + 2], b, out=mk)
            np.minimum(d1[lo + 1 : hi + 2], b, out=b)
            np.copyto(blen, l1[lo + 1 : hi + 2], where=mk)
            blen += 1.0
            l0[lo] = inf
            l0[hi + 2] = inf
        else:
            np.minimum(d1[lo : hi + 1], d2[lo : hi + 1], out=b)
            np.minimum(d1[lo + 1 : hi + 2], b, out=b)
        cell = d0[lo + 1 : hi + 2]
        np.subtract(x[lo : hi + 1], yr[lo + off : hi + 1 + off], out=cell)
        np.abs(cell, out=cell)
        np.add(cell, b, out=cell)
        d0[lo] = inf
        d0[hi + 2] = inf
    last = (n + m - 2 + 2) % 3
    return float(dd[last][n]), float(ll[last][n]) if with_length else float("nan")


def _run(x, y, with_length: bool, backend: str) -> tuple[float, float]:
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    xs, ys = _as_series(x, "x"), _as_series(y, "y")
    if backend == "numpy" or (backend == "auto" and not kernel_available()):
        return _dtw_numpy(xs, ys, with_length)
    return _dtw_c(xs, ys, with_length)


def dtw(x: np.ndarray, y: np.ndarray, *, backend: str = "auto") -> float:
    """Exact symmetric1 DTW distance Σ|x[i] − y[j]| along the optimal path, in the inputs' unit.

    backend: "auto" (compiled kernel if a C compiler is available, else numpy), "c" or "numpy".
    """
    return _run(x, y, False, backend)[0]


def dtw_with_length(x: np.ndarray, y: np.ndarray, *, backend: str = "auto") -> tuple[float, int]:
    """(D, |P|): the DTW distance (inputs' unit) and the number of cells of its warping path.

    D/|P| is the mean deviation along the path, in the inputs' unit.
    """
    cost, length = _run(x, y, True, backend)
    return cost, int(length)
