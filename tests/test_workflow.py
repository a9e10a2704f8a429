"""The Snakemake DAG: lint, dry runs, the rule graph's edges, a whole-DAG smoke run on the
test config, what each edit of the config or the package reruns, and bad input stopping the
workflow before any job."""

import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
import yaml

from conftest import ROOT
from emrigas.numerics import pinned_environment

SNAKEMAKE = [sys.executable, "-m", "snakemake"]
TEST_CFG = ["--configfile", "config/test.yaml"]


def _copy_workflow(dest):
    for item in ("Snakefile", "workflow", "config", "resources", "profiles"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dest / item,
                                                          **({"ignore": shutil.ignore_patterns(
                                                              "__pycache__")} if src.is_dir() else {}))
    return dest


def _run(args, cwd, check=False, env=None):
    env = dict(os.environ, PYTHONUNBUFFERED="1", **(env or {}))
    res = subprocess.run(SNAKEMAKE + args, cwd=cwd, capture_output=True, text=True, env=env)
    if check:
        assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return res


def planned_jobs(output):
    """{(rule, wildcards)} of the jobs a dry run plans (``rule x:`` blocks)."""
    jobs, rule = set(), None
    for line in output.splitlines():
        m = re.match(r"^(?:local)?rule (\w+):", line.strip())
        if m:
            if rule is not None:
                jobs.add((rule, ""))
            rule = m.group(1)
        elif rule is not None and line.strip().startswith("wildcards:"):
            jobs.add((rule, line.split("wildcards:")[1].strip()))
            rule = None
        elif rule is not None and line.strip().startswith("jobid:"):
            continue
        elif rule is not None and not line.startswith(" ") and line.strip() == "":
            jobs.add((rule, ""))
            rule = None
    if rule is not None:
        jobs.add((rule, ""))
    return jobs


def plan(work, config="config/test.yaml"):
    res = _run(["-n", "--cores", "2", "--configfile", config], work, check=True)
    return planned_jobs(res.stdout + res.stderr)


def test_lint_clean():
    res = _run(["--lint"], ROOT)
    assert res.returncode == 0, res.stdout + res.stderr


def test_default_dag_dry_run(tmp_path):
    """`snakemake -n` on the paper config plans both models' fits and posteriors per case,
    and never the flux table (it is committed)."""
    jobs = plan(_copy_workflow(tmp_path), "config/config.yaml")
    for case in ("case1", "case2", "case3", "case2_analytic"):
        for model in ("torque", "vacuum"):
            assert ("posterior", f"case={case}, model={model}") in jobs
            assert ("fit", f"case={case}, model={model}") in jobs
    assert not any(rule == "flux_table" for rule, _ in jobs)


# The rule graph a reviewer audits (README "Auditing the DAG"): an edge that disappears, such
# as a rule recomputing the injection instead of reading trajectory.nc, fails this test.
EDGES = {
    ("surrogate_torque_table", "preprocess_torques"),
    ("preprocess_torques", "injection_trajectory"), ("preprocess_torques", "fit"),
    ("preprocess_torques", "plot_torques"), ("preprocess_torques", "claims"),
    ("injection_trajectory", "distance"), ("injection_trajectory", "injection_waveform"),
    ("injection_trajectory", "fit"), ("injection_trajectory", "posterior"),
    ("injection_trajectory", "likelihood_check"), ("injection_trajectory", "residual"),
    ("distance", "injection_waveform"), ("distance", "fit"), ("distance", "posterior"),
    ("distance", "likelihood_check"), ("distance", "residual"), ("distance", "distances"),
    ("fit", "posterior"), ("fit", "likelihood_check"), ("fit", "residual"),
    ("fit", "inference_summary"),
    ("posterior", "inference_summary"), ("posterior", "residual"), ("posterior", "plot_corners"),
    ("posterior", "disk_inversion"), ("posterior", "claims"),
    ("vacuum_trajectory", "vacuum_plunge"), ("vacuum_plunge", "claims"),
    ("likelihood_check", "likelihood_accuracy"), ("residual", "plot_residuals"),
    ("residual", "claims"), ("disk_inversion", "plot_disk"), ("disk_inversion", "claims"),
    ("distances", "claims"), ("distances", "table1"), ("inference_summary", "claims"),
    ("claims", "paper_index"), ("table1", "paper_index"), ("plot_corners", "paper_index"),
    ("plot_residuals", "paper_index"), ("plot_torques", "paper_index"),
    ("plot_disk", "paper_index"), ("likelihood_accuracy", "paper_index"),
    ("distances", "paper_index"), ("inference_summary", "paper_index"),
    ("vacuum_plunge", "paper_index"), ("injection_trajectory", "vacuum_plunge"),
    ("posterior", "n_profile"), ("fit", "n_profile"), ("injection_trajectory", "n_profile"),
    ("distance", "n_profile"), ("n_profile", "n_profiles"), ("n_profiles", "claims"),
    ("n_profiles", "paper_index"), ("n_profile", "plot_n_profiles"),
    ("plot_n_profiles", "paper_index"), ("n_profile", "plot_corners"),
}


def rulegraph_edges(dot):
    labels = dict(re.findall(r'^\s*(\d+)\[label = "(\w+)"', dot, flags=re.M))
    return {(labels[a], labels[b]) for a, b in re.findall(r"^\s*(\d+) -> (\d+)", dot, flags=re.M)}


def test_rule_graph_edges(tmp_path):
    """The paper config's rule graph has exactly the edges listed here (besides `all`)."""
    res = _run(["--rulegraph"], _copy_workflow(tmp_path), check=True)
    edges = {e for e in rulegraph_edges(res.stdout) if e[1] != "all"}
    assert edges == EDGES, {"missing": EDGES - edges, "unexpected": edges - EDGES}


@pytest.fixture(scope="module")
def test_dag(tmp_path_factory):
    """The whole DAG of config/test.yaml, run once in a copy of the workflow, in an
    environment that asks OpenBLAS for another kernel than this CPU's (as another CPU's
    autodetection would): the Snakefile's pins must override it."""
    work = _copy_workflow(tmp_path_factory.mktemp("dag"))
    _run(["--cores", "2"] + TEST_CFG, work, check=True,
         env={"OPENBLAS_CORETYPE": "Sandybridge"})
    return work


@pytest.mark.slow
def test_test_config_dag_runs_end_to_end(test_dag):
    """The whole DAG of config/test.yaml runs; products carry units and provenance, their jobs
    ran with the kernel pins (where this CPU runs the pinned kernel: the environment asked for
    another), and a complete run has nothing left to do."""
    work = test_dag
    pinned = bool(pinned_environment())
    for case in ("short_table", "short_powerlaw", "short_type_II"):
        for kind in ("injection", "vacuum"):
            with xr.open_dataset(work / f"results/{case}/{kind}/trajectory.nc") as ds:
                for name in ds.variables:
                    assert "units" in ds[name].attrs, name
                assert {"git_commit", "config_json", "library_versions"} <= set(ds.attrs)
                numerics = json.loads(ds.attrs["numerics"])
                assert numerics["pinned"] is pinned
                assert numerics["OPENBLAS_CORETYPE"] == ("Haswell" if pinned else "Sandybridge")
    with xr.open_dataset(work / "results/short_powerlaw/posterior_torque.nc") as ds:
        assert list(ds["parameter_units"].values[:2]) == ["ln(Msun)", "ln(Msun)"]
    with xr.open_dataset(work / "results/short_powerlaw/n_profile.nc") as ds:
        # the walk reached past its start, and the exact FFT ln L confirms its points
        assert ds.sizes["n"] >= 3 and ds.attrs["exact_minus_fast_max"] < 0.1
    assert not any((work / "checkpoints").rglob("*.pkl"))
    res = _run(["-n", "--cores", "2"] + TEST_CFG, work, check=True)
    assert "Nothing to be done" in res.stdout + res.stderr


@pytest.mark.slow
def test_report_builds_clean_and_shows_figures_with_captions(test_dag):
    """`snakemake --report` on the finished test DAG: no docutils system message (an undefined
    substitution in a caption renders one) and, in headless Chromium, the report opened on a
    figure shows that figure's image and its caption (a caption not attached to its product, or
    a report whose script fails, renders neither). The screenshot is left in the work copy,
    results/report_corner_overlay.png, for a reader to look at."""
    import importlib.util

    work = test_dag
    _run(["--report", "results/report.html"] + TEST_CFG, work, check=True)
    html = (work / "results/report.html").read_text()
    assert "system-message" not in html and "System Message" not in html
    spec = importlib.util.spec_from_file_location("screenshot", ROOT / "tests/report/screenshot.py")
    shot = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(shot)
    if shot.chromium() is None:
        pytest.skip("Chromium not installed (apt-get install chromium)")
    caption = (ROOT / "workflow/report/overlay.rst").read_text().split()[:6]
    dom = shot.render(work / "results/report.html", work / "results/report_corner_overlay.png",
                      result="results/paper/figures/corner_overlay.png")
    assert " ".join(caption) in " ".join(dom.split())
    assert 'src="data:image/png;charset=utf8;filename=corner_overlay.png;base64,' in dom


def _edited_config(work, edit, name="edited.yaml"):
    cfg = yaml.safe_load((work / "config/test.yaml").read_text())
    edit(cfg)
    (work / f"config/{name}").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return f"config/{name}"


AGGREGATES = {"vacuum_plunge", "distances", "inference_summary", "likelihood_accuracy",
              "n_profiles", "plot_n_profiles", "plot_torques", "plot_corners", "plot_residuals", "claims", "table1",
              "paper_index", "all"}


@pytest.mark.slow
def test_edits_rerun_exactly_what_reads_them(test_dag):
    """Edit one value at a time and compare the planned jobs: an operational value reruns
    nothing (a rule taking a whole config section as params would rerun), a sampler setting
    reruns the posteriors and what follows and nothing upstream, one case's value reruns
    that case's jobs and the summaries only."""
    work = test_dag

    def set_checkpoint(cfg):
        cfg["sampler"]["checkpoint_every"] = 30

    def add_workers(cfg):
        cfg["flux"]["grid"] = {"workers": 1}

    for edit in (set_checkpoint, add_workers):
        assert plan(work, _edited_config(work, edit)) == set(), edit.__name__

    def nlive(cfg):
        cfg["sampler"]["nlive"] = 70

    jobs = plan(work, _edited_config(work, nlive))
    rules = {r for r, _ in jobs}
    assert {("posterior", f"case={c}, model={m}") for c in ("short_table", "short_powerlaw",
                                                          "short_type_II")
            for m in ("torque", "vacuum")} <= jobs
    assert rules == {"posterior", "inference_summary", "residual", "plot_corners",
                     "plot_residuals", "disk_inversion", "plot_disk", "n_profile", "n_profiles",
                     "plot_n_profiles", "claims", "paper_index", "all"}

    def phi0(cfg):
        cfg["cases"]["short_type_II"]["Phi0"] = 1.0

    jobs = plan(work, _edited_config(work, phi0))
    per_case = {(r, w) for r, w in jobs if "case=" in w}
    assert per_case and all("case=short_type_II" in w for _, w in per_case), per_case
    assert {r for r, w in jobs if "case=" not in w} <= AGGREGATES


@pytest.mark.slow
def test_package_edits_rerun_the_rules_that_run_them(test_dag, tmp_path):
    """An edit to emrigas/waveform.py reruns the rules whose scripts import it (directly or
    through other modules) and what follows; an edit to plotting.py reruns only figures."""
    work = tmp_path / "copy"
    shutil.copytree(test_dag, work, symlinks=True)
    module = work / "workflow/emrigas/plotting.py"
    module.write_text(module.read_text() + "\n# an edit\n")
    rules = {r for r, _ in plan(work)}
    assert rules == {"plot_torques", "plot_corners", "plot_residuals", "plot_disk",
                     "plot_n_profiles", "paper_index", "all"}, rules
    module = work / "workflow/emrigas/waveform.py"
    module.write_text(module.read_text() + "\n# an edit\n")
    rules = {r for r, _ in plan(work)}
    assert {"distance", "injection_waveform", "fit", "posterior", "likelihood_check"} <= rules
    assert not rules & {"injection_trajectory", "vacuum_trajectory", "preprocess_torques",
                        "surrogate_torque_table"}, rules


def test_bad_config_fails_before_any_job(tmp_path):
    """A config error (here NaN from YAML's .nan) stops `snakemake` at DAG construction,
    naming the key; nothing is written."""
    work = _copy_workflow(tmp_path)
    text = (work / "config/test.yaml").read_text().replace("M1: 1.0e+6", "M1: .nan", 1)
    (work / "config/bad.yaml").write_text(text)
    res = _run(["--cores", "2", "--configfile", "config/bad.yaml"], work)
    assert res.returncode != 0
    assert "cases.short_table.M1: nan is not a finite number" in res.stdout + res.stderr
    assert not (work / "results").exists()


def test_adding_a_case_adds_all_its_jobs(tmp_path):
    """A new case in a copy of the test config gets every per-case job of the DAG."""
    work = _copy_workflow(tmp_path)
    cfg = yaml.safe_load((work / "config/test.yaml").read_text())
    cfg["cases"]["short_new"] = dict(cfg["cases"]["short_powerlaw"], r0=6.5)
    (work / "config/added.yaml").write_text(yaml.safe_dump(cfg))
    jobs = plan(work, "config/added.yaml")
    for rule in ("injection_trajectory", "vacuum_trajectory", "distance", "injection_waveform",
                 "likelihood_check", "residual", "n_profile"):
        assert (rule, "case=short_new") in jobs, rule
    for rule in ("fit", "posterior"):
        for model in ("torque", "vacuum"):
            assert (rule, f"case=short_new, model={model}") in jobs


def test_slurm_profile_builds_the_dag(tmp_path):
    """`snakemake --profile profiles/slurm -n`: the executor plugin is installed; no cluster."""
    work = _copy_workflow(tmp_path)
    res = _run(["--profile", "profiles/slurm", "-n"], work)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "posterior" in res.stdout + res.stderr


def _posterior(path):
    with xr.open_dataset(path) as ds:
        return ds["raw_samples"].values, float(ds.attrs["logz"]), ds.attrs["resumed"]


@pytest.mark.slow
def test_interrupted_posterior_resumes_exactly_and_only_its_own_checkpoint(tmp_path):
    """Kill a posterior job once its checkpoint exists. (1) Rerun unchanged: it resumes
    ("resuming from checkpoint") and gives the samples and ln Z of an uninterrupted run with
    the same seed, although the test config's call cap stops it (a cap counted from the
    resume would not). (2) Kill again, change the case's r0 and rerun: the checkpoint is
    another run's, so it is removed ("starting ... fresh") and the posterior equals a fresh
    run's with the new r0, inside its own prior and (that run not capped) with its 99%
    interval of r0 within 0.1 of the new value, clear of the old. (3) Kill again and edit a
    package module the rule runs (a comment: its bytes, not what it computes): the checkpoint
    is another code's, so it is removed and the posterior is again the fresh run's (a digest
    blind to the code would resume it)."""
    import signal
    import time

    target = "results/short_type_II/posterior_torque.nc"
    env = dict(os.environ, PYTHONUNBUFFERED="1")

    def config(r0, maxcall):
        cfg = yaml.safe_load((ROOT / "config/test.yaml").read_text())
        cfg["sampler"].update(checkpoint_every=0.5, maxcall=maxcall, nlive=50)
        cfg["cases"]["short_type_II"]["r0"] = r0
        return cfg

    def setup(name, r0, maxcall):
        work = tmp_path / name
        work.mkdir()
        _copy_workflow(work)
        (work / "config/run.yaml").write_text(yaml.safe_dump(config(r0, maxcall),
                                                             sort_keys=False))
        return work

    args = [target, "--cores", "1", "--configfile", "config/run.yaml"]

    def kill_after_checkpoint(work):
        ck_dir = work / "checkpoints/short_type_II/posterior_torque"
        proc = subprocess.Popen(SNAKEMAKE + args, cwd=work, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, env=env, start_new_session=True)
        deadline = time.time() + 600
        while not list(ck_dir.glob("*.pkl")) and proc.poll() is None and time.time() < deadline:
            time.sleep(0.1)
        assert list(ck_dir.glob("*.pkl")), "the job ended before writing a checkpoint"
        time.sleep(0.1)  # dynesty renames a complete file to *.pkl: it can be resumed now
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        assert not (work / target).exists()
        _run(args + ["--unlock"], work, check=True)

    ref = setup("ref", 8.0, 60000)
    _run(args, ref, check=True)
    work = setup("work", 8.0, 60000)
    kill_after_checkpoint(work)
    _run(args + ["--rerun-incomplete"], work, check=True)
    log = (work / "logs/posterior/short_type_II_torque.log").read_text()
    assert "resuming from checkpoint" in log
    (a, za, ra), (b, zb, rb) = _posterior(ref / target), _posterior(work / target)
    assert rb and not ra
    assert np.array_equal(a, b) and za == zb

    fresh = setup("fresh", 8.2, 400000)
    _run(args, fresh, check=True)
    (work / target).unlink()
    kill_after_checkpoint(work)
    (work / "config/run.yaml").write_text(yaml.safe_dump(config(8.2, 400000), sort_keys=False))
    _run(args + ["--rerun-incomplete"], work, check=True)
    log = (work / "logs/posterior/short_type_II_torque.log").read_text()
    assert "removed stale checkpoint" in log and "starting round 1 fresh" in log
    (c, zc, _), (d, zd, rd) = _posterior(fresh / target), _posterior(work / target)
    assert not rd and np.array_equal(c, d) and zc == zd
    with xr.open_dataset(work / target) as ds:
        assert not ds.attrs["stopped_by_maxcall"]
        r0 = ds["samples"].sel(parameter="r0").values
        assert ds["prior_lower"].sel(parameter="r0") <= 8.2 <= ds["prior_upper"].sel(parameter="r0")
        # the posterior is the new r0's: its 99% interval within 0.1 of 8.2, clear of the old
        # 8.0 (a stale checkpoint's posterior lies at 7.86-7.95). Whether the interval holds
        # 8.2 itself is the sampler's accuracy at the test's 50 live points, not the
        # checkpoint's: at 24deb57 it was [8.201, 8.278] about a best fit at 8.200003
        lo, hi = np.percentile(r0, [0.5, 99.5])
        assert 8.1 < lo and hi < 8.3, (lo, hi)

    (work / target).unlink()
    kill_after_checkpoint(work)
    module = work / "workflow/emrigas/rslice.py"
    module.write_text(module.read_text() + "\n# edited between the kill and the rerun\n")
    _run(args + ["--rerun-incomplete"], work, check=True)
    log = (work / "logs/posterior/short_type_II_torque.log").read_text()
    assert "resuming from checkpoint" not in log
    assert "removed stale checkpoint" in log and "starting round 1 fresh" in log
    e, ze, re_ = _posterior(work / target)
    assert not re_ and np.array_equal(c, e) and zc == ze


@pytest.mark.slow
def test_noise_study_and_coverage_targets_run(test_dag):
    """`snakemake noise_study coverage` on the test config: the noisy realisations have the
    PSD (<n|n>/n_dof within 5 sigma of 1) and heterodyne bins refined for the noise-free
    posterior (a rule not wired to it has no templates), the study's table has A and n rows over both
    seeds with finite spreads, and the P-P products hold one quantile in [0, 1] per injection
    and parameter with KS p-values (a quantile computed from the wrong samples or an injection
    not drawn from the box would leave quantiles pinned at 0 or 1); each injection's slices
    include a sampled node at its true n, and its posterior draws stay in the box (samples
    moved along the ridge past the box's walls must be dropped)."""
    import csv

    work = test_dag
    _run(["noise_study", "coverage", "--cores", "2"] + TEST_CFG, work, check=True)
    for seed in (1, 2):
        with xr.open_dataset(work / f"results/short_powerlaw/noise{seed}/noise_torque.nc") as ds:
            assert abs(ds.attrs["nn_over_n_dof"] - 1) < 5 * ds.attrs["nn_over_n_dof_sigma"]
            # the rule refined the bins for the noise-free posterior's draws, and the plunge
            # of this case is sampled directly
            assert ds.attrs["n_templates"] > 0 and ds.attrs["direct_samples"] > 0
            assert np.isfinite(ds.attrs["predicted_sd"])
    rows = list(csv.DictReader(open(work / "results/noise/bias.csv")))
    assert [r["parameter"] for r in rows] == ["A", "n"]
    assert all(int(r["realisations"]) == 2 and float(r["spread_of_medians"]) > 0 for r in rows)
    with xr.open_dataset(work / "results/coverage/pp.nc") as pp:
        q = pp["truth_quantile"].values
        assert q.shape == (2, 12) and np.all((q >= 0) & (q <= 1))
        assert not np.all((q == 0) | (q == 1))
        assert np.all((pp["ks_pvalue"].values >= 0) & (pp["ks_pvalue"].values <= 1))
        # the ln L rank of each truth among its posterior's, one per injection
        v = pp["truth_lnl_quantile"].values
        assert v.shape == (2,) and np.all((v >= 0) & (v <= 1))
        in_box = pp["truth_in_its_node_box"].values
        lower_bounds = pp["slices_touching"].values + pp["slices_missed"].values
    for index in (0, 1):  # sliced in n: the truth's n is a node, sampled, inside the box
        with xr.open_dataset(work / f"results/coverage/injections/{index}.nc") as inj:
            at_truth = inj["node_n"].values == inj["injection"].sel(parameter="n").values
            assert inj["node_status"].values[at_truth].tolist() == ["sampled"]
            # whether that slice's box held the truth, recorded per node and in pp.nc
            assert inj["node_box_holds_start"].values[at_truth].tolist() == [in_box[index]]
            assert in_box[index] in (0, 1)
            # pp.nc's count of slices whose ln I is a lower bound (touching or missed)
            sampled = inj["node_status"].values == "sampled"
            assert lower_bounds[index] == np.sum(sampled & (inj["node_contained"].values == 0))
            assert np.all((inj["samples"] >= inj["prior_lower"])
                          & (inj["samples"] <= inj["prior_upper"]))
    assert (work / "results/coverage/pp.png").stat().st_size > 10_000
