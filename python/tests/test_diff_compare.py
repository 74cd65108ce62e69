"""`diff` gives `mcrender diff`'s numbers; `compare` the lab's table."""

import json

import numpy as np
import pytest

import mcrender


def cli_diff(cli, a, b):
    """`mcrender diff a b` as {metric: (r, g, b, overall)}."""
    lines = cli("diff", a, b).stdout.splitlines()
    return {parts[0]: tuple(map(float, parts[1:])) for parts in (l.split() for l in lines[2:])}


def test_diff_gives_the_command_lines_numbers(cli, cornell, tmp_path):
    a, b = tmp_path / "a.exr", tmp_path / "b.exr"
    low, high = cornell.render(spp=2, seed=1), cornell.render(spp=16, seed=2)
    mcrender.write_image(a, low.image)
    mcrender.write_image(b, high.image)
    expected = cli_diff(cli, a, b)
    for got in (mcrender.diff(a, b), mcrender.diff(low, high), mcrender.diff(low.image, str(b))):
        for key, name in [("rmse", "RMSE"), ("relmse", "relMSE"), ("mae", "MAE")]:
            numbers = (*got[f"{key}_rgb"], got[key])
            assert np.allclose(numbers, expected[name], rtol=5e-6, atol=0), (key, numbers, expected[name])


def test_diff_against_itself_is_zero_and_errors_name_the_images(tmp_path):
    image = np.random.default_rng(0).random((4, 5, 3))
    assert mcrender.diff(image, image)["relmse"] == 0
    with pytest.raises(mcrender.Error, match="a: image is 5×4 but b is 4×4"):
        mcrender.diff(image, image[:, :4])


VARIANTS = {"uniform-hemisphere": {"strategy": "uniform-hemisphere"}, "mis": {"strategy": "mis"}}


def test_compare_gives_the_labs_numbers(cli, tmp_path):
    scene = mcrender.load(None, res=24)
    ours = mcrender.compare(scene, VARIANTS, spp=8, seed=4)
    cli("compare", "-D", "res=24", "--strategies", "uniform-hemisphere,mis", "--spp", 8, "--seed", 4,
        "--out", tmp_path)
    theirs = json.loads((tmp_path / "table.json").read_text())
    assert [r["variant"] for r in ours.table] == [r["variant"] for r in theirs["rows"]]
    for mine, lab in zip(ours.table, theirs["rows"]):
        for key in ("spp", "rays", "rmse", "relmse", "mean_variance", "rmse_slope", "relmse_slope"):
            assert mine[key] == lab[key], (key, mine[key], lab[key])
    assert np.array_equal(ours.reference, mcrender.read_image(tmp_path / "reference.exr"))
    for name in VARIANTS:
        assert np.array_equal(ours.images[name], mcrender.read_image(tmp_path / f"{name}.exr"))
        assert ours.errors[name].shape == (24, 24)
    for name in VARIANTS:
        ours_series, lab_series = ours.convergence[name], theirs["convergence"][name]
        assert [{k: v for k, v in p.items() if k != "seconds"} for p in ours_series["points"]] == [
            {k: v for k, v in p.items() if k != "seconds"} for p in lab_series["points"]]
        assert ours_series["rmse_slope"] == lab_series["rmse_slope"]
    rows = {r["variant"]: r for r in ours.table}
    assert rows["mis"]["relmse"] < rows["uniform-hemisphere"]["relmse"]
    assert "--strategy mis" in ours.reference_note
    assert {k: v for k, v in ours.reference_info.items() if k != "seconds"} == {
        k: v for k, v in theirs["reference"].items() if k != "seconds"}
    assert ours.reference_info["spp"] == 16 * 8
    assert "| mis |" in ours.markdown and "one estimate" in ours.markdown


def test_compare_takes_any_options_and_a_reference(cornell):
    reference = cornell.render(spp=64, seed=99, strategy="mis")
    variants = {"area": {"strategy": "light-area"}, "area-sobol": {"strategy": "light-area", "sampler": "sobol"}}
    result = mcrender.compare(cornell, variants, spp=4, reference=reference)
    assert [r["variant"] for r in result.table] == ["area", "area-sobol"]
    assert result.reference_note.startswith("reference: given")
    assert np.array_equal(result.reference, reference.image)
    timed = mcrender.compare(cornell, {"mis": {"strategy": "mis"}}, time=0.1, reference=reference.image)
    assert timed.table[0]["spp"] >= 1


def test_compare_with_seeds_regions_and_the_path_tracer(cli, tmp_path):
    scene = mcrender.load(None, res=16)
    variants = {"path": {"integrator": "path"}, "nee-off": {"integrator": "path", "nee": False}}
    ours = mcrender.compare(scene, variants, spp=4, seeds=2, regions={"top": (0, 0, 16, 4)},
                            exclude_emitters=True)
    cli("compare", "-D", "res=16", "--variant", "path=--integrator path",
        "--variant", "nee-off=--integrator path --nee off", "--spp", 4, "--seeds", 2,
        "--region", "top=0,0,16,4", "--exclude-emitters", "--out", tmp_path)
    theirs = json.loads((tmp_path / "table.json").read_text())
    assert [b["region"] for b in ours.regions] == [b["region"] for b in theirs["regions"]]
    for mine, lab in zip(ours.regions, theirs["regions"]):
        for a, b in zip(mine["rows"], lab["rows"]):
            for key in ("variant", "spp", "rmse", "rmse_ci95", "relmse", "relmse_ci95"):
                assert a[key] == b[key], (mine["region"], key, a[key], b[key])
    assert all(r["relmse_ci95"] is not None for r in ours.table)
    assert "--integrator path" in ours.reference_note
    assert ours.variances["path"].shape == (16, 16, 3)
