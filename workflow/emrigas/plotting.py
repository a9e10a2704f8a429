"""Figures of the paper, drawn from the workflow's netCDF products only."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLORS = {"gw": "tab:blue", "env": "tab:orange", "type_I": "tab:red"}


def surrogate_caption(datasets):
    """The figure's label when any of its torque series is a surrogate."""
    if any(ds.attrs["source"] == "surrogate" for ds in datasets):
        return ("SURROGATE torque series: seeded stand-ins with the statistics the paper reports "
                "(the Derdzinski et al. 2021 series are not public)")
    return "Torque series from hydrodynamic simulations"


def torque_figure(datasets, names):
    """Paper Fig. 2: per case, top: |GW torque|, |disk torque|, |Type I torque| vs r;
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


LABELS = {"lnM1": r"$\ln M_1/M_\odot$", "lnM2": r"$\ln M_2/M_\odot$", "a": r"$a/M_1$",
          "r0": r"$r_0/M_1$", "Phi0": r"$\Phi_{\phi 0}$", "D_L": r"$D_L$ [Gpc]",
          "cos_theta_S": r"$\cos\theta_S$", "phi_S": r"$\Phi_S$", "cos_theta_K": r"$\cos\theta_K$",
          "phi_K": r"$\Phi_K$", "A": r"$A$", "n": r"$n$"}
INTRINSIC = ("lnM1", "lnM2", "a", "A", "n")


def corner_figure(posteriors, names, parameters=INTRINSIC, title=""):
    """Corner plot of equal-weight samples of one or more posterior files (overlaid), with the
    injection (expected A, n) marked; paper Figs. 4-6 and the appendix."""
    import corner

    fig = None
    colors = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
    handles = []
    for k, (ds, name) in enumerate(zip(posteriors, names)):
        sel = [p for p in parameters if p in list(ds["parameter"].values)]
        x = ds["samples"].sel(parameter=sel).values
        truth = ds["injection"].sel(parameter=sel).values
        # a collapsed run (e.g. the test config's call cap) has columns without spread
        ranges = [1.0 if np.ptp(c) > 0 else (c[0] - max(1e-6 * abs(c[0]), 1e-12),
                                             c[0] + max(1e-6 * abs(c[0]), 1e-12)) for c in x.T]
        fig = corner.corner(x, fig=fig, labels=[LABELS[p] for p in sel], color=colors[k],
                            range=ranges,
                            truths=truth, truth_color="k", quantiles=[0.05, 0.5, 0.95],
                            show_titles=len(posteriors) == 1, title_fmt=".3g",
                            hist_kwargs={"density": True}, plot_datapoints=False)
        handles.append(plt.Line2D([], [], color=colors[k], label=name))
    fig.legend(handles=handles + [plt.Line2D([], [], color="k", label="injection / expected")],
               loc="upper right", fontsize=9)
    if title:
        fig.suptitle(title, fontsize=9, color="darkred")
    return fig


def residual_figure(residuals, names, n_bins=2000):
    """Paper Fig. 3: channel-I residual of the best-fit torque template per case (max |h| per
    time bin, so a 1e7-sample series stays readable), residual SNRs in the legend."""
    fig, axes = plt.subplots(len(residuals), 1, figsize=(7, 2.2 * len(residuals)), squeeze=False)
    for ax, ds, name in zip(axes[:, 0], residuals, names):
        t = ds["t"].values / 86400.0
        for model, color in (("vacuum", "tab:gray"), ("torque", "tab:blue")):
            h = ds[f"residual_I_{model}"].values
            edges = np.linspace(0, h.size, n_bins + 1).astype(int)
            peak = np.maximum.reduceat(np.abs(h), edges[:-1])
            ax.plot(t[edges[:-1]], peak, color=color, lw=0.7,
                    label=f"{model} best fit, SNR = {ds.attrs[f'snr_residual_{model}']:.2f}")
        ax.set_yscale("log")
        ax.set_title(name, fontsize=9)
        ax.set_ylabel(r"$|h_{\rm inj} - h_{\rm best}|_{\rm I}$")
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [days]")
    fig.tight_layout()
    return fig


def disk_figure(datasets, bins=50):
    """Paper Fig. 7: weighted (alpha, f_Edd) posterior samples of the disk models (50% and
    90% regions of a weighted histogram), truth of the case config marked."""
    fig, axes = plt.subplots(1, len(datasets), figsize=(4.6 * len(datasets), 4.0), squeeze=False)
    for ax, ds in zip(axes[0], datasets):
        w = ds["weight"].values
        ok = w > 0
        if not ok.any():  # every A sample <= 0 (outward torque): no disk solution
            ax.text(0.5, 0.5, "no disk solution:\nA <= 0 in every sample", ha="center",
                    transform=ax.transAxes)
            continue
        hist, xe, ye = np.histogram2d(ds["log10_f_Edd"].values[ok], ds["log10_alpha"].values[ok],
                                      bins=bins, weights=w[ok])
        order = np.sort(hist.ravel())[::-1]
        cum = np.cumsum(order)
        levels = sorted({order[min(np.searchsorted(cum, p), order.size - 1)] for p in (0.9, 0.5)})
        ax.contourf(0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1]), hist.T,
                    levels=levels + [hist.max() * 1.001], colors=["tab:blue", "navy"][:len(levels)],
                    alpha=0.6)
        ax.plot(np.log10(ds.attrs["f_Edd_true"]), np.log10(ds.attrs["alpha_true"]), "k*",
                ms=12, label=f"truth: f_Edd = {ds.attrs['f_Edd_true']:.3g} (paper: 287)")
        ax.set_xlabel(r"$\log_{10} f_{\rm Edd}$")
        ax.set_ylabel(r"$\log_{10}\alpha$")
        ax.set_title(f"{ds.attrs['model'].replace('_', ' ')} (n = {ds.attrs['n_model']:.2f})",
                     fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig
