"""The numerical kernels the libraries pick at run time, pinned so that a result does not
depend on which x86-64 machine computed it.

OpenBLAS (numpy's and scipy's) and numpy choose their kernels by the CPU they start on:
OpenBLAS a BLAS kernel per CPU family (here 'Haswell' on an AMD EPYC; 'SkylakeX' or newer on
an AVX-512 machine), numpy its AVX-512 loops (on AVX-512 machines, Intel's SVML for exp, log,
sin, ...). The kernels round differently: on one machine, np.linalg.eigh, solve and a matrix
product of 12 x 12 and 300 x 300 matrices differ in their last bits between
OPENBLAS_CORETYPE=Haswell and Sandybridge. A fit that differs in its last bit moves the
sampler's box, and a nested-sampling run in a box moved by one ulp is another random run:
every posterior, its figures and the claims' verdicts re-roll. The compiled kernels of this
package (numba, without fastmath) do not depend on the CPU: case 1's and case2_analytic's
fast ln L at 300 posterior points was the same to the bit with NUMBA_CPU_NAME=generic and
the host's znver3.

``pinned_environment`` gives the variables that fix both on any x86-64 Linux machine that
can run the Haswell kernel (AVX2 and FMA: every machine the workflow was run on), and none
elsewhere. The Snakefile sets them for every job it starts. ``description`` records, in each
file's provenance, the CPU and the pins a job ran with.
"""

import json
import os
import platform

# numpy 2.2's AVX-512 dispatch targets (environment.txt pins numpy): disabled, numpy runs its
# AVX2 loops, which every pinned machine has
NUMPY_AVX512 = ("AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL "
                "AVX512_ICL")
PINS = {"OPENBLAS_CORETYPE": "Haswell", "NPY_DISABLE_CPU_FEATURES": NUMPY_AVX512}
# what the Haswell kernel and numpy's AVX2 loops need
_NEEDED = {"avx2", "fma"}


def cpu_info(path="/proc/cpuinfo"):
    """(model name, set of feature flags) of the first CPU in ``path``; ('', set()) if the
    file is missing (not Linux)."""
    model, flags = "", set()
    try:
        with open(path) as fh:
            for line in fh:
                key, _, value = line.partition(":")
                key = key.strip()
                if key == "model name" and not model:
                    model = value.strip()
                elif key == "flags" and not flags:
                    flags = set(value.split())
                if model and flags:
                    break
    except OSError:
        pass
    return model, flags


def pinned_environment(machine=None, flags=None):
    """The environment variables that pin the kernels (``PINS``) on an x86-64 CPU with AVX2
    and FMA; {} on any other (its kernels differ from the pinned ones whatever is set).
    ``machine`` and ``flags`` default to this host's."""
    machine = platform.machine() if machine is None else machine
    flags = cpu_info()[1] if flags is None else set(flags)
    if machine not in ("x86_64", "AMD64") or not _NEEDED <= flags:
        return {}
    return dict(PINS)


def description(environ=None):
    """JSON of this host's CPU model and the kernel variables in ``environ`` (default: this
    process's), for a file's provenance: 'pinned' says whether they are ``PINS``."""
    environ = os.environ if environ is None else environ
    env = {k: environ.get(k, "") for k in PINS}
    return json.dumps({"cpu": cpu_info()[0] or platform.machine(), "pinned": env == PINS,
                       **env}, sort_keys=True)
