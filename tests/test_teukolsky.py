"""The pybhpt driver behind the flux table: crash isolation, resume, l-convergence."""

import pytest

from emrigas.teukolsky import compute_points, lobatto_nodes, mode_sum_flux, read_cache


def test_crashed_point_is_isolated_and_build_resumes(tmp_path):
    """A point whose child process fails (a = 1.5 is not a black hole) is retried once and
    reported by name; the good points are cached, and a rerun recomputes nothing."""
    cache = tmp_path / "points.jsonl"
    good = [(0.1, 90.0), (0.2, 95.0)]
    with pytest.raises(RuntimeError, match=r"1\.5"):
        compute_points(good + [(1.5, 90.0)], cache, rel_tol=1e-7, workers=2)
    assert len(read_cache(cache)) == 2
    lines = []
    compute_points(good, cache, rel_tol=1e-7, workers=2, log=lines.append)
    assert lines == ["2 points, 2 cached, 0 to compute"]


def test_l_sum_converges_and_reports_its_tail():
    """The l-sum stops with an estimated relative tail below the tolerance, and tightening the
    tolerance changes the flux by less than the looser tolerance (r = 20, a = 0.5)."""
    loose = mode_sum_flux(0.5, 20.0, rel_tol=1e-6)
    tight = mode_sum_flux(0.5, 20.0, rel_tol=1e-10)
    assert loose["tail_rel"] < 1e-6 and tight["l_max"] > loose["l_max"]
    total = lambda rec: rec["Edot_inf"] + rec["Edot_hor"]  # noqa: E731
    assert abs(total(loose) / total(tight) - 1) < 1e-6


def test_lobatto_nodes_nest():
    """The (2k+1)-node Lobatto grid contains the (k+1)-node one, so a build can be refined."""
    fine = lobatto_nodes(17, 0.0, 0.95)
    assert (lobatto_nodes(9, 0.0, 0.95) == fine[::2]).all()
