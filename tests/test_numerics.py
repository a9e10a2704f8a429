"""The kernel pins (``emrigas.numerics``): that they are the variables OpenBLAS and numpy read,
that they fix the kernel whatever the environment asked for, and that they are set only where
the pinned kernel runs. The workflow's jobs running with them is checked in the smoke run
(tests/test_workflow.py)."""

import os
import subprocess
import sys

import pytest

from emrigas import numerics

# eigh, solve and a matrix product: what the fits and the DOP853 steps call
PROBE = """
import hashlib, numpy as np
r = np.random.default_rng(2)
a = r.normal(size=(12, 12)); s = a @ a.T; b = r.normal(size=(300, 300))
out = (np.linalg.eigh(s)[1], np.linalg.solve(s, a), b @ r.normal(size=(300, 40)))
print(hashlib.sha1(b"".join(np.ascontiguousarray(o).tobytes() for o in out)).hexdigest())
"""

# exp, log and a power: numpy's own loops, whose AVX-512 versions (Intel's SVML) round
# differently from its AVX2 ones
LOOPS = """
import hashlib, numpy as np
x = np.random.default_rng(2).uniform(-5.0, 5.0, 10000)
out = (np.exp(x), np.log(np.abs(x)), np.abs(x) ** 1.7)
print(hashlib.sha1(b"".join(o.tobytes() for o in out)).hexdigest())
"""

PINS = numerics.pinned_environment()
needs_pins = pytest.mark.skipif(not PINS, reason="this CPU runs no pinned kernel")


def _probe(env, *flags, code=PROBE):
    base = {k: v for k, v in os.environ.items() if k not in numerics.PINS}
    res = subprocess.run([sys.executable, *flags, "-c", code], env=dict(base, **env),
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    return res.stdout.strip()


@needs_pins
def test_the_tests_themselves_run_the_pinned_kernels():
    """This process (tests/conftest.py pins it, as the Snakefile pins the jobs) computes the
    bits of a process started with the pins, in BLAS and in numpy's own loops. Fails if
    conftest sets the pins after numpy is loaded, or not at all, on a CPU whose own kernels
    differ (on this AMD EPYC with AVX-512, numpy's exp, log and power: unpinned there, the
    suite drew other sampler runs than the workflow's jobs)."""
    for code in (PROBE, LOOPS):
        scope = {}
        exec(code.replace("print(", "digest = ("), scope)
        assert scope["digest"] == _probe(PINS, code=code)


@needs_pins
def test_pins_override_the_kernel_an_environment_asks_for():
    """A job whose environment asks OpenBLAS for another kernel (as another CPU's autodetection
    would) computes, with the pins on top, the bits of the pinned kernel. Fails if a pin's name
    is not the variable OpenBLAS reads (the other kernel then stays) and if the kernels do not
    differ at all (the pins would then guard nothing measurable here)."""
    other = _probe({"OPENBLAS_CORETYPE": "Sandybridge"})
    pinned = _probe(PINS)
    assert other != pinned
    assert _probe(dict({"OPENBLAS_CORETYPE": "Sandybridge"}, **PINS)) == pinned


@needs_pins
def test_numpy_accepts_every_disabled_feature():
    """numpy 2.2 warns and ignores NPY_DISABLE_CPU_FEATURES if it names a feature outside its
    dispatch targets (a typo, or a numpy whose targets changed): with warnings as errors the
    import must pass."""
    _probe(PINS, "-W", "error::ImportWarning")


@pytest.mark.parametrize("machine, flags, pinned", [
    ("x86_64", {"avx", "avx2", "fma", "sse4_2"}, True),
    ("x86_64", {"avx", "sse4_2"}, False),  # the Haswell kernel would die of SIGILL here
    ("x86_64", {"avx2"}, False),
    ("aarch64", {"asimd", "avx2", "fma"}, False),  # other kernels, whatever is set
])
def test_pins_only_where_the_pinned_kernel_runs(machine, flags, pinned):
    assert numerics.pinned_environment(machine, flags) == (numerics.PINS if pinned else {})


def test_cpu_info_reads_the_first_cpu_and_its_own_flags_line(tmp_path):
    """/proc/cpuinfo on Intel also has 'vmx flags' lines, which are not the CPU's features."""
    path = tmp_path / "cpuinfo"
    path.write_text("processor\t: 0\nmodel name\t: Some CPU\nvmx flags\t: ept vpid\n"
                    "flags\t\t: fpu avx2 fma\n\nprocessor\t: 1\nmodel name\t: Other\n"
                    "flags\t\t: fpu\n")
    assert numerics.cpu_info(path) == ("Some CPU", {"fpu", "avx2", "fma"})
    assert numerics.cpu_info(tmp_path / "missing") == ("", set())
