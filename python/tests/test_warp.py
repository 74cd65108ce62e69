"""Every warp of `sampling::warp` over arrays: the command line's names,
shapes, densities and inverses."""

import pathlib

import numpy as np
import pytest

import mcrender
from mcrender import warp
from conftest import cli_error

#: Parameters a warp needs: the environment map of scenes/sky.
PARAMS = {"envmap": {"image": pathlib.Path(__file__).resolve().parents[2] / "scenes" / "sky" / "sky.pfm"}}

U = np.random.default_rng(1).uniform(0.02, 0.98, size=(2000, 2))


def test_the_names_are_the_command_lines(cli):
    listed = [line.split()[0] for line in cli("warp", "--list").stdout.splitlines()]
    assert warp.names() == listed
    assert len(listed) == 15
    for name in listed:
        assert warp.describe(name) and warp.domain(name) in mcrender.gof.DOMAINS


def test_an_unknown_warp_fails_as_on_the_command_line(cli, tmp_path):
    with pytest.raises(mcrender.Error) as raised:
        warp.sample("no-such-warp", U)
    assert str(raised.value) == cli_error(cli("warp", "no-such-warp", "--out", tmp_path / "w.png", check=False))
    with pytest.raises(mcrender.Error):
        warp.domain("no-such-warp")


@pytest.mark.parametrize("name", warp.names())
def test_samples_lie_where_their_density_is_positive(name):
    params = PARAMS.get(name, {})
    points = warp.sample(name, U, **params)
    dimension = mcrender.gof.DOMAINS[warp.domain(name)]
    assert points.shape == (len(U), dimension) and points.dtype == np.float32
    assert np.isfinite(points).all()
    if dimension == 3:
        assert np.allclose(np.linalg.norm(points, axis=1), 1, atol=1e-4)
        if warp.domain(name) == "hemisphere":
            assert (points[:, 2] >= -1e-6).all()
    density = warp.pdf(name, points, **params)
    assert density.shape == (len(U),) and density.dtype == np.float64
    assert (density > 0).all() and np.isfinite(density).all()


@pytest.mark.parametrize("name", [n for n in warp.names() if n not in ("blinn-phong", "envmap")])
def test_invert_undoes_sample(name):
    back = warp.invert(name, warp.sample(name, U))
    assert back.shape == U.shape and back.dtype == np.float32
    assert np.allclose(back, U, atol=2e-3), np.abs(back - U).max()


def test_known_densities():
    w = warp.sample("cosine", U)
    assert np.allclose(warp.pdf("cosine", w), w[:, 2] / np.pi, rtol=1e-5)
    assert np.allclose(warp.pdf("uniform-sphere", w), 1 / (4 * np.pi))
    m = 7.0
    lobe = warp.sample("cosine-power", U, exponent=m)
    assert np.allclose(warp.pdf("cosine-power", lobe, exponent=m), (m + 1) / (2 * np.pi) * lobe[:, 2] ** m, rtol=1e-4)
    # θφ crowds the pole: its density is 1/(π² sin θ), not uniform.
    tp = warp.sample("theta-phi", U)
    sin_theta = np.sqrt(1 - tp[:, 2] ** 2)
    assert np.allclose(warp.pdf("theta-phi", tp), 1 / (np.pi**2 * sin_theta), rtol=1e-3)
    # Outside the support the density is 0.
    assert warp.pdf("cone", np.array([[0.0, 0.0, -1.0]]), cos_max=0.5)[0] == 0
    assert warp.pdf("triangle-sqrt", np.array([[0.9, 0.9]]))[0] == 0
    tri = warp.sample("triangle-heitz", U, a=(0, 0), b=(2, 0), c=(0, 1))
    assert np.allclose(warp.pdf("triangle-heitz", tri, a=(0, 0), b=(2, 0), c=(0, 1)), 1.0)


def test_envmap_needs_its_image(cli, tmp_path):
    with pytest.raises(mcrender.Error) as raised:
        warp.sample("envmap", U)
    assert str(raised.value) == cli_error(cli("warp", "envmap", "--out", tmp_path / "w.png", check=False))
    with pytest.raises(mcrender.Error, match="no-such-map.pfm"):
        warp.sample("envmap", U, image=tmp_path / "no-such-map.pfm")


def test_parameters_are_listed():
    assert warp.params("cosine-power") == ("exponent",)
    assert warp.params("cosine") == ()
    assert set(warp.params("spherical-rectangle")) == {"corner", "ex", "ey"}
