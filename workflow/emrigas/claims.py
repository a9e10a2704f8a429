"""The paper's quantitative claims judged against the regenerated values.

Each claim of ``resources/paper/claims.yaml`` has a ``kind``; ``judge`` returns the
regenerated value, the verdict (``agree``, ``disagree``, ``not judged``: a posterior that
still touches its box is never used for a verdict, nor are the A and n of one whose n interval
the n-profile check flags, nor its disk inversion, nor any of its parameters where that check
finds the box cutting the ridge) and the reason, computed from the facts
(``Facts``: plain dictionaries read from ``results/`` by ``workflow/scripts/write_claims.py``).
The criterion of each kind is stated once, in ``CRITERIA``.
"""

import json
from dataclasses import dataclass, field
from fractions import Fraction

CRITERIA = {
    "distance": "|D_L / D_L,paper - 1| <= tolerance",
    "plunge": "the vacuum inspiral from r0 plunges by T_obs, within what rounding r0 to the "
              "paper's digits changes: t_plunge(r0 - d) <= T_obs, d = half a unit of the last digit",
    "amplitude": "|A_expected / A_paper - 1| <= tolerance",
    "vacuum_unbiased": "every vacuum parameter's injected value inside its 90% interval "
                       "(torque-model posterior)",
    "torque_expected": "expected A and n inside their central interval of the stated level "
                       "(68% for '1 sigma', 90% otherwise)",
    "n_within_2sigma": "n = 4 inside the 95% interval of n",
    "torque_overlay": "90% intervals of A and n overlap",
    "similar_size": "posterior sd of each intrinsic parameter within a factor 2",
    "torque_zero": "A = 0 inside the 90% interval of A",
    "residual": "best-fit residual SNR <= 1.5 (the paper's '<~ 1')",
    "disk_bias": "the truth outside the 95% highest-density region of the (alpha, f_Edd) "
                 "posterior (constant Mach), and further out for constant opacity",
    "disk_slope": "the constant-opacity slope derived from the model's profiles equals the paper's",
    "disk_combination": "the combination the model's A measures equals the paper's",
    "f_edd": "|f_Edd / f_Edd,paper - 1| <= tolerance",
}


@dataclass
class Facts:
    """The regenerated values a claim may need, keyed by case (and model)."""

    distances: dict = field(default_factory=dict)  # case -> {D_L_Gpc, by_noise: {...}}
    plunge: dict = field(default_factory=dict)  # case -> {t_over_T, t_over_T_lo, ...}
    tables: dict = field(default_factory=dict)  # case -> {A_expected, n_fit}
    posteriors: dict = field(default_factory=dict)  # (case, model) -> {summary, sd, contained}
    inference: dict = field(default_factory=dict)  # case -> inference.csv torque row
    fits: dict = field(default_factory=dict)  # (case, model) -> {lnL, snr_residual}
    residuals: dict = field(default_factory=dict)  # case -> residual SNR of the torque model
    disks: dict = field(default_factory=dict)  # (case, model) -> disk_{model}.nc attributes
    n_profiles: dict = field(default_factory=dict)  # case -> n_profile.csv row


def _interval(s, level):
    lo, hi = {68: ("q16", "q84"), 90: ("q05", "q95"), 95: ("q025", "q975")}[level]
    return s[lo], s[hi]


def _fmt(s, level=90):
    lo, hi = _interval(s, level)
    return f"{s['median']:.3g} [{lo:.3g}, {hi:.3g}]"


def _posterior(facts, case, model="torque"):
    post = facts.posteriors.get((case, model))
    if post is None:
        return None, "not run", "case not in the config"
    if not post["contained"]:
        return None, "not judged", (f"the {model} posterior still touches its box "
                                    f"({post.get('touching', '')}); no verdict is drawn from it")
    return post, None, None


def _n_profile_flag(facts, case):
    """The reason the n-profile check gives against the case's A and n intervals, or None:
    the profile's maximiser lies outside the posterior's box where ln L is near its maximum
    (the box cuts the ridge), or the likelihood stays near its maximum far outside the
    sampler's n interval; either way neither the A nor the n interval is the likelihood's (A
    moves with n along the ridge)."""
    check = facts.n_profiles.get(case)
    if not (check and check["flagged"]):
        return None
    reasons = []
    if check["box_cut"]:
        reasons.append(f"the sampler's box cuts the likelihood's ridge: at fixed n the best "
                       f"fit of the other parameters lies outside the box at {check['box_cut']}")
    if check["beyond_interval"]:
        near = f"within {check['margin']:.3g} of its maximum" + (
            "" if check["margin"] == check["within"] else
            f" ({check['within']:g} less twice the fast ln L's error at the exact checks)")
        reasons.append(f"the sampler's n interval [{check['q05']:.2f}, {check['q95']:.2f}] "
                       f"(90%) is not the likelihood's: fitting the other parameters at fixed "
                       f"n, ln L stays {near} over n in [{check['near_lo']:.2f}, "
                       f"{check['near_hi']:.2f}]")
    return "; ".join(reasons) + " (results/checks/n_profile.csv)"


def _box_cut(facts, case):
    """The n-profile check's reason when the torque posterior's box cuts the ridge, or None."""
    check = facts.n_profiles.get(case)
    return _n_profile_flag(facts, case) if check and check["box_cut"] else None


def _torque_posterior(facts, case):
    """``_posterior``, and not judged when the n-profile check flags the case."""
    post, verdict, reason = _posterior(facts, case)
    flag = _n_profile_flag(facts, case) if post is not None else None
    if flag:
        return None, "not judged", flag
    return post, verdict, reason


def judge(claim, facts):
    """(regenerated value, verdict, reason) of one claim (``claims.yaml`` entry)."""
    kind, case = claim["kind"], claim.get("case")
    handler = _JUDGES[kind]
    return handler(claim, facts, case)


def _distance(c, facts, case):
    d = facts.distances.get(case)
    if d is None:
        return "", "not run", "case not in the config"
    ratio = d["D_L_Gpc"] / c["paper"]
    ok = abs(ratio - 1) <= c["tolerance"]
    options = ", ".join(f"{k} {v:.3f}" for k, v in d["by_noise"].items())
    close = [k for k, v in d["by_noise"].items() if abs(v / c["paper"] - 1) <= c["tolerance"]]
    reason = (f"D_L for each noise option (Gpc): {options}; "
              + (f"within {c['tolerance']:.0%} of the paper's: {', '.join(close)}" if close
                 else "none is within the tolerance, so no single consistent noise choice "
                      "among those Table I implies gives the paper's value"))
    return f"{d['D_L_Gpc']:.3f} Gpc ({ratio:.2f} x paper)", _v(ok), reason


def _plunge(c, facts, case):
    p = facts.plunge.get(case)
    if p is None:
        return "", "not run", "case not in the config"
    ok = p["plunged"] and p["t_over_T_lo"] <= 1.0
    reason = (f"t_plunge / T_obs = {p['t_over_T']:.5f}; r0 rounded to the paper's digits (+-{p['r0_half_digit']:g}) "
              f"moves it over [{p['t_over_T_lo']:.5f}, {p['t_over_T_hi']:.5f}]; the injection "
              + ("plunges" if p["injection_plunged"] else
                 f"(with its disk torque) does not plunge by T_obs: it ends at r = "
                 f"{p['injection_r_end']:.3f} M1"))
    return f"vacuum plunge at {p['t_over_T']:.5f} T_obs", _v(ok), reason


def _amplitude(c, facts, case):
    t = facts.tables.get(case)
    if t is None:
        return "", "not run", "case not in the config"
    ratio = t["A_expected"] / c["paper"]
    return (f"A_expected = {t['A_expected']:.3g}", _v(abs(ratio - 1) <= c["tolerance"]),
            f"{ratio:.3f} x the paper's; A_I x <ratio> of the table")


def _vacuum_unbiased(c, facts, case):
    post, verdict, reason = _posterior(facts, case)
    if post is None:
        return "", verdict, reason
    cut = _box_cut(facts, case)
    if cut:  # the whole posterior is the box's, not only its A and n
        return "", "not judged", cut
    s = post["summary"]
    outside = {p: (s[p]["median"] - s[p]["truth"]) / post["sd"][p] for p in s
               if p not in ("A", "n") and not s[p]["truth_in_90"]}
    text = ", ".join(f"{p} ({v:+.1f} sd)" for p, v in outside.items()) or "none"
    reason = f"outside their 90% interval: {text}"
    if case == "case3" and any(p in outside for p in ("cos_theta_K", "phi_K")):
        reason += ("; theta_K = 0.04 rad puts the spin 2.3 deg from the ecliptic pole, where "
                   "phi_K enters only through sin theta_K ~ 0.04: the pair is nearly degenerate")
    if outside and len(outside) <= 2:
        reason += f" ({len(outside)} of 10: at 90% each, 1 is expected to fall outside)"
    return f"{len(outside)} of 10 outside", _v(not outside), reason


def _torque_expected(c, facts, case):
    post, verdict, reason = _torque_posterior(facts, case)
    if post is None:
        return "", verdict, reason
    level = c.get("level", 90)
    s = post["summary"]
    inside = {p: _interval(s[p], level)[0] <= s[p]["truth"] <= _interval(s[p], level)[1]
              for p in ("A", "n")}
    text = (f"A = {_fmt(s['A'], level)} (expected {s['A']['truth']:.3g}); "
            f"n = {_fmt(s['n'], level)} (expected {s['n']['truth']:.3g}); {level}% intervals")
    reason = f"judged at {level}% ({'1 sigma' if level == 68 else 'as stated'})"
    table = facts.tables.get(case)
    if table and not inside["n"]:
        n_fit = table["n_fit"]
        lo, hi = _interval(s["n"], level)
        reason += (f"; n misses 4 but contains the table's own power-law slope n_fit = "
                   f"{n_fit:.2f}: the posterior recovers what was injected" if lo <= n_fit <= hi
                   else f"; the table's own power-law slope is n_fit = {n_fit:.2f}")
    return text, _v(all(inside.values())), reason


def _n_within_2sigma(c, facts, case):
    post, verdict, reason = _torque_posterior(facts, case)
    if post is None:
        return "", verdict, reason
    s = post["summary"]["n"]
    ok = s["q025"] <= s["truth"] <= s["q975"]
    dev = (s["median"] - s["truth"]) / post["sd"]["n"]
    return (f"n = {_fmt(s, 95)} (95%)", _v(ok),
            f"median - 4 = {dev:+.1f} posterior sd")


def _torque_overlay(c, facts, case):
    a, verdict, reason = _torque_posterior(facts, case)
    b, verdict_b, reason_b = _torque_posterior(facts, c["other"])
    if a is None or b is None:
        return "", verdict or verdict_b, reason or reason_b
    sa, sb = a["summary"], b["summary"]
    overlap = all(sa[p]["q05"] <= sb[p]["q95"] and sb[p]["q05"] <= sa[p]["q95"] for p in ("A", "n"))
    text = "; ".join(f"{p}: {_fmt(sa[p])} vs {_fmt(sb[p])}" for p in ("A", "n"))
    return text, _v(overlap), f"{case} against {c['other']} (90% intervals)"


def _similar_size(c, facts, case):
    a, verdict, reason = _torque_posterior(facts, case)
    b, verdict_b, reason_b = _torque_posterior(facts, c["other"])
    if a is None or b is None:
        return "", verdict or verdict_b, reason or reason_b
    ratios = {p: a["sd"][p] / b["sd"][p] for p in ("lnM1", "lnM2", "a", "A", "n")}
    ok = all(0.5 <= r <= 2.0 for r in ratios.values())
    text = ", ".join(f"{p} {r:.2f}" for p, r in ratios.items())
    return f"sd ratios {case} / {c['other']}: {text}", _v(ok), "factor 2 either way"


def _torque_zero(c, facts, case):
    post, verdict, reason = _torque_posterior(facts, case)
    if post is None:
        return "", verdict, reason
    s = post["summary"]["A"]
    ok = s["q05"] <= 0.0 <= s["q95"]
    row = facts.inference.get(case, {})
    lnb = row.get("lnB_reference_prior")
    reason = ""
    if lnb is not None:
        gain = facts.fits[(case, "torque")]["lnL"] - facts.fits[(case, "vacuum")]["lnL"]
        occam = gain - lnb
        reason = (f"ln B(torque : vacuum) = {lnb:.2f} for the reference A, n prior "
                  f"(ln area {row['log_volume_A_n_reference']:.2f}); the torque model's best "
                  f"fit is better by ln L {gain:.2f}, so the Occam factor of the A, n prior "
                  f"is about {occam:.2f}: "
                  + ("the data prefer a non-zero A, yet not enough to pay for the prior"
                     if not ok and lnb < 0 else "consistent with the interval"))
    return f"A = {_fmt(s)}", _v(ok), reason


def _residual(c, facts, case):
    snr = facts.residuals.get(case)
    if snr is None:
        return "", "not run", "case not in the config"
    vac = facts.fits.get((case, "vacuum"), {}).get("snr_residual")
    return (f"residual SNR {snr:.2f}", _v(snr <= 1.5 * c["paper"]),
            "exact FFT of the torque model's best-fit residual" +
            (f"; the vacuum model's: {vac:.2f}" if vac is not None else ""))


LEVEL_RESOLUTION = 1e-6  # credible levels closer to 1 than this are "outside all the mass"


def _disk_bias(c, facts, case):
    mach = facts.disks.get((case, "constant_mach"))
    kappa = facts.disks.get((case, "constant_opacity"))
    if mach is None or kappa is None:
        return "", "not run", "case not in disk.cases"
    flag = _n_profile_flag(facts, case)
    if flag:
        return "", "not judged", flag + "; the disk posterior inverts that A, n posterior"
    lm, lk = mach["truth_credible_level"], kappa["truth_credible_level"]
    # levels within round-off of 1 (the truth outside all posterior mass) cannot be ranked
    tie = min(lm, lk) > 1.0 - LEVEL_RESOLUTION
    ok = lm > 0.95 and (lk >= lm or tie)
    reason = (f"the truth lies on the {lm:.3f} (constant Mach) and {lk:.3f} (constant opacity) "
              f"highest-density contour; effective sample sizes {mach['effective_sample_size']:.0f}"
              f" and {kappa['effective_sample_size']:.0f}"
              + ("; both outside all posterior mass, so the amplification is a tie, not resolved"
                 if tie else ""))
    return f"truth at HPD level {lm:.3f} / {lk:.3f}", _v(ok), reason


def _attr_list(value):
    """A list attribute as read back from netCDF (a JSON string) or as built in memory."""
    return json.loads(value) if isinstance(value, str) else list(value)


def _disk_slope(c, facts, case):
    kappa = facts.disks.get((case, "constant_opacity"))
    if kappa is None:
        return "", "not run", "case not in disk.cases"
    n = kappa["n_model"]
    sigma_r, h_r, n_frac = (Fraction(float(x)).limit_denominator(100) for x in (
        _attr_list(kappa["sigma_exponents_M_alpha_f_r"])[-1],
        _attr_list(kappa["H_exponents_M_alpha_f_r"])[-1], n))
    return (f"n = {n:.3f} (paper {c['paper']:.3f})", _v(abs(n - c["paper"]) < 1e-9),
            "n = 9/2 + dln Sigma/dln r - 2 (dln H/dln r - 1) with the model's profiles "
            f"(Sigma ~ r^{sigma_r}, H ~ r^{h_r}): {n_frac}")


def _disk_combination(c, facts, case):
    d = facts.disks.get((case, c["model"]))
    if d is None:
        return "", "not run", "case not in disk.cases"
    k = d["measured_combination_exponent"]
    return (f"Sigma_0 f_Edd^{k:.4f} (paper {c['paper']:.4f})", _v(abs(k - c["paper"]) < 1e-6),
            "eliminating alpha from A ~ alpha^p f^s with Sigma_0 ~ alpha^a f^b (docs/physics.md "
            "section 8); the printed Eqs. 12-13 would give -2/5")


def _f_edd(c, facts, case):
    d = facts.disks.get((case, "constant_mach"))
    if d is None:
        return "", "not run", "case not in disk.cases"
    f = d["f_Edd_true"]
    return (f"f_Edd = {f:.3g}", _v(abs(f / c["paper"] - 1) <= c["tolerance"]),
            f"the paper's {c['paper']:g} is {c['paper'] / f:.1f} x this value (f_0.1 = f_Edd / "
            "0.1 from Eq. 10 with case 1's Sigma_0, alpha); a factor 1/eps^2 = 100 would give "
            f"{100 * f:.0f}")


def _v(ok):
    return "agree" if ok else "disagree"


_JUDGES = {"distance": _distance, "plunge": _plunge, "amplitude": _amplitude,
           "vacuum_unbiased": _vacuum_unbiased, "torque_expected": _torque_expected,
           "n_within_2sigma": _n_within_2sigma, "torque_overlay": _torque_overlay,
           "similar_size": _similar_size, "torque_zero": _torque_zero, "residual": _residual,
           "disk_bias": _disk_bias, "disk_slope": _disk_slope,
           "disk_combination": _disk_combination, "f_edd": _f_edd}


def judged(claims, facts):
    """[(claim, value, verdict, reason)] for every claim."""
    return [(c, *judge(c, facts)) for c in claims]


def _preamble(surrogate):
    text = ("Generated by workflow/scripts/write_claims.py from results/; the statements are "
            "in resources/paper/claims.yaml, the criteria below.")
    note = (f"Cases {', '.join(surrogate)} inject SURROGATE torque series (the simulations' "
            "series are not public): claims about them test the pipeline on stand-ins, not "
            "the paper's data." if surrogate else "")
    return text, note


def claims_markdown(rows, surrogate=()):
    """results/paper/claims.md from ``judged`` rows."""
    text, note = _preamble(surrogate)
    lines = ["# The paper's claims next to this workflow's regenerated values", "", text, ""]
    if note:
        lines += [f"**{note}**", ""]
    lines += ["| claim (paper) | case | regenerated | verdict | reason |",
              "| --- | --- | --- | --- | --- |"]
    counts = {}
    for c, value, verdict, reason in rows:
        counts[verdict] = counts.get(verdict, 0) + 1
        shown = verdict if verdict != "disagree" else "**disagree**"
        lines.append(f"| {c['where']} | {c.get('case', '')} | {value} | {shown} | {reason} |")
    lines += ["", "Verdicts: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())), "",
              "The paper's analyses are noise-free. Whether a bias of A or n exceeds what "
              "detector noise alone moves the posteriors by is the companion table "
              "`results/noise/bias.md` (opt-in: `snakemake --cores 2 noise_study`).", "",
              "## Criteria", ""]
    kinds = {c["kind"] for c, *_ in rows}
    lines += [f"- **{k}**: {v}" for k, v in CRITERIA.items() if k in kinds]
    return "\n".join(lines) + "\n"


def claims_html(rows, surrogate=()):
    """The same table as a self-contained HTML page (for the Snakemake report)."""
    from html import escape

    text, note = _preamble(surrogate)
    out = ["<html><head><meta charset='utf-8'><title>Claims</title><style>"
           "body{font-family:sans-serif;font-size:13px} td,th{border:1px solid #bbb;"
           "padding:3px 6px;vertical-align:top} table{border-collapse:collapse}"
           ".disagree{color:#b00;font-weight:bold}</style></head><body>",
           "<h2>The paper's claims next to the regenerated values</h2>", f"<p>{escape(text)}</p>"]
    if note:
        out.append(f"<p><b>{escape(note)}</b></p>")
    out.append("<table><tr><th>claim (paper)</th><th>case</th><th>regenerated</th>"
               "<th>verdict</th><th>reason</th></tr>")
    for c, value, verdict, reason in rows:
        out.append(f"<tr><td>{escape(c['where'])}</td><td>{escape(c.get('case', ''))}</td>"
                   f"<td>{escape(value)}</td><td class='{verdict.replace(' ', '_')}'>"
                   f"{escape(verdict)}</td><td>{escape(reason)}</td></tr>")
    out.append("</table><h3>Criteria</h3><ul>")
    kinds = {c["kind"] for c, *_ in rows}
    out += [f"<li><b>{k}</b>: {escape(v)}</li>" for k, v in CRITERIA.items() if k in kinds]
    out.append("</ul></body></html>")
    return "\n".join(out) + "\n"
