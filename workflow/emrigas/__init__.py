"""emrigas: EMRI/IMRI inspirals in AGN gas disks, their LISA signals and their inference.

The science of the workflow that regenerates "The implications of stochastic gas torques for
asymmetric binaries in the LISA band". One module per concept:

``constants``   physical constants (one source: ``shared/reference/physics.md`` section 1)
``orbits``      Kerr circular equatorial prograde orbits (E, L, Omega, dL/dr, r_isco)
``teukolsky``   the pybhpt mode-sum driver that builds the Teukolsky flux table
``fluxes``      GW energy fluxes: 4PN series and the tabulated Teukolsky flux
``torques``     gas torques: power-law template (Eq. 6), Type I (Eq. 1), Type II (Eq. 2), tabulated
``surrogate``   the seeded stochastic model of SURROGATE torque series
``torque_tables`` torque-table format, validation and mapping onto a Kerr inspiral
``trajectory``  adiabatic inspiral r(t), Phi_phi(t) with an adaptive Dormand-Prince 8(5,3) integrator
``config``      physical validation of the workflow configuration
``io``          netCDF writing with units and provenance
``plotting``    the paper's figures from the workflow's netCDF products
"""

import hashlib
import os
from pathlib import Path

import numba

__version__ = "0.1.0"


def _numba_cache_dir():
    """A numba cache directory keyed by the hash of this package's sources.

    numba's ``cache=True`` re-validates a kernel against its own file only, so a kernel in
    ``trajectory.py`` would keep running the machine code it compiled against an older
    ``fluxes.py``. Keying the whole cache on every source file of the package rules that out.
    """
    here = Path(__file__).resolve().parent
    digest = hashlib.sha1()
    for path in sorted(here.glob("*.py")):
        digest.update(path.read_bytes())
    base = os.environ.get("NUMBA_CACHE_DIR") or str(here / "__pycache__")
    return os.path.join(base, f"numba-{digest.hexdigest()[:12]}")


numba.config.CACHE_DIR = _numba_cache_dir()
