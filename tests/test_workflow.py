"""The Snakemake DAG: dry run of the paper config, lint, a whole-DAG smoke run on the test
config, and a bad config stopping the workflow before any job."""

import os
import shutil
import subprocess
import sys

import pytest
import xarray as xr
import yaml

from conftest import ROOT

SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def _copy_workflow(dest):
    for item in ("Snakefile", "workflow", "config", "resources"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dest / item)
    return dest


def _run(args, cwd):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.run(SNAKEMAKE + args, cwd=cwd, capture_output=True, text=True, env=env)


def test_default_dag_dry_run(tmp_path):
    """`snakemake -n` on the paper config plans one injection and one vacuum job per case."""
    res = _run(["-n", "--cores", "2"], _copy_workflow(tmp_path))
    assert res.returncode == 0, res.stderr
    out = res.stdout + res.stderr
    for case in ("case1", "case2", "case3", "case2_analytic"):
        assert f"results/{case}/injection/trajectory.nc" in out
    assert "flux_table" not in out.split("Job stats")[-1].split("Reasons")[0]


def test_lint_clean():
    res = _run(["--lint"], ROOT)
    assert res.returncode == 0, res.stdout + res.stderr


@pytest.mark.slow
def test_test_config_dag_runs_end_to_end(tmp_path):
    """The whole DAG of config/test.yaml runs, and its outputs carry units and provenance."""
    work = _copy_workflow(tmp_path)
    res = _run(["--cores", "2", "--configfile", "config/test.yaml"], work)
    assert res.returncode == 0, res.stdout + res.stderr
    for case in ("short_table", "short_powerlaw", "short_type_II"):
        for kind in ("injection", "vacuum"):
            with xr.open_dataset(work / f"results/{case}/{kind}/trajectory.nc") as ds:
                assert ds["t"].attrs["units"] == "s"
                assert ds["r"].attrs["units"] == "M1"
                assert ds["Phi_phi"].attrs["units"] == "rad"
                for key in ("flux_model", "torque_source", "t_end_s", "plunged", "git_commit",
                            "config_json", "q", "Sigma0"):
                    assert key in ds.attrs
                assert ds.sizes["t"] > 10
    table = (work / "results/checks/vacuum_plunge.csv").read_text().splitlines()
    assert table[0].startswith("case,") and len(table) == 4
    with xr.open_dataset(work / "results/torques/short_table.nc") as ds:
        assert ds.attrs["source"] == "surrogate"
        a_expected = ds.attrs["A_expected"]
    with xr.open_dataset(work / "results/short_powerlaw/injection/trajectory.nc") as ds:
        assert f"A={a_expected:g}" in ds.attrs["torque_model"]
    assert (work / "results/paper/figures/torques.png").stat().st_size > 10_000
    distances = (work / "results/checks/distances.csv").read_text().splitlines()
    assert distances[0].startswith("case,noise_curve") and len(distances) == 4
    with xr.open_dataset(work / "results/short_table/injection/waveform.nc") as ds:
        assert ds["h_I"].attrs["units"] == "1" and ds["t"].attrs["units"] == "s"
        assert ds.attrs["noise_curve"] == "scird" and ds.attrs["dt_s"] == 20.0
        assert ds.attrs["snr_exact"] == pytest.approx(50.0)
        assert ds.attrs["snr"] == pytest.approx(50.0, rel=0.02)
        assert ds.attrs["D_L_Gpc"] > 0
    assert (work / "logs/injection_trajectory/short_powerlaw.log").exists()
    assert (work / "benchmarks/rules/injection_trajectory/short_powerlaw.tsv").exists()


def test_bad_config_fails_before_any_job(tmp_path):
    """A config error stops `snakemake` at DAG construction, naming the key; nothing is written."""
    work = _copy_workflow(tmp_path)
    cfg = yaml.safe_load((work / "config/test.yaml").read_text())
    cfg["cases"]["short_powerlaw"]["q"] = 1.5
    (work / "config/bad.yaml").write_text(yaml.safe_dump(cfg))
    res = _run(["--cores", "2", "--configfile", "config/bad.yaml"], work)
    assert res.returncode != 0
    assert "cases.short_powerlaw.q" in res.stdout + res.stderr
    assert not (work / "results").exists()
