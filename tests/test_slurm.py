"""The cluster path on a real (single-node, local) SLURM: opt-in, `pytest --run-slurm -m slurm`
as root (tests/README.md). tests/slurm/start-local-slurm.sh installs and starts the cluster.

1. `snakemake --profile profiles/slurm --configfile config/test.yaml all noise_study coverage`
   runs the whole DAG and both opt-in targets with every job submitted through sbatch (one
   SLURM job per Snakemake job, so one per coverage injection), and every netCDF product
   equals, variable by variable, that of a local `--cores 2` run of the same targets.
2. A running posterior job is cancelled with scancel: the profile's retry resubmits it, the
   resubmitted job resumes from its checkpoint and writes the samples and ln Z of an
   uninterrupted run.
What fails: a resource or option the plugin rejects, a log path SLURM cannot write, a status
query that loses finished jobs, a checkpoint that does not survive the requeue, a coverage
injection that reads a path or state only the submitting process has, or is gathered into
another job.
"""

import os
import re
import subprocess
import time
import numpy as np
import pytest
import xarray as xr
import yaml

from test_workflow import ROOT, SNAKEMAKE, _copy_workflow, _posterior, _run

pytestmark = pytest.mark.slurm
START = ROOT / "tests/slurm/start-local-slurm.sh"
TIMING = [re.compile(p) for p in (r"_per_call$", r"wall_time", r"^fast_ms", r"^exact_s")]


@pytest.fixture(scope="module")
def cluster():
    if os.geteuid() != 0:
        pytest.skip("the local SLURM needs root")
    subprocess.run(["bash", str(START), "start"], check=True, timeout=900)
    yield
    subprocess.run(["bash", str(START), "stop"], check=False, timeout=120)


def _mkdir(path):
    path.mkdir(parents=True)
    return path


def _same_data(a, b):
    """Every data variable and coordinate of two netCDF files equal (attributes aside: they
    hold provenance and timings)."""
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        assert set(x.variables) == set(y.variables), a
        for name in x.variables:
            if any(p.search(name) for p in TIMING):
                continue
            xa, ya = x[name].values, y[name].values
            if xa.dtype.kind in "fc":
                assert np.array_equal(xa, ya, equal_nan=True), f"{a}: {name}"
            else:
                assert np.array_equal(xa, ya), f"{a}: {name}"


def test_test_config_through_slurm_equals_a_local_run(cluster, tmp_path):
    cfg = ["all", "noise_study", "coverage", "--configfile", "config/test.yaml"]
    local = _copy_workflow(_mkdir(tmp_path / "local"))
    _run(["--cores", "2"] + cfg, local, check=True)
    slurm = _copy_workflow(_mkdir(tmp_path / "slurm"))
    t0 = time.time()
    res = _run(["--profile", "profiles/slurm"] + cfg, slurm, check=True)
    wall = time.time() - t0
    n_jobs = int(re.search(r"(\d+) of \1 steps \(100%\) done", res.stderr).group(1))
    local_rules = len(re.findall(r"^localrule ", res.stderr, flags=re.M))
    submitted = len(re.findall(r"has been submitted with SLURM jobid", res.stderr))
    assert submitted == n_jobs - local_rules > 0, (submitted, n_jobs, local_rules)
    squeue = subprocess.run(["squeue", "--states=all", "-h", "-o", "%T"], capture_output=True,
                            text=True, check=True).stdout.split()
    assert squeue.count("COMPLETED") >= submitted
    test_cfg = yaml.safe_load((ROOT / "config/test.yaml").read_text())
    n_injections = test_cfg["coverage"]["n_injections"]
    # the plugin names each job's SLURM log after its rule and wildcards
    injection_jobs = re.findall(r"SLURM jobid \d+ \(log: \S*/rule_coverage_injection/", res.stderr)
    assert len(injection_jobs) == n_injections > 0
    products = sorted(p.relative_to(local) for p in (local / "results").rglob("*.nc"))
    assert products
    for rel in products:
        _same_data(local / rel, slurm / rel)
    print(f"SLURM run of config/test.yaml: {submitted} jobs in {wall:.0f} s")


def test_cancelled_posterior_resumes_from_its_checkpoint(cluster, tmp_path):
    target = "results/short_type_II/posterior_torque.nc"
    run_cfg = yaml.safe_load((ROOT / "config/test.yaml").read_text())
    run_cfg["sampler"].update(checkpoint_every=0.5, maxcall=60000, nlive=50)
    ref, work = (_copy_workflow(_mkdir(tmp_path / n)) for n in ("ref", "work"))
    for w in (ref, work):
        (w / "config/run.yaml").write_text(yaml.safe_dump(run_cfg, sort_keys=False))
    args = [target, "--configfile", "config/run.yaml"]
    _run(args + ["--cores", "1"], ref, check=True)

    proc = subprocess.Popen(SNAKEMAKE + args + ["--profile", "profiles/slurm"], cwd=work,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ, PYTHONUNBUFFERED="1"))
    ck_dir = work / "checkpoints/short_type_II/posterior_torque"
    deadline = time.time() + 1200
    while not list(ck_dir.glob("*.pkl")) and proc.poll() is None and time.time() < deadline:
        time.sleep(0.2)
    assert list(ck_dir.glob("*.pkl")), "the posterior ended before writing a checkpoint"
    running = subprocess.run(["squeue", "-h", "--states=RUNNING", "-o", "%i"],
                             capture_output=True, text=True, check=True).stdout.split()
    assert len(running) == 1, running
    subprocess.run(["scancel", running[0]], check=True)
    out, _ = proc.communicate(timeout=1800)
    assert proc.returncode == 0, out[-3000:]
    log = (work / "logs/posterior/short_type_II_torque.log").read_text()
    assert "resuming from checkpoint" in log, log[-2000:]
    (a, za, _), (b, zb, resumed) = _posterior(ref / target), _posterior(work / target)
    assert resumed and np.array_equal(a, b) and za == zb
    assert not any(ck_dir.glob("*.pkl"))
