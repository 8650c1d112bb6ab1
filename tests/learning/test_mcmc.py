import numpy as np
import pytest

from quadshake_cli.learning.mcmc import (
    reflect_unit_interval,
    resample_move,
    single_chain,
    sphere_step,
    systematic_resample,
    unit_rows,
)


def test_systematic_resample_keeps_proportions():
    rng = np.random.default_rng(0)
    weights = np.array([0.5, 0.25, 0.25, 0.0])
    for _ in range(20):
        counts = np.bincount(systematic_resample(weights, rng), minlength=4)
        assert counts.tolist() == [2, 1, 1, 0]
    w = rng.random(10)
    w /= w.sum()
    counts = np.bincount(systematic_resample(w, rng), minlength=10)
    assert np.all(np.abs(counts - 10 * w) < 1.0 + 1e-9)


def test_reflection_and_sphere_step():
    assert reflect_unit_interval(np.array([-0.2, 0.3, 1.25, 2.1])) == pytest.approx(
        [0.2, 0.3, 0.75, 0.1]
    )
    rng = np.random.default_rng(1)
    x = unit_rows(rng.standard_normal((50, 3)))
    y = sphere_step(x, 0.05 * rng.standard_normal((50, 3)))
    assert np.linalg.norm(y, axis=1) == pytest.approx(np.ones(50))
    assert np.all(np.sum(x * y, axis=1) > 0.98)


def test_single_chain_samples_a_gaussian():
    rng = np.random.default_rng(2)
    samples, rate = single_chain(
        lambda t: -0.5 * (t[:, 0] - 1.0) ** 2,
        lambda x, e: x + e,
        np.array([5.0]),
        rng,
        samples=3000,
        burnin=200,
        thin=5,
        proposal_std=1.5,
    )
    assert samples.shape == (3000, 1)
    assert samples.mean() == pytest.approx(1.0, abs=0.12)
    assert samples.var() == pytest.approx(1.0, abs=0.15)
    assert 0.2 < rate < 0.8


def test_resample_move_reaches_the_gaussian_posterior():
    # prior N(0, 3²) as particles, likelihood N(1 | x, 1): posterior N(0.9, 0.9)
    rng = np.random.default_rng(3)
    particles = 3.0 * rng.standard_normal((4000, 1))

    def log_density(t):
        return -0.5 * t[:, 0] ** 2 / 9.0 - 0.5 * (t[:, 0] - 1.0) ** 2

    previous = -0.5 * particles[:, 0] ** 2 / 9.0
    out, lp, rate = resample_move(
        particles, log_density, previous, lambda x, e: x + e, rng, moves=10, proposal_std=0.8
    )
    assert out.mean() == pytest.approx(0.9, abs=0.06)
    assert out.var() == pytest.approx(0.9, abs=0.1)
    assert lp == pytest.approx(log_density(out))
    assert 0.3 < rate < 0.9
