"""Constants against their definitions (a mistyped digit in one constant shifts every
distance, time or mass of the workflow)."""

import pytest

from emrigas.constants import AU_S, C_SI, G_SI, GPC_S, MSUN_SI, MTSUN_SI, YRSID_SI


def test_constants_from_their_definitions():
    assert MTSUN_SI == pytest.approx(G_SI * MSUN_SI / C_SI**3, rel=1e-12)
    assert GPC_S == pytest.approx(1e9 * 3.0856775814913673e16 / C_SI, rel=1e-9)  # 1 pc in m
    assert AU_S == pytest.approx(1.495978707e11 / C_SI, rel=1e-14)  # IAU 2012 au
    assert YRSID_SI == pytest.approx(365.256363004 * 86400.0, rel=1e-12)  # sidereal year
