"""The crate's χ² harness on Python functions: it accepts the crate's warps
and a student's correct cosine warp, and rejects broken ones."""

import numpy as np
import pytest

from mcrender import gof, warp
from test_warp import PARAMS

N = 200_000
#: The file's level, split by Šidák over the warps tested.
ALPHA = 1 - (1 - 0.01) ** (1 / len(warp.names()))


def my_cosine(u):
    """Malley's method: a uniform point of the disk lifted to the hemisphere."""
    r, phi = np.sqrt(u[:, 0]), 2 * np.pi * u[:, 1]
    return np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(np.maximum(0, 1 - u[:, 0]))], axis=1)


def cosine_pdf(w):
    return np.maximum(w[:, 2], 0) / np.pi


@pytest.mark.parametrize("name", warp.names())
def test_the_crates_warps_pass(name):
    params = PARAMS.get(name, {})
    result = gof.chi2(
        lambda u: warp.sample(name, u, **params),
        lambda p: warp.pdf(name, p, **params),
        domain=warp.domain(name),
        n=N,
        seed=3,
        alpha=ALPHA,
    )
    assert result.passed, result
    assert abs(result.integral - 1) < 1e-3
    assert result.observed.sum() + result.observed_rest == N


def test_a_students_cosine_warp_passes():
    result = gof.chi2(my_cosine, cosine_pdf, domain="hemisphere", n=N)
    assert result.passed and result.verdict.startswith("accepted"), result
    assert result.observed.shape == result.expected.shape == (20, 40)
    assert result.observed_rest == 0 and result.expected_rest < 1e-9
    assert abs(result.expected.sum() - N) < 1e-3 * N


BROKEN = {
    # cos θ = u₁ is uniform in solid angle, not cosine-weighted.
    "the wrong lift": (
        lambda u: np.stack(
            [np.sqrt(1 - u[:, 0] ** 2) * np.cos(2 * np.pi * u[:, 1]),
             np.sqrt(1 - u[:, 0] ** 2) * np.sin(2 * np.pi * u[:, 1]), u[:, 0]], axis=1),
        cosine_pdf, "p = "),
    # Right warp, the pdf of uniform sampling.
    "the uniform pdf": (my_cosine, lambda w: np.where(w[:, 2] >= 0, 1 / (2 * np.pi), 0), "p = "),
    # Right shape, 1 % too much mass: only the normalisation check sees it.
    "a pdf 1 % too large": (my_cosine, lambda w: 1.01 * cosine_pdf(w), "integrates to"),
    # The disk point forgotten: r = u₁ instead of √u₁.
    "r = u instead of √u": (
        lambda u: my_cosine(np.stack([u[:, 0] ** 2, u[:, 1]], axis=1)), cosine_pdf, "p = "),
    # Directions of length 2.
    "unnormalised directions": (lambda u: 2 * my_cosine(u), cosine_pdf, "not unit vectors"),
}


@pytest.mark.parametrize("case", list(BROKEN))
def test_broken_warps_are_rejected(case):
    sample, pdf, reason = BROKEN[case]
    result = gof.chi2(sample, pdf, domain="hemisphere", n=N)
    assert not result.passed and result.verdict.startswith("rejected"), result
    assert reason in result.verdict, result.verdict
    if reason == "p = ":
        assert result.p_value < 1e-6, result


def crates_cosine(u):
    """The crate's `sample_cosine_hemisphere` written in numpy, in float32:
    φ = 2π u₁, cos θ = √u₂."""
    u = u.astype(np.float32)
    phi = np.float32(2 * np.pi) * u[:, 0]
    sin_theta, cos_theta = np.sqrt(np.float32(1) - u[:, 1]), np.sqrt(u[:, 1])
    return np.stack([sin_theta * np.cos(phi), sin_theta * np.sin(phi), cos_theta], axis=1)


def test_a_python_warp_is_tested_as_the_crates_own():
    """The crate's cosine warp called from Rust and the same formula in
    numpy, on the same stream of points: the same histogram (up to the odd
    point that float rounding moves across a cell's edge), the same
    expected counts, the same verdict."""
    mine = gof.chi2(crates_cosine, cosine_pdf, domain="hemisphere", n=N, seed=9)
    crate = gof.chi2(lambda u: warp.sample("cosine", u), lambda w: warp.pdf("cosine", w),
                     domain="hemisphere", n=N, seed=9)
    assert np.abs(mine.observed - crate.observed).sum() <= 10
    assert np.allclose(mine.expected, crate.expected, rtol=1e-6)
    assert mine.dof == crate.dof and mine.passed == crate.passed
    assert abs(mine.statistic - crate.statistic) < 0.5, (mine.statistic, crate.statistic)


def test_plane_domains():
    disk = gof.chi2(lambda u: warp.sample("concentric-disk", u), lambda p: warp.pdf("concentric-disk", p),
                    domain="disk", n=N, bins=(24, 24))
    assert disk.passed and disk.observed.shape == (24, 24), disk
    skewed = gof.chi2(lambda u: np.stack([u[:, 0] ** 2, u[:, 1]], axis=1), lambda p: np.ones(len(p)),
                      domain="square", n=N)
    assert not skewed.passed and skewed.p_value < 1e-6


def test_an_exception_in_a_callback_propagates():
    def fails(u):
        raise ValueError("my warp failed")

    with pytest.raises(ValueError, match="my warp failed"):
        gof.chi2(fails, cosine_pdf, n=100)
    with pytest.raises(ZeroDivisionError):
        gof.chi2(my_cosine, lambda w: 1 / 0, n=100)
