"""Failures are `mcrender.Error`s with the command line's one-line message,
and no bad input panics."""

import numpy as np
import pytest

import mcrender
from conftest import cli_error

BAD_XML = """<scene version="3.0.0">
    <shape type="sphere">
        <float name="radius" value="not-a-number"/>
    </shape>
</scene>
"""


def test_a_bad_scene_names_its_file_and_line(cli, tmp_path):
    path = tmp_path / "bad.xml"
    path.write_text(BAD_XML)
    with pytest.raises(mcrender.Error) as raised:
        mcrender.load(path)
    message = str(raised.value)
    assert message == cli_error(cli("render", path, "-o", tmp_path / "x.exr", check=False))
    assert f"{path}:3" in message, message


def test_a_missing_scene(cli, tmp_path):
    path = tmp_path / "missing.xml"
    with pytest.raises(mcrender.Error) as raised:
        mcrender.load(str(path))
    assert str(raised.value) == cli_error(cli("render", path, "-o", tmp_path / "x.exr", check=False))


def test_an_unknown_parameter(cli, tmp_path):
    with pytest.raises(mcrender.Error) as raised:
        mcrender.load(None, no_such_parameter=3)
    expected = cli_error(cli("render", "-D", "no_such_parameter=3", "-o", tmp_path / "x.exr", check=False))
    assert str(raised.value) == expected


@pytest.mark.parametrize(
    "keywords, flags",
    [
        ({"spp": 0}, ["--spp", "0"]),
        ({"time": -1.0}, ["--time", "-1"]),
        ({"threads": 0}, ["--threads", "0"]),
        ({"strategy": "mis", "nee": True}, ["--strategy", "mis", "--nee", "on"]),
        ({"integrator": "albedo", "light_samples": 2}, ["--integrator", "albedo", "--light-samples", "2"]),
        ({"mis_heuristic": "balance", "mis_beta": 3}, ["--strategy", "mis", "--mis-heuristic", "balance", "--mis-beta", "3"]),
    ],
)
def test_bad_options_fail_as_on_the_command_line(cli, cornell, tmp_path, keywords, flags):
    if "mis_beta" in keywords:
        keywords = {"strategy": "mis", **keywords}
    with pytest.raises(mcrender.Error) as raised:
        cornell.render(**keywords)
    expected = cli_error(cli("render", "-D", "res=32", *flags, "-o", tmp_path / "x.exr", check=False))
    assert str(raised.value) == expected


@pytest.mark.parametrize(
    "keywords, flag",
    [
        ({"strategy": "no-such-strategy"}, "--strategy"),
        ({"sampler": "halton"}, "--sampler"),
        ({"max_depth": -5}, "--max-depth"),
        ({"no_such_option": 1}, "--no-such-option"),
    ],
)
def test_unparsable_options_are_one_line_errors(cornell, keywords, flag):
    with pytest.raises(mcrender.Error) as raised:
        cornell.render(**keywords)
    message = str(raised.value)
    assert "\n" not in message and flag in message, message


BAD_INPUTS = [
    lambda: mcrender.load("scene.unknown-extension"),
    lambda: mcrender.load(None, res=-3),
    lambda: mcrender.load(None, res=10**9),
    lambda: mcrender.load(None, camera="no-such-orbiter.txt"),
    lambda: mcrender.read_image("no-such-image.exr"),
    lambda: mcrender.write_image("/no-such-directory/x.exr", np.zeros((2, 2, 3))),
    lambda: mcrender.write_image("x.exr", np.zeros((2, 2))),
    lambda: mcrender.write_image("x.unknown", np.zeros((2, 2, 3))),
    lambda: mcrender.diff(np.zeros((2, 2, 3)), np.zeros((3, 2, 3))),
    lambda: mcrender.diff(np.full((2, 2, 3), np.nan), np.zeros((2, 2, 3))),
    lambda: mcrender.diff(np.zeros((0, 2, 3)), np.zeros((0, 2, 3))),
    lambda: mcrender.warp.sample("no-such-warp", np.zeros((1, 2))),
    lambda: mcrender.warp.sample("cosine", np.zeros((4, 3))),
    lambda: mcrender.warp.sample("cosine-power", np.zeros((1, 2)), exponent=-1),
    lambda: mcrender.warp.sample("cone", np.zeros((1, 2)), cos_max=1.5),
    lambda: mcrender.warp.sample("cosine", np.zeros((1, 2)), exponent=2),
    lambda: mcrender.warp.sample("triangle-sqrt", np.zeros((1, 2)), a=(0, 0), b=(1, 1), c=(2, 2)),
    lambda: mcrender.warp.sample("spherical-triangle", np.zeros((1, 2)), a=(0, 0, 1), b=(0, 0, 1), c=(0, 0, 1)),
    lambda: mcrender.warp.sample("spherical-rectangle", np.zeros((1, 2)), ex=(1, 0, 0), ey=(1, 1, 0)),
    lambda: mcrender.warp.sample("parallelogram", np.zeros((1, 2)), e1=(1, 0, 0)),
    lambda: mcrender.warp.invert("blinn-phong", np.zeros((1, 3))),
    lambda: mcrender.warp.pdf("concentric-disk", np.zeros((1, 3))),
    lambda: mcrender.gof.chi2(lambda u: u, lambda p: np.ones(len(p)), domain="torus"),
    lambda: mcrender.gof.chi2(lambda u: u, lambda p: np.ones(len(p)), domain="square", bins=(0, 3)),
    lambda: mcrender.gof.chi2(lambda u: u, lambda p: np.ones(len(p)), domain="square", n=0),
    lambda: mcrender.gof.chi2(lambda u: u, lambda p: np.ones(len(p)), domain="square", alpha=2),
    lambda: mcrender.gof.chi2(lambda u: u[:-1], lambda p: np.ones(len(p)), domain="square", n=100),
    lambda: mcrender.gof.chi2(lambda u: u, lambda p: np.ones(len(p) + 1), domain="square", n=100),
    lambda: mcrender.gof.chi2(lambda u: u, lambda p: np.full(len(p), np.nan), domain="square", n=100),
    lambda: mcrender.gof.chi2(lambda u: u, lambda p: -np.ones(len(p)), domain="square", n=100),
    lambda: mcrender.gof.chi2(lambda u: u, lambda p: np.ones(len(p)), domain="hemisphere", n=100),
    lambda: mcrender.compare(mcrender.load(None, res=8), {}),
    lambda: mcrender.compare(mcrender.load(None, res=8), {"a": "strategy=mis"}),
    lambda: mcrender.compare(mcrender.load(None, res=8), {"a": {"strategy": "nope"}}),
    lambda: mcrender.compare(mcrender.load(None, res=8), {"a": {}}, spp=1, reference=np.zeros((4, 4, 3))),
    lambda: mcrender.compare(mcrender.load(None, res=8), {"a": {"integrator": "path"}, "b": {"integrator": "direct"}}, spp=1),
    lambda: mcrender.compare(mcrender.load(None, res=8), {"a": {}}, spp=1, seeds=0),
    lambda: mcrender.compare(mcrender.load(None, res=8), {"a": {}}, spp=1, regions={"r": (0, 0, 9, 9)}),
]


@pytest.mark.parametrize("case", range(len(BAD_INPUTS)))
def test_bad_input_raises_an_error_never_a_panic(case, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    try:
        BAD_INPUTS[case]()
    except mcrender.Error as error:
        message = str(error)
        assert message and "\n" not in message and "panicked" not in message, message
    else:
        pytest.fail("no error")
