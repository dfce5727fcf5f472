"""Shared fixtures: the source tree, the command line built beside the module, and a
runner that returns what `stplace ... --json` prints, parsed, for comparison."""
import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(os.environ.get("STPLACE_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
CLI = os.environ.get("STPLACE_CLI", str(ROOT / "build" / "stplace"))


@pytest.fixture(autouse=True)
def in_source_tree(monkeypatch):
    """Both front ends get the same relative paths (the provenance records them)."""
    monkeypatch.chdir(ROOT)


@pytest.fixture
def cli():
    def run(*args, check=True):
        done = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
        if check and done.returncode != 0:
            raise AssertionError(f"stplace {' '.join(map(str, args))}: {done.stderr}")
        return done

    def run_json(*args):
        return json.loads(run(*args, "--json").stdout)

    run.json = run_json
    return run
