"""emrigas: EMRI/IMRI inspirals in AGN gas disks, their LISA signals and their inference.

The science of the workflow that regenerates "The implications of stochastic gas torques for
asymmetric binaries in the LISA band" (formulas: ``docs/physics.md``). One module per concept:

``constants``      physical constants (``docs/physics.md`` section 1)
``orbits``         Kerr circular equatorial prograde orbits (E, L, Omega, dL/dr, r_isco)
``teukolsky``      the pybhpt mode-sum driver that builds the Teukolsky flux table
``fluxes``         GW energy fluxes: 4PN series and the tabulated Teukolsky flux
``torques``        gas torques: power law (Eq. 6), Type I (Eq. 1), Type II (Eq. 2), tabulated
``surrogate``      the seeded stochastic model of SURROGATE torque series
``torque_tables``  torque-table format, validation and mapping onto a Kerr inspiral
``trajectory``     the inspiral r(t), Phi_phi(t): DOP853 with stored dense output
``waveform``       the AAK waveform and the long-wavelength LISA response
``noise``          LISA noise curves and the Galactic confusion
``inner_products`` noise-weighted inner products and SNRs, exact (FFT) and envelope
``heterodyne``     noisy data: noise realisations and the fast ln L's noise term
``injection``      the injection: its channels, calibrated distance and interpolable data
``parameters``     the 12 template parameters and the template's domain
``likelihood``     the fast and exact ln L and the factory that builds a case's likelihood
``fisher``         Fisher matrices in a whitened basis and each model's best fit
``sampling``       dynesty in whitened prior boxes with the edge test, checkpoints
``rslice``         dynesty's rslice move compiled with the box transform and the fast ln L
``slices``         the torque model's posterior in slices of fixed n
``ridge``          the n-profile check along the degeneracy ridge
``coverage``       the P-P test's injections, quantiles and KS tests
``disk``           disk models (Eqs. 10-13) derived from the disk equations, and the inversion
``claims``         the verdicts on the paper's claims
``config``         validation of the workflow configuration
``dag``            what each rule reads of the config and which package code it runs
``io``             netCDF writing with units, provenance and finiteness checks
``numerics``       the BLAS and numpy kernels pinned, so that results do not depend on the CPU
``plotting``       the paper's figures from the workflow's netCDF products
``__main__``       the command line (``python -m emrigas``)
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
