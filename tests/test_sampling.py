"""Nested sampling with dynesty: recovery of a short injection, reproducibility with a seed,
and resuming an interrupted posterior job from its checkpoint."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import yaml

from conftest import ROOT
from emrigas.likelihood import CaseLikelihood
from emrigas.sampling import Posterior, equal_weight, prior_bounds, run, summary
from emrigas.torques import TorqueModel

WAVEFORM = {"dt_s": 10.0, "noise_curve": "scird", "taper": 1.0e-4}


@pytest.fixture(scope="module")
def short(teukolsky):
    """short_powerlaw of the test config with a stronger torque (A = 2e-3, n = 2), which these
    1.8 days from r0 = 6 constrain, at SNR 100 (at SNR 50 the sky angles of so short a signal
    are far from Gaussian)."""
    cfg = yaml.safe_load((ROOT / "config/test.yaml").read_text())
    case, traj = cfg["cases"]["short_powerlaw"], cfg["trajectory"]
    torque = TorqueModel.power_law(2e-3, 2.0)
    unit = CaseLikelihood(case, teukolsky, torque, (2e-3, 2.0), traj, WAVEFORM, 1.0)
    like = CaseLikelihood(case, teukolsky, torque, (2e-3, 2.0), traj, WAVEFORM,
                          np.sqrt(unit.fast.data.dd) / 100.0)
    sigma = np.sqrt(np.diag(np.linalg.inv(like.fisher())))
    lo, hi = prior_bounds(like.theta_expected, sigma, {"default_width_sigma": 6.0})
    return like, Posterior(like.fast, lo, hi)


# 100 live points leave the weakly constrained sky angles of 1.8 days of data under-sampled
SETTINGS = {"nlive": 300, "bound": "multi", "sample": "rslice", "dlogz": 0.5}


@pytest.mark.slow
def test_sampler_recovers_a_short_injection(short, tmp_path):
    """Every parameter's injection lies inside its 90% interval."""
    like, post = short
    res, info = run(post, SETTINGS, str(tmp_path / "ck.pkl"), seed=3)
    summ = summary(equal_weight(res, seed=3), post.names, like.theta_expected)
    outside = [k for k, v in summ.items() if not v["truth_in_90"]]
    assert not outside, summ
    assert info["n_likelihood_calls"] > 1000 and np.isfinite(res["logz"][-1])


def test_same_seed_same_samples(short, tmp_path):
    """Two runs with the same seed (capped at 3000 calls) give identical samples."""
    _, post = short
    settings = dict(SETTINGS, maxcall=3000)
    a, _ = run(post, settings, str(tmp_path / "a.pkl"), seed=5)
    b, _ = run(post, settings, str(tmp_path / "b.pkl"), seed=5)
    c, _ = run(post, settings, str(tmp_path / "c.pkl"), seed=6)
    assert np.array_equal(a["samples"], b["samples"])
    assert not np.array_equal(a["samples"][-50:], c["samples"][-50:])


def test_prior_without_fisher_sigma_names_the_key():
    theta = np.zeros(12)
    sigma = np.ones(12)
    sigma[10] = np.nan
    with pytest.raises(ValueError, match="sampler.priors.A"):
        prior_bounds(theta, sigma, {})
    lo, hi = prior_bounds(theta, sigma, {"A": [-1.0, 1.0], "cos_theta_S": {"width_sigma": 5}})
    assert (lo[10], hi[10]) == (-1.0, 1.0) and (lo[6], hi[6]) == (-1.0, 1.0)


@pytest.mark.slow
def test_killed_posterior_job_resumes_from_checkpoint(tmp_path):
    """Interrupt the posterior rule once its checkpoint exists, rerun the workflow: the log
    says it resumed, and the samples equal those of an uninterrupted run with the same seed."""
    from test_workflow import SNAKEMAKE, _copy_workflow

    target = "results/short_powerlaw/posterior.nc"
    args = SNAKEMAKE + [target, "--cores", "1", "--configfile", "config/resume.yaml"]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    # stop on dlogz, not on the test config's call cap (which counts calls since the resume)
    cfg = yaml.safe_load((ROOT / "config/test.yaml").read_text())
    del cfg["sampler"]["maxcall"]
    cfg["sampler"].update(nlive=40, dlogz=2.0, checkpoint_every=1)
    for name in ("ref", "work"):
        (tmp_path / name).mkdir()
        _copy_workflow(tmp_path / name)
        (tmp_path / name / "config/resume.yaml").write_text(yaml.safe_dump(cfg))
    ref = tmp_path / "ref"
    subprocess.run(args, cwd=ref, check=True, capture_output=True, env=env)
    work = tmp_path / "work"
    checkpoint = work / "checkpoints/short_powerlaw/posterior.pkl"
    proc = subprocess.Popen(args, cwd=work, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env=env, start_new_session=True)
    deadline = time.time() + 600
    while not checkpoint.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.2)
    assert checkpoint.exists(), "the job ended before writing a checkpoint"
    time.sleep(0.5)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (work / target).exists()
    # a killed snakemake leaves its lock behind, as after a crash or a cluster time-out
    subprocess.run(args + ["--unlock"], cwd=work, check=True, capture_output=True, env=env)
    subprocess.run(SNAKEMAKE + ["--rerun-incomplete"] + args[len(SNAKEMAKE):], cwd=work, check=True, capture_output=True,
                   env=env)
    assert "resuming from checkpoint" in (work / "logs/posterior/"
                                          "short_powerlaw_posterior.log").read_text()
    assert not checkpoint.exists()
    with xr.open_dataset(ref / target) as a, xr.open_dataset(work / target) as b:
        assert b.attrs["resumed"] == 1 and a.attrs["resumed"] == 0
        assert np.array_equal(a["raw_samples"].values, b["raw_samples"].values)
        assert np.array_equal(a["samples"].values, b["samples"].values)
