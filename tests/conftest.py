import importlib.util
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _pin_kernels():
    """Set the kernel pins the workflow runs every job with (``emrigas.numerics``; the
    Snakefile sets them) in this process's environment, before numpy is loaded, so that the
    tests compute what the jobs compute on any CPU, and xdist's workers inherit them. On an
    AMD EPYC with AVX-512 (2026-12-24) the suite run unpinned re-rolled every sampler run, and
    two slice tests came out 3.6 sigma off their analytic ln I (both within their bounds
    pinned). ``numerics`` is loaded from its file: importing the package loads numba, which
    loads numpy."""
    path = ROOT / "workflow" / "emrigas" / "numerics.py"
    spec = importlib.util.spec_from_file_location("_emrigas_numerics_pins", path)
    numerics = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(numerics)
    pins = numerics.pinned_environment()
    missing = {k: v for k, v in pins.items() if os.environ.get(k) != v}
    if missing and "numpy" in sys.modules:
        raise RuntimeError(f"numpy was loaded before tests/conftest.py could pin its kernels; "
                           f"run pytest with these variables set: {missing}")
    os.environ.update(pins)


_pin_kernels()

import pytest  # noqa: E402
import yaml  # noqa: E402
TABLE = ROOT / "resources" / "fluxes" / "teukolsky_circular_equatorial.nc"


def pytest_addoption(parser):
    parser.addoption("--run-slurm", action="store_true",
                     help="run the tests marked slurm (a local SLURM cluster, as root)")


def pytest_collection_modifyitems(config, items):
    # The suite runs on two pytest-xdist workers (pyproject.toml): the tests sharing one of
    # these module-scoped fixtures (the whole-DAG run, the local SLURM cluster) go to one
    # worker, or each worker would build it again.
    for item in items:
        for name in {"test_dag", "cluster"} & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.xdist_group(name))
    if config.getoption("--run-slurm"):
        return
    skip = pytest.mark.skip(reason="needs --run-slurm (starts a local SLURM cluster as root)")
    for item in items:
        if "slurm" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def paper_config():
    with open(ROOT / "config" / "config.yaml") as fh:
        return yaml.safe_load(fh)


@pytest.fixture(scope="session")
def teukolsky():
    from emrigas.fluxes import FluxModel

    return FluxModel.from_table(TABLE)


@pytest.fixture(scope="session")
def teukolsky_inf():
    from emrigas.fluxes import FluxModel

    return FluxModel.from_table(TABLE, component="inf")
