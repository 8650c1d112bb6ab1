"""DTW: both backends against a brute-force DP and an exhaustive path enumeration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quadshake_cli.analysis import dtw as D

BACKENDS = ["numpy", "c"]


def brute_force(x, y) -> tuple[float, int]:
    """Full-matrix DP, row by row, same tie rule: diagonal, then (i-1, j), then (i, j-1)."""
    n, m = len(x), len(y)
    cost = [[math.inf] * (m + 1) for _ in range(n + 1)]
    length = [[math.inf] * (m + 1) for _ in range(n + 1)]
    cost[0][0], length[0][0] = 0.0, 0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            best, blen = cost[i - 1][j - 1], length[i - 1][j - 1]
            if cost[i - 1][j] < best:
                best, blen = cost[i - 1][j], length[i - 1][j]
            if cost[i][j - 1] < best:
                best, blen = cost[i][j - 1], length[i][j - 1]
            cost[i][j] = abs(x[i - 1] - y[j - 1]) + best
            length[i][j] = blen + 1
    return cost[n][m], int(length[n][m])


def all_paths(n: int, m: int):
    """Every monotone warping path from (0, 0) to (n-1, m-1) with steps (1,0), (0,1), (1,1)."""

    def walk(i, j):
        if (i, j) == (n - 1, m - 1):
            yield [(i, j)]
            return
        for di, dj in ((1, 1), (1, 0), (0, 1)):
            if i + di < n and j + dj < m:
                for rest in walk(i + di, j + dj):
                    yield [(i, j), *rest]

    yield from walk(0, 0)


@pytest.fixture(params=BACKENDS)
def backend(request) -> str:
    if request.param == "c" and not D.kernel_available():
        pytest.skip("no C compiler on this machine: only the numpy DTW is tested")
    return request.param


def test_identical_signals_have_zero_distance_and_diagonal_path(backend):
    x = np.sin(np.linspace(0, 12, 500))
    cost, length = D.dtw_with_length(x, x, backend=backend)
    assert cost == 0.0
    assert length == 500


def test_agrees_with_brute_force_on_random_short_inputs(backend):
    rng = np.random.default_rng(7)
    for _ in range(40):
        n, m = rng.integers(1, 40, size=2)
        x, y = rng.standard_normal(n), rng.standard_normal(m)
        assert D.dtw_with_length(x, y, backend=backend) == brute_force(x, y)
        assert D.dtw(x, y, backend=backend) == brute_force(x, y)[0]


def test_cost_is_minimum_over_every_path_and_length_is_an_optimal_one(backend):
    rng = np.random.default_rng(3)
    for n, m in ((1, 1), (1, 4), (4, 1), (3, 5), (5, 5), (6, 4)):
        x, y = rng.integers(0, 3, n).astype(float), rng.integers(0, 3, m).astype(float)
        totals = [(sum(abs(x[i] - y[j]) for i, j in p), len(p)) for p in all_paths(n, m)]
        best = min(c for c, _ in totals)
        cost, length = D.dtw_with_length(x, y, backend=backend)
        assert cost == pytest.approx(best, abs=1e-12)
        assert length in {ln for c, ln in totals if abs(c - best) < 1e-12}


def test_strips_longer_than_one_block_agree_with_brute_force(backend):
    # the C kernel works in strips of 512 rows; 1030 × 130 crosses two strip boundaries and
    # leaves a last strip of 6 rows
    rng = np.random.default_rng(11)
    x, y = rng.standard_normal(1030).cumsum(), rng.standard_normal(130).cumsum()
    expected = brute_force(x, y)
    cost, length = D.dtw_with_length(x, y, backend=backend)
    assert cost == pytest.approx(expected[0], rel=1e-12)
    assert length == expected[1]


def test_compiled_and_numpy_paths_agree_bit_for_bit_on_handshake_length_signals():
    if not D.kernel_available():
        pytest.skip("no C compiler on this machine")
    rng = np.random.default_rng(5)
    t = np.arange(3000) / 1000.0
    x = 0.035 * np.sin(2 * np.pi * 1.53 * t)
    y = 0.04 * np.sin(2 * np.pi * 1.6 * t - 0.4) + 0.001 * rng.standard_normal(3000)
    assert D.dtw_with_length(x, y, backend="c") == D.dtw_with_length(x, y, backend="numpy")


def test_tie_rule_on_inputs_full_of_equal_costs(backend):
    # small integers and a constant signal (a passive handshake's intended trajectory) make most
    # predecessors tie: |P| is then decided by the tie rule alone (diagonal, (i-1, j), (i, j-1))
    rng = np.random.default_rng(13)
    cases = [
        (rng.integers(0, 2, 530).astype(float), rng.integers(0, 3, 90).astype(float)),
        (np.zeros(70), rng.integers(0, 3, 600).astype(float)),
        (np.zeros(515), np.zeros(40)),
        (np.ones(3), np.ones(600)),
    ]
    for x, y in cases:
        assert D.dtw_with_length(x, y, backend=backend) == brute_force(x, y)
    assert D.dtw_with_length(np.zeros(515), np.zeros(40), backend=backend) == (0.0, 515)


def _portable_kernel(tmp_path):
    """The kernel built without its AVX2 loops (what a non-x86 machine runs)."""
    if D._compiler() is None:
        pytest.skip("no C compiler on this machine")
    path = D._compile(D._compiler(), tmp_path, variants=(("-DQS_NO_SIMD",),))
    fn, simd = D._bind(path)
    assert not simd
    return fn


def test_portable_loops_agree_bit_for_bit_with_the_default_build(tmp_path):
    if not D.kernel_available():
        pytest.skip("no C compiler on this machine")
    portable = _portable_kernel(tmp_path)
    rng = np.random.default_rng(17)
    for n, m in ((1, 1), (1, 9), (9, 1), (37, 513), (700, 650)):
        for x, y in (
            (rng.standard_normal(n).cumsum(), rng.standard_normal(m).cumsum()),
            (rng.integers(0, 3, n).astype(float), rng.integers(0, 3, m).astype(float)),
        ):
            expected = D.dtw_with_length(x, y, backend="c")
            cost, length = D._call(portable, x, y, True)
            assert (cost, int(length)) == expected
            assert D._call(portable, x, y, False)[0] == expected[0]


def test_anti_phase_costs_more_than_in_phase(backend):
    t = np.arange(1500) / 1000.0
    x = 0.035 * np.sin(2 * np.pi * 2.0 * t)
    assert D.dtw(x, -x, backend=backend) > 5 * D.dtw(x, 0.9 * x, backend=backend)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-5, 5, allow_nan=False), min_size=1, max_size=12),
    st.lists(st.floats(-5, 5, allow_nan=False), min_size=1, max_size=12),
)
def test_property_matches_brute_force_and_is_symmetric(xs, ys):
    x, y = np.array(xs), np.array(ys)
    expected = brute_force(x, y)
    assert D.dtw_with_length(x, y, backend="numpy") == expected
    assert D.dtw(y, x, backend="numpy") == pytest.approx(expected[0], rel=1e-12, abs=1e-12)
    if D.kernel_available():
        assert D.dtw_with_length(x, y, backend="c") == expected


@pytest.mark.parametrize("bad", [np.array([]), np.array([1.0, np.nan]), np.zeros((3, 2))])
def test_rejects_empty_nan_and_2d_inputs(bad):
    with pytest.raises(ValueError):
        D.dtw(bad, np.ones(3), backend="numpy")


def test_rejects_unknown_backend():
    with pytest.raises(ValueError, match="backend"):
        D.dtw(np.ones(3), np.ones(3), backend="fortran")


def test_kernel_is_built_into_the_cache_dir(tmp_path, monkeypatch):
    if D._compiler() is None:
        pytest.skip("no C compiler on this machine")
    built = D._compile(D._compiler(), tmp_path)
    assert built is not None and built.parent == tmp_path and built.suffix == ".so"
    assert D._compile(D._compiler(), tmp_path) == built  # second call reuses the file
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".dtw-")]  # no temp left


def test_missing_compiler_falls_back_to_numpy(monkeypatch, tmp_path):
    monkeypatch.setenv("QUADSHAKE_CACHE_DIR", str(tmp_path / "no-compiler"))
    monkeypatch.setattr(D, "_compiler", lambda: None)
    D._load.cache_clear()
    try:
        assert not D.kernel_available()
        x = np.array([0.0, 1.0, 2.0])
        assert D.dtw(x, x + 1.0) == brute_force(x, x + 1.0)[0]
        with pytest.raises(D.KernelUnavailable):
            D.dtw(x, x, backend="c")
    finally:
        D._load.cache_clear()
