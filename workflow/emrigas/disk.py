r"""Disk models for the astrophysical inference (paper Eqs. 10-13; ``physics.md`` section 8).

Two alpha-disk solutions, with M6 = M1 / 1e6 Msun, alpha_0.01 = alpha / 0.01,
f_0.1 = f_Edd / 0.1 and r_10 = r / (10 M1):

* constant Mach number (kappa ~ rho T^-1):
  Sigma = 1.5e6 M6^{4/15} alpha_0.01^{-11/15} f_0.1^{3/5} r_10^{-1/2} kg/m^2,
  H = 4.2e8 M6^{13/15} f_0.1^{1/5} r_10 m;
* constant opacity (kappa = 0.22 cm^2/g):
  Sigma = 1.1e5 M6^{1/5} alpha_0.01^{-4/5} f_0.1^{38/5} r_10^{-3/5} kg/m^2,
  H = 9.6e7 M6^{1/10} f_0.1^{1/5} r_10^{21/20} m.

Mach = r / H at r = 10 M1 (in metres) and Sigma_0 = Sigma(r = 10 M1) give the Type I template
amplitude A (``torques.amplitude_type_I``); the slope is n = 4 (constant Mach) or 22/5
(constant opacity, as physics.md states). **f_Edd** here is the accretion rate in units of
the Eddington rate for the formulas' radiative efficiency (f_0.1 = f_Edd / 0.1): case 1's
Sigma_0 = 1.4e7 kg/m^2 and alpha = 0.01 give f_Edd = 2.91 (f_0.1 = 29.1); the paper quotes
f_Edd = 287, which neither number matches.

Since A depends on (alpha, f_Edd) only through one combination (alpha^{-11/15} f_0.1^{1/5}
for constant Mach), a posterior on (A, n) constrains that combination; (alpha, f_Edd) follow
from it and their priors (``invert``).
"""

import numpy as np

from .constants import C_SI, G_SI, MSUN_SI
from .torques import amplitude_type_I

MODELS = {
    # name: (Sigma coefficient and exponents of M6, alpha_0.01, f_0.1, r_10;
    #        H coefficient and exponents of M6, f_0.1, r_10; slope n)
    "constant_mach": ((1.5e6, 4 / 15, -11 / 15, 3 / 5, -1 / 2), (4.2e8, 13 / 15, 1 / 5, 1.0), 4.0),
    "constant_opacity": ((1.1e5, 1 / 5, -4 / 5, 38 / 5, -3 / 5), (9.6e7, 1 / 10, 1 / 5, 21 / 20),
                         22 / 5),
}


def disk_forward(model, m1_msun, alpha, f_edd):
    """(Sigma_0 [kg/m^2], Mach, A, n) of a disk model at r = 10 M1; broadcasts."""
    (s0, sm, sa, sf, _), (h0, hm, hf, _), n = MODELS[model]
    m6 = np.asarray(m1_msun, float) / 1e6
    f01 = np.asarray(f_edd, float) / 0.1
    a001 = np.asarray(alpha, float) / 0.01
    sigma0 = s0 * m6**sm * a001**sa * f01**sf
    h = h0 * m6**hm * f01**hf
    r10_m = 10.0 * G_SI * np.asarray(m1_msun, float) * MSUN_SI / C_SI**2
    mach = r10_m / h
    return sigma0, mach, amplitude_type_I(sigma0, mach, m1_msun), n


def f_edd_from_sigma(model, m1_msun, alpha, sigma0):
    """The f_Edd that gives surface density sigma0 [kg/m^2] at r = 10 M1 (inverse of Sigma)."""
    (s0, sm, sa, sf, _), _, _ = MODELS[model]
    f01 = (sigma0 / (s0 * (m1_msun / 1e6) ** sm * (alpha / 0.01) ** sa)) ** (1.0 / sf)
    return 0.1 * f01


def amplitude_exponents(model):
    """(p, s): A ∝ alpha^p f_Edd^s at fixed M1 (Sigma_0 Mach^2 with Mach = r / H)."""
    (_, _, sa, sf, _), (_, _, hf, _), _ = MODELS[model]
    return sa, sf - 2.0 * hf


def invert(model, m1_msun, amp_samples, n_samples, log_alpha_range, log_f_range, seed=0,
           n_draws=20):
    """Weighted samples of (log10 alpha, log10 f_Edd) from (A, n) posterior samples.

    The model's A = A_ref alpha_0.01^p f_0.1^s is a power law, so each A sample and a
    log-uniform alpha draw fix f_Edd. Importance weights make this the posterior for
    log-uniform priors on alpha and f_Edd restricted to the given ranges: 1/A undoes the
    Jacobian |d ln A / d ln f| A of drawing A from its posterior, and a Gaussian kernel in
    n - n_model conditions the (A, n) posterior on the model's slope. Samples with A <= 0
    (outward torque) have no disk solution and get zero weight.
    Returns (log10 alpha, log10 f_Edd, weights normalised to sum 1).
    """
    p, s = amplitude_exponents(model)
    n_model = MODELS[model][2]
    amp_ref = disk_forward(model, m1_msun, 0.01, 0.1)[2]
    rng = np.random.default_rng(seed)
    amp = np.repeat(np.asarray(amp_samples, float), n_draws)
    nn = np.repeat(np.asarray(n_samples, float), n_draws)
    la = rng.uniform(*log_alpha_range, amp.size)
    ok = amp > 0  # an outward torque (A <= 0) has no disk solution: those draws are dropped
    amp, nn, la = amp[ok], nn[ok], la[ok]
    ok = ok[ok]
    lf = np.full(amp.size, np.nan)
    lf[ok] = np.log10(0.1) + (np.log10(amp[ok] / amp_ref) - p * (la[ok] - np.log10(0.01))) / s
    h = 1.06 * np.std(n_samples) * len(n_samples) ** -0.2 if np.std(n_samples) > 0 else 1.0
    w = np.where(ok, np.exp(-0.5 * ((nn - n_model) / h) ** 2) / np.where(ok, amp, 1.0), 0.0)
    w[~((lf >= log_f_range[0]) & (lf <= log_f_range[1]))] = 0.0
    total = w.sum()
    return la, lf, (w / total if total > 0 else w)


def weighted_interval(x, w, q=(0.05, 0.95)):
    """Weighted quantiles of x."""
    order = np.argsort(x)
    cdf = np.cumsum(w[order])
    return np.interp(q, cdf / cdf[-1], x[order])


def inversion_dataset(model, case, amp_samples, n_samples, log_alpha_range, log_f_range):
    """``results/{case}/disk_{model}.nc``: weighted (alpha, f_Edd) samples of ``invert``, the
    combination A / A(alpha = 0.01, f_Edd = 0.1) that A measures, and the case's truth."""
    import xarray as xr

    la, lf, w = invert(model, case["M1"], amp_samples, n_samples, log_alpha_range, log_f_range)
    f_true = f_edd_from_sigma(model, case["M1"], case["alpha"], case["Sigma0"])
    _, mach_true, amp_true, n_model = disk_forward(model, case["M1"], case["alpha"], f_true)
    amp_ref = disk_forward(model, case["M1"], 0.01, 0.1)[2]
    comb = np.asarray(amp_samples) / amp_ref
    p, s = amplitude_exponents(model)
    # f_Edd implied at the true alpha by each A sample: the truth's position along the ridge
    implied = 0.1 * (np.clip(comb, 1e-300, None) / (case["alpha"] / 0.01) ** p) ** (1.0 / s)
    lo, hi = np.quantile(implied[comb > 0], [0.05, 0.95]) if np.any(comb > 0) else (np.nan,) * 2
    ds = xr.Dataset(
        {"log10_alpha": ("draw", la, {"units": "1", "long_name": "log10 viscosity alpha"}),
         "log10_f_Edd": ("draw", lf, {"units": "1", "long_name": "log10 Eddington ratio"}),
         "weight": ("draw", w, {"units": "1", "long_name": "importance weight (sum 1)"}),
         "combination": ("sample", comb, {"units": "1",
                                          "long_name": "A / A(alpha=0.01, f_Edd=0.1)"})},
        coords={"draw": ("draw", np.arange(la.size), {"units": "1"}),
                "sample": ("sample", np.arange(comb.size), {"units": "1"})})
    ds.attrs.update({
        "model": model, "n_model": n_model, "combination_exponents_alpha_f": [p, s],
        "alpha_true": case["alpha"], "f_Edd_true": f_true, "f_0.1_true": f_true / 0.1,
        "Mach_true": float(mach_true), "A_model_true": float(amp_true),
        "combination_true": float(amp_true / amp_ref), "f_Edd_paper": 287.0,
        "f_Edd_at_true_alpha_q05": float(lo), "f_Edd_at_true_alpha_q95": float(hi),
        "f_Edd_definition": "accretion rate / Eddington rate for the formulas' efficiency; "
                            "f_0.1 = f_Edd / 0.1 (physics.md section 8)",
        "prior": f"log-uniform: log10 alpha in {list(log_alpha_range)}, "
                 f"log10 f_Edd in {list(log_f_range)}",
        "n_posterior_median": float(np.median(n_samples))})
    return ds
