"""Shared fixtures: the command-line binary the Python package is checked
against (``MCRENDER_CLI``, else the workspace's ``target/release/mcrender``),
and a small Cornell box."""

import os
import pathlib
import subprocess

import pytest

import mcrender

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """A function running ``mcrender ARGS…``: its completed process."""
    binary = pathlib.Path(os.environ.get("MCRENDER_CLI", REPO / "target" / "release" / "mcrender"))
    if not binary.exists():
        pytest.fail(f"{binary} is missing: run `cargo build --release` or set MCRENDER_CLI")

    def run(*args, check=True):
        done = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
        if check and done.returncode != 0:
            raise AssertionError(f"mcrender {' '.join(map(str, args))}: {done.stderr}")
        return done

    return run


@pytest.fixture(scope="session")
def cornell():
    """The built-in Cornell box at 32×32 pixels."""
    return mcrender.load(None, res=32)


def cli_error(done):
    """The one line ``mcrender`` printed for a failure, without its prefix."""
    assert done.returncode != 0, done
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith("mcrender: error: "), lines[0]
    return lines[0][len("mcrender: error: "):]
