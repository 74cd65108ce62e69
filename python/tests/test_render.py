"""Renders through Python are the command line's, bit for bit, as arrays."""

import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import mcrender

CASES = [
    (),
    ("--integrator", "direct", "--strategy", "mis", "--sampler", "sobol"),
    ("--strategy", "light-area", "--sampler", "stratified"),
]


def keywords(flags):
    """`--strategy mis` as `strategy="mis"`."""
    return {flags[i][2:].replace("-", "_"): flags[i + 1] for i in range(0, len(flags), 2)}


@pytest.mark.parametrize("flags", CASES)
def test_render_is_the_cli_render_bit_for_bit(cli, tmp_path, flags):
    image, variance = tmp_path / "cli.exr", tmp_path / "cli-variance.exr"
    cli("render", "-D", "res=48", "--spp", 5, "--seed", 11, *flags, "-o", image, "--variance", variance)
    result = mcrender.load(None, res=48).render(spp=5, seed=11, **keywords(flags))
    assert np.array_equal(result.image, mcrender.read_image(image))
    assert np.array_equal(result.variance, mcrender.read_image(variance))
    assert result.spp == 5


def test_arrays_are_float32_height_width_rgb(cornell):
    result = cornell.render(spp=2)
    for array in (result.image, result.variance):
        assert array.shape == (32, 32, 3)
        assert array.dtype == np.float32
        assert array.flags["C_CONTIGUOUS"]
    assert result.image.mean() > 0
    assert (result.variance >= 0).all()
    # The film's buffer was moved into numpy, not copied: the array is a view
    # of the vector rust-numpy hands over.
    assert type(result.image.base.base).__name__ == "PySliceContainer"


def test_stats_and_repr(cornell):
    result = cornell.render(spp=3, seed=2, threads=1)
    stats = result.stats
    assert stats["spp"] == 3 and stats["width"] == 32 and stats["threads"] == 1
    assert stats["samples"] == 3 * 32 * 32 and stats["rays"] > stats["samples"]
    assert stats["cancelled"] is False and not result.cancelled
    assert set(stats["seconds"]) == {"bvh_build", "render"}
    assert "32×32, 3 spp" in repr(result)
    text = repr(cornell)
    assert "res=32" in text and "32×32" in text and "integrator" in text


def test_the_thread_count_does_not_change_the_image(cornell):
    one = cornell.render(spp=2, seed=5, threads=1).image
    two = cornell.render(spp=2, seed=5, threads=2).image
    assert np.array_equal(one, two)
    assert not np.array_equal(one, cornell.render(spp=2, seed=6, threads=2).image)


def test_time_budget_stops_at_a_pass(cornell):
    result = cornell.render(spp=1_000_000, time=0.2)
    assert 1 <= result.spp < 1_000_000
    assert result.stats["spp_requested"] == 1_000_000


def test_time_alone_is_not_capped_by_the_scenes_spp():
    # As `render --time`: the scene's 64 spp do not stop it, `spp` would.
    result = mcrender.load(None, res=4).render(time=0.3)
    assert result.spp > 64, result.stats
    assert result.stats["spp_requested"] is None and result.stats["time_limit_seconds"] == 0.3


def test_stats_name_the_integrator_and_count_estimator_samples(cornell):
    stats = cornell.render(spp=1, strategy="mis", light_samples=3, bsdf_samples=2).stats
    assert stats["integrator"]["kind"] == "direct" and stats["integrator"]["strategy"] == "mis"
    assert stats["integrator"]["light_samples"] == 3
    assert stats["estimator_samples_per_sample"] == 5
    rate = stats["mestimator_samples_per_second"] / stats["msamples_per_second"]
    assert abs(rate - 5) < 1e-9
    path = cornell.render(spp=1, integrator="path").stats
    assert path["integrator"]["kind"] == "path" and path["estimator_samples_per_sample"] is None


def test_the_gil_is_released_while_rendering():
    scene = mcrender.load(None, res=64)
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    start = time.perf_counter()
    scene.render(spp=1_000_000, time=0.5)
    end = time.perf_counter()
    done.set()
    thread.join()
    during = [t for t in ticks if start < t < end]
    # A thread holding the GIL for the whole render would let none run.
    assert end - start > 0.4 and len(during) > 20, (end - start, len(during))


CTRL_C = """
import os, signal, threading, mcrender
scene = mcrender.load(None, res=64)
threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
result = scene.render(spp=1_000_000)
print(result.spp, result.cancelled, result.stats["cancelled"], result.image.shape)
"""


def test_ctrl_c_stops_at_a_pass_and_returns_the_completed_passes():
    done = subprocess.run([sys.executable, "-c", CTRL_C], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    spp, cancelled, stats_cancelled, shape = done.stdout.split(maxsplit=3)
    assert 0 < int(spp) < 1_000_000
    assert cancelled == stats_cancelled == "True"
    assert shape.strip() == "(64, 64, 3)"


def test_install_check_line():
    """The README's check after `pip install ./python`."""
    code = "import mcrender; print(mcrender.load(None).render(spp=4).image.shape)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                          env={**os.environ})
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "(256, 256, 3)"
