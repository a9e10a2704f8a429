from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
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
