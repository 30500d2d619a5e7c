"""What the tests share: the repository root, the CLI binary to compare with, model paths."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODELS = sorted((ROOT / "models").glob("*.loop"))


def cli_path() -> pathlib.Path:
    """The `dragline` binary: $DRAGLINE_CLI, or the workspace's debug build."""
    path = pathlib.Path(os.environ.get("DRAGLINE_CLI", ROOT / "target" / "debug" / "dragline"))
    if not path.is_file():
        raise RuntimeError(f"the dragline CLI is not built at {path} (cargo build -p dragline-cli, or set DRAGLINE_CLI)")
    return path


@pytest.fixture(scope="session")
def cli():
    """Runs `dragline ARGS` in the repository root; returns the completed process."""
    path = cli_path()

    def run(*args):
        return subprocess.run([str(path), *map(str, args)], cwd=ROOT, capture_output=True, text=True)

    return run


def read_csv(path):
    """The CLI's CSV as (names, rows of floats parsed from its shortest round-trip text)."""
    lines = pathlib.Path(path).read_text().splitlines()
    names = lines[0].split(",")
    rows = [[float(x) for x in line.split(",")] for line in lines[1:]]
    return names, rows
