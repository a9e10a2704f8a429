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
    # likelihood, inference and paper products
    for name in ("likelihood_accuracy", "inference"):
        rows = (work / f"results/checks/{name}.csv").read_text().splitlines()
        assert len(rows) == 4, rows
    with xr.open_dataset(work / "results/short_powerlaw/posterior.nc") as ds:
        assert ds.sizes["parameter"] == 12 and ds["samples"].attrs["units"]
        assert list(ds["parameter_units"].values[:2]) == ["ln(Msun)", "ln(Msun)"]
        for key in ("logz", "logzerr", "n_likelihood_calls", "wall_time_s", "summary",
                    "sampler_settings", "git_commit"):
            assert key in ds.attrs
    with xr.open_dataset(work / "results/short_powerlaw/posterior_vacuum.nc") as ds:
        assert ds.sizes["parameter"] == 10
    with xr.open_dataset(work / "results/short_powerlaw/residual.nc") as ds:
        assert ds.attrs["snr_residual_torque"] >= 0 and ds["residual_I_torque"].attrs["units"]
    assert (work / "results/paper/figures/corner_intrinsic_short_table.png").exists()
    assert (work / "results/paper/figures/corner_overlay.png").exists()
    assert (work / "results/paper/figures/residuals.png").exists()
    assert "SURROGATE" in (work / "results/paper/claims.md").read_text()
    assert not (work / "checkpoints/short_powerlaw/posterior.pkl").exists()
    assert (work / "results/paper/index.md").exists()
    assert "\\begin{tabular}" in (work / "results/paper/table1.tex").read_text()
    with xr.open_dataset(work / "results/short_powerlaw/disk_constant_mach.nc") as ds:
        assert ds.attrs["f_Edd_paper"] == 287.0 and "f_Edd_definition" in ds.attrs

    # the report and the rule graph of the test config
    test_cfg = ["--configfile", "config/test.yaml"]
    res = _run(["--report", "results/report.html"] + test_cfg, work)
    assert res.returncode == 0, res.stdout + res.stderr
    assert (work / "results/report.html").stat().st_size > 100_000
    res = _run(["--rulegraph"] + test_cfg, work)
    assert res.returncode == 0 and "digraph" in res.stdout and "posterior" in res.stdout

    # complete: nothing to do; a change to one case reruns that case's jobs only
    res = _run(["-n", "--cores", "2"] + test_cfg, work)
    assert res.returncode == 0 and "Nothing to be done" in res.stdout + res.stderr
    cfg = yaml.safe_load((work / "config/test.yaml").read_text())
    cfg["cases"]["short_type_II"]["Phi0"] = 1.0
    # key order kept: Snakemake compares params (dicts here) including their order
    (work / "config/changed.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    res = _run(["-n", "--cores", "2", "--configfile", "config/changed.yaml"], work)
    planned = [line for line in (res.stdout + res.stderr).splitlines()
               if line.strip().startswith("wildcards:")]
    assert planned and all("short_type_II" in line for line in planned), planned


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


def test_adding_a_case_adds_all_its_jobs(tmp_path):
    """A new case in a copy of the test config gets every per-case job of the DAG."""
    work = _copy_workflow(tmp_path)
    cfg = yaml.safe_load((work / "config/test.yaml").read_text())
    cfg["cases"]["short_new"] = dict(cfg["cases"]["short_powerlaw"], r0=6.5)
    (work / "config/added.yaml").write_text(yaml.safe_dump(cfg))
    res = _run(["-n", "--cores", "2", "--configfile", "config/added.yaml"], work)
    assert res.returncode == 0, res.stderr
    out = res.stdout + res.stderr
    for path in ("injection/trajectory.nc", "vacuum/trajectory.nc", "injection/waveform.nc",
                 "fisher.nc", "likelihood_check.nc", "posterior.nc", "posterior_vacuum.nc",
                 "residual.nc"):
        assert f"results/short_new/{path}" in out, path
    assert "results/paper/figures/corner_intrinsic_short_new.pdf" in out


def test_slurm_profile_builds_the_dag(tmp_path):
    """`snakemake --profile profiles/slurm -n`: the executor plugin is installed; no cluster."""
    work = _copy_workflow(tmp_path)
    shutil.copytree(ROOT / "profiles", work / "profiles")
    res = _run(["--profile", "profiles/slurm", "-n"], work)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "posterior" in res.stdout + res.stderr
