from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
TABLE = ROOT / "resources" / "fluxes" / "teukolsky_circular_equatorial.nc"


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
