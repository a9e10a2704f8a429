"""Figures of the paper, drawn from the workflow's netCDF products only.

Figure numbers follow the supplied tex: 1 torques, 2 residuals, 3 case-1 corner, 4 case 2
against its analytic twin, 5 case-3 corner, 6 disk inversion, 7-9 the appendix's full corners.
"""

import json
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = {"gw": "tab:blue", "env": "tab:orange", "type_I": "tab:red"}
SURROGATE_NOTE = ("SURROGATE torque series: seeded stand-ins with the statistics the paper "
                  "reports (the Derdzinski et al. 2021 series are not public)")


def save_figure(fig, pdf, png, dpi=130):
    fig.savefig(pdf)
    fig.savefig(png, dpi=dpi)
    plt.close(fig)


def surrogate_caption(datasets):
    """The figure's label when any of its torque series is a surrogate."""
    if any(ds.attrs["source"] == "surrogate" for ds in datasets):
        return SURROGATE_NOTE
    return "Torque series from hydrodynamic simulations"


def uncontained_note(case, posterior):
    """The warning a figure of ``posterior`` (a posterior file) carries when the sampler's
    last round still touched its prior box (attribute ``contained`` = 0): its intervals are
    then set by the box as much as by the likelihood. Empty for a contained posterior."""
    if int(posterior.attrs["contained"]):
        return ""
    bounds = []
    for entry in json.loads(posterior.attrs["touching"]):  # "z9 lower 0.002"
        name, side, share = entry.rsplit(" ", 2)
        bounds.append(f"{name} {side} ({100 * float(share):.1f}% of the mass in its band)")
    return f"{case}: UNCONTAINED, its prior box still touched at " + ", ".join(bounds)


def box_cut_note(case, profile):
    """The warning a figure of a torque posterior carries when its n-profile check
    (``profile``, an n_profile file) found the ridge leaving the posterior's box near the
    maximum of ln L: every marginal is then the box's. Empty where the box holds it."""
    if "box_cut_n" not in profile.attrs:
        return ""
    at = profile.attrs
    return (f"{case}: its BOX CUTS the likelihood's ridge (at n = {at['box_cut_n']:.2f}, "
            f"{at['box_cut_drop']:.2g} below the maximum; n_profile.csv)")


def torque_figure(datasets, names):
    """Paper Fig. 1: per case, top: |GW torque|, |disk torque|, |Type I torque| vs r;
    bottom: |FFT| of disk / Type I torque vs M1 k_r. ``datasets`` are results/torques files."""
    n = len(datasets)
    fig, axes = plt.subplots(2, n, figsize=(4.2 * n, 6.4), squeeze=False,
                             gridspec_kw={"height_ratios": [1.3, 1.0]})
    for j, (ds, name) in enumerate(zip(datasets, names)):
        r = ds["r"].values
        top, bot = axes[0, j], axes[1, j]
        step = max(1, r.size // 4000)  # the plotted line does not need every sample
        top.semilogy(r, np.abs(ds["ldot_gw"].values), color=COLORS["gw"], label="GW")
        top.semilogy(r[::step], np.abs(ds["ldot_env"].values[::step]), color=COLORS["env"],
                     lw=0.6, label=f"disk ({ds.attrs['source']})")
        top.semilogy(r, np.abs(ds["ldot_type_I"].values), ":", color=COLORS["type_I"],
                     label="Type I, Eq. (1)")
        top.set_title(f"{name} ({ds.attrs['source'].upper()})", fontsize=10)
        top.set_xlabel(r"$r/M_1$")
        k, f = ds["k_r"].values[1:], ds["fft_abs"].values[1:]
        bot.loglog(k, f, color=COLORS["env"], lw=0.6)
        bot.set_xlabel(r"$M_1 k_r$")
        bot.text(0.03, 0.05, f"A_expected = {ds.attrs['A_expected']:.2e}", transform=bot.transAxes,
                 fontsize=8)
    axes[0, 0].set_ylabel(r"$|\dot L|$ per unit $M_2$")
    axes[1, 0].set_ylabel("|FFT| of disk / Type I torque")
    axes[0, 0].legend(fontsize=8, loc="upper right")
    fig.suptitle(surrogate_caption(datasets), fontsize=9, color="darkred")
    fig.tight_layout()
    return fig


SYMBOLS = {"lnM1": r"\ln M_1", "lnM2": r"\ln M_2", "a": r"a/M_1", "r0": r"r_0/M_1",
           "Phi0": r"\Phi_{\phi 0}", "D_L": r"D_L\,[\mathrm{Gpc}]", "cos_theta_S": r"\cos\theta_S",
           "phi_S": r"\Phi_S", "cos_theta_K": r"\cos\theta_K", "phi_K": r"\Phi_K", "A": "A",
           "n": "n"}
INTRINSIC = ("lnM1", "lnM2", "a", "A", "n")
ABSOLUTE = ("A", "n")  # shown as values (their expected value marked); the rest as offsets


def _decade(x):
    return int(math.floor(math.log10(x))) if x > 0 else 0


def display_transform(name, samples, truth):
    """(shift, scale, label): the plotted quantity is (x - shift) / scale. A and n are shown
    as values, the others as offsets from the injection, each in a power of ten chosen from
    the posterior's spread, so that no axis needs an offset tick label."""
    spread = float(np.percentile(samples, 95) - np.percentile(samples, 5))
    shift = 0.0 if name in ABSOLUTE else float(truth)
    ref = max(spread, abs(truth) if name in ABSOLUTE else 0.0)
    k = _decade(ref) if name == "A" or name not in ABSOLUTE else 0
    k = 0 if -1 <= k <= 1 else k
    scale = 10.0 ** k
    sym = SYMBOLS[name]
    body = sym if name in ABSOLUTE else rf"\Delta {sym}"
    label = f"${body}$" if k == 0 else rf"${body}\ [10^{{{k}}}]$"
    return shift, scale, label


def _interval_text(x, weights=None):
    """'median +hi -lo' of the 90% interval with two significant digits of its width."""
    q05, q50, q95 = np.percentile(x, [5, 50, 95])
    width = max(q95 - q05, 1e-300)
    digits = max(0, 1 - _decade(width))
    return f"{q50:.{digits}f}$^{{+{q95 - q50:.{digits}f}}}_{{-{q50 - q05:.{digits}f}}}$"


def corner_figure(posteriors, names, parameters=INTRINSIC, title=""):
    """Corner plot of equal-weight samples of one or more posterior files (overlaid), with
    the injection (expected A, n) marked and always inside the axes; paper Figs. 3-5, 7-9.
    Axes are offsets from the injection (A and n: values) in readable powers of ten."""
    import corner

    colors = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
    first = posteriors[0]
    sel = [p for p in parameters if p in list(first["parameter"].values)]
    truth = first["injection"].sel(parameter=sel).values
    base = first["samples"].sel(parameter=sel).values
    transforms = [display_transform(p, base[:, k], truth[k]) for k, p in enumerate(sel)]
    shift = np.array([t[0] for t in transforms])
    scale = np.array([t[1] for t in transforms])
    shown = [(ds["samples"].sel(parameter=sel).values - shift) / scale for ds in posteriors]
    truth_shown = (truth - shift) / scale
    ranges = []
    for k in range(len(sel)):
        lo = min(min(np.percentile(x[:, k], 0.5) for x in shown), truth_shown[k])
        hi = max(max(np.percentile(x[:, k], 99.5) for x in shown), truth_shown[k])
        pad = 0.08 * (hi - lo) if hi > lo else max(1e-12, 1e-6 * abs(lo))
        ranges.append((lo - pad, hi + pad))
    fig = None
    for k, x in enumerate(shown):
        fig = corner.corner(x, fig=fig, labels=[t[2] for t in transforms], color=colors[k],
                            range=ranges, truths=truth_shown, truth_color="k",
                            quantiles=[0.05, 0.5, 0.95], show_titles=False, max_n_ticks=3,
                            labelpad=0.08, label_kwargs={"fontsize": 11},
                            hist_kwargs={"density": True}, plot_datapoints=False,
                            levels=(0.5, 0.9))
    axes = np.array(fig.axes).reshape(len(sel), len(sel))
    for k in range(len(sel)):
        texts = [_interval_text(x[:, k]) for x in shown]
        axes[k, k].set_title("\n".join(texts), fontsize=8)
    for ax in fig.axes:
        ax.tick_params(labelsize=8, labelrotation=0)
        for label in ax.get_xticklabels():
            label.set_rotation(0)
    handles = [plt.Line2D([], [], color=colors[k], label=n) for k, n in enumerate(names)]
    handles.append(plt.Line2D([], [], color="k", label="injection (expected A, n)"))
    if title:
        warn = any(w in title for w in ("SURROGATE", "UNCONTAINED", "BOX CUTS"))
        fig.suptitle(title, fontsize=10, color="darkred" if warn else "k")
    # each title line beyond two takes the height of one from the panels, so that the
    # warnings clear the top panel's interval text
    top = 0.9 - 0.013 * max(title.count("\n") - 1, 0)
    fig.subplots_adjust(bottom=0.12, left=0.12, top=top)
    # in the empty upper triangle of the panels, below the title (above, it covered the end
    # of a long warning line)
    fig.legend(handles=handles, loc="upper right", bbox_to_anchor=(0.97, top), fontsize=9,
               title="90% intervals in titles", title_fontsize=8)
    return fig


def residual_figure(residuals, names, surrogate=()):
    """Paper Fig. 2: channel-I residual of each model's best fit (largest |residual| per time
    bin), with the injection for scale and the residual SNRs in the legend."""
    fig, axes = plt.subplots(len(residuals), 1, figsize=(7.5, 2.3 * len(residuals)),
                             squeeze=False)
    for ax, ds, name in zip(axes[:, 0], residuals, names):
        t = ds["t_bin"].values / 86400.0
        ax.plot(t, ds["peak_I_injection"].values, color="0.8", lw=0.7, label="injection")
        for model, color in (("vacuum", "tab:gray"), ("torque", "tab:blue")):
            ax.plot(t, ds[f"peak_I_{model}"].values, color=color, lw=0.7,
                    label=f"{model} best fit: residual SNR {ds.attrs[f'snr_residual_{model}']:.2f}")
        ax.set_yscale("log")
        ax.set_title(name + (" (SURROGATE torque series)" if name in surrogate else ""),
                     fontsize=9, color="darkred" if name in surrogate else "k")
        ax.set_ylabel(r"$|h_{\rm inj} - h_{\rm best}|_{\rm I}$")
        ax.legend(fontsize=7, loc="lower left")
    axes[-1, 0].set_xlabel("t [days]")
    fig.tight_layout()
    return fig


def _hpd_levels(grid, masses=(0.9, 0.5)):
    """Density levels enclosing the given posterior masses (highest-density regions)."""
    order = np.sort(grid.ravel())[::-1]
    cum = np.cumsum(order) / order.sum()
    return sorted({order[min(np.searchsorted(cum, m), order.size - 1)] for m in masses})


def disk_figure(datasets, case, surrogate=False):
    """Paper Fig. 6: posterior of (alpha, f_Edd) for each disk model on its grid (50% and 90%
    highest-density regions), the case's truth in each model marked."""
    fig, axes = plt.subplots(1, len(datasets), figsize=(4.6 * len(datasets), 4.4), squeeze=False)
    for ax, ds in zip(axes[0], datasets):
        at = ds.attrs
        n_side = int(round(np.sqrt(ds.sizes["cell"])))
        la = ds["log10_alpha"].values.reshape(n_side, n_side)
        lf = ds["log10_f_Edd"].values.reshape(n_side, n_side)
        w = ds["weight"].values.reshape(n_side, n_side)
        ax.set_title(f"{at['model_label']}\nn = {at['n_model']:.2f}, ESS {at['effective_sample_size']:.0f}",
                     fontsize=8)
        ax.set_xlabel(r"$\log_{10} f_{\rm Edd}$")
        ax.set_ylabel(r"$\log_{10}\alpha$")
        if w.sum() > 0:
            levels = _hpd_levels(w)
            ax.contourf(lf, la, w, levels=levels + [w.max() * 1.001],
                        colors=["tab:blue", "navy"][:len(levels)], alpha=0.6)
        ax.plot(np.log10(at["f_Edd_true"]), np.log10(at["alpha_true"]), "k*", ms=12,
                label=f"truth: f_Edd = {at['f_Edd_true']:.3g}\n(HPD level {at['truth_credible_level']:.3f})")
        ax.legend(fontsize=7, loc="lower right")
    title = f"{case}: disk inversion" + ("  (SURROGATE torque series)" if surrogate else "")
    fig.suptitle(title, fontsize=9, color="darkred" if surrogate else "k")
    fig.tight_layout()
    return fig


def pp_figure(quantiles, names, pvalues, combined, level=0.9, title=""):
    """P-P plot of a coverage test: for each parameter the fraction of injections whose true
    value lies below the X quantile of its marginal posterior, against X, with the central
    ``level`` band of N uniform quantiles (``coverage.pp_band``) and the KS p-values."""
    from .coverage import pp_band

    n = quantiles.shape[0]
    x = np.linspace(0.0, 1.0, 201)
    lo, hi = pp_band(n, x, level)
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    ax.fill_between(x, lo, hi, color="0.85", label=f"{level:.0%} band for N = {n}")
    cmap = plt.get_cmap("tab20")
    for k, name in enumerate(names):
        frac = np.array([np.mean(quantiles[:, k] <= v) for v in x])
        ax.plot(x, frac, color=cmap(k % 20), lw=1.2, label=f"{name} (p = {pvalues[k]:.2f})")
    ax.plot([0, 1], [0, 1], "k--", lw=0.8)
    ax.set(xlim=(0, 1), ylim=(0, 1), xlabel="credible level X",
           ylabel="fraction of injections with truth below the X quantile")
    ax.set_title(title or f"P-P test, {n} injections: combined p = {combined:.3f}", fontsize=10)
    ax.legend(fontsize=7, ncol=2, loc="upper left")
    fig.tight_layout()
    return fig


def n_profile_figure(profiles, names, surrogate=()):
    """The n-profile check (docs/physics.md section 13): per case the profile ln L of n (an
    optimiser's lower bound) relative to the best posterior sample, its points outside the
    posterior's last box circled, the exact FFT ln L at the checked points, the verdict's
    threshold (dashed), and the sampler's 90% interval and median of n."""
    fig, axes = plt.subplots(1, len(profiles), figsize=(3.2 * len(profiles), 3.0),
                             squeeze=False, sharey=True)
    for ax, ds, name in zip(axes[0], profiles, names):
        at = ds.attrs
        ref = at["best_sample_lnl"]
        ax.axvspan(at["sampler_n_q05"], at["sampler_n_q95"], color="tab:blue", alpha=0.25,
                   label="sampler 90%")
        ax.axvline(at["sampler_n_q50"], color="tab:blue", lw=1)
        ax.plot(ds["n"], ds["profile_lnl"] - ref, "k.-", lw=1, label="profile (fast ln L)")
        out = ds["outside_box"].values > 0
        ax.plot(ds["n"].values[out], ds["profile_lnl"].values[out] - ref, "o", mfc="none",
                mec="tab:orange", label="outside the box")
        ax.plot(ds["exact_n"], ds["exact_lnl"] - ref, "rx", label="exact FFT ln L")
        ax.axhline(ds["profile_lnl"].max() - ref - max(at["margin"], 0.0), color="0.5",
                   ls="--", lw=0.8)
        ax.set_ylim(-10, 3)
        ax.set_xlabel("n")
        flag = "flagged" if at["flagged"] else ("consistent" if at["checked"] else "no verdict")
        ax.set_title(f"{name}: {flag}" + (" (SURROGATE torque)" if name in surrogate else ""),
                     fontsize=8, color="darkred" if name in surrogate else "k")
    axes[0, 0].set_ylabel("ln L - ln L(best sample)")
    # below the panels: inside one it hid a walk's lowest points
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="lower center", ncol=4,
               fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return fig
