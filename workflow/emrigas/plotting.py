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
