r"""Disk models for the astrophysical inference (paper Sec. V, Eqs. 10-13, Fig. 6).

**The models from their equations.** A steady, thin, gas-pressure-dominated alpha disk far
from its inner edge obeys, as proportionalities (Frank, King & Raine 2002, Sec. 5.6):

    H = c_s / Omega,  Omega^2 ~ M R^-3      (vertical hydrostatic balance)
    c_s^2 ~ T                                (ideal gas)
    rho ~ Sigma / H,  nu = alpha c_s H       (alpha viscosity)
    nu Sigma ~ Mdot                          (angular-momentum flux)
    T^4 ~ tau nu Sigma Omega^2, tau ~ kappa Sigma   (radiative diffusion of the heat)

with the opacity law kappa = const (electron scattering: the paper's "constant opacity") or
kappa ~ rho T^-1 (the paper's "constant Mach", which makes H / R constant). In logarithms
these are linear, so ``structure_exponents`` solves them for the exponents of Sigma and H in
alpha, Mdot, M and R; with Mdot = f_Edd Mdot_Edd ~ f_Edd M and R = r M (r in M1):

* constant Mach: Sigma ~ alpha^-11/15 f^3/5 M^4/15 r^-1/2, H ~ alpha^-2/15 f^1/5 M^13/15 r;
* constant opacity: Sigma ~ alpha^-4/5 f^3/5 M^1/5 r^-3/5, H ~ alpha^-1/10 f^1/5 M^9/10 r^21/20.

The paper prints Eq. 10 as derived but its H (Eq. 11) without alpha^-2/15, and Eqs. 12-13
with Sigma ~ f^38/5 and H ~ M^1/10 without alpha. Its own statement of what the GW data
measure, Sigma_0 (f_Edd/eps)^-2/7 (constant Mach) and Sigma_0 (f_Edd/eps)^-1/3 (constant
opacity), follows from the derived exponents and not from the printed ones
(``measured_combination``): the printed ones read as typos. ``MODELS`` holds both; the
normalisations are the paper's (at M6 = alpha_0.01 = f_0.1 = r_10 = 1).

**Torque.** Mach = r / H at r = 10 M1 and Sigma_0 = Sigma(10 M1) give the Type I amplitude A
of Eq. 6 (``torques.amplitude_type_I``); the slope follows from Ldot_I / Ldot_N ~
Sigma Mach^2 r^(9/2): n = 9/2 + d ln Sigma/d ln r - 2 (d ln H/d ln r - 1), 4 for constant Mach
and 19/5 for constant opacity (the paper states 22/5).

**f_Edd** is the accretion rate in Eddington units for the formulas' radiative efficiency,
f_0.1 = f_Edd / 0.1: case 1's Sigma_0 = 1.4e7 kg/m^2 at alpha = 0.01 gives f_Edd = 2.91; the
paper quotes 287 (``inversion_dataset`` records the ratio).

**Inversion** (``invert``): the posterior of (log10 alpha, log10 f_Edd) on a grid, with
log-uniform priors, as the (A, n) posterior density (a Gaussian kernel density of its
samples; the (A, n) prior is flat over them) at the model's (A(alpha, f_Edd), n). Every grid
cell carries weight, so the effective sample size is the number of cells along the ridge.
"""

from dataclasses import dataclass

import numpy as np

from .constants import C_SI, G_SI, MSUN_SI
from .torques import amplitude_type_I

# log-linear disk equations: unknowns (ln Sigma, ln H, ln c_s, ln T, ln rho, ln nu, ln tau)
_UNKNOWNS = ("Sigma", "H", "c_s", "T", "rho", "nu", "tau")
_INPUTS = ("alpha", "Mdot", "M", "R")


def structure_exponents(opacity):
    """Exponents of Sigma and H in (alpha, Mdot, M, R) for an opacity law kappa ~ rho^a T^b
    given as ``opacity`` = (a, b): (0, 0) constant, (1, -1) the constant-Mach disk."""
    a_rho, b_t = opacity
    u = {n: i for i, n in enumerate(_UNKNOWNS)}
    x = {n: i for i, n in enumerate(_INPUTS)}
    rows, rhs = [], []

    def eq(left, right):  # sum(c ln unknown) = sum(c ln input)
        row, r = np.zeros(len(_UNKNOWNS)), np.zeros(len(_INPUTS))
        for n, c in left.items():
            row[u[n]] += c
        for n, c in right.items():
            r[x[n]] += c
        rows.append(row), rhs.append(r)

    omega = {"M": 0.5, "R": -1.5}  # ln Omega
    eq({"H": 1, "c_s": -1}, {k: -v for k, v in omega.items()})
    eq({"c_s": 2, "T": -1}, {})
    eq({"rho": 1, "Sigma": -1, "H": 1}, {})
    eq({"nu": 1, "c_s": -1, "H": -1}, {"alpha": 1})
    eq({"nu": 1, "Sigma": 1}, {"Mdot": 1})
    eq({"T": 4, "tau": -1, "nu": -1, "Sigma": -1}, {k: 2 * v for k, v in omega.items()})
    eq({"tau": 1, "Sigma": -1, "rho": -a_rho, "T": -b_t}, {})
    sol = np.linalg.solve(np.array(rows), np.array(rhs))
    return {n: dict(zip(_INPUTS, sol[u[n]])) for n in ("Sigma", "H")}


def disk_exponents(opacity):
    """Exponents in (M6, alpha, f, r10) of Sigma and H, with Mdot ~ f M and R = r M."""
    out = {}
    for name, e in structure_exponents(opacity).items():
        out[name] = {"M": e["M"] + e["Mdot"] + e["R"], "alpha": e["alpha"], "f": e["Mdot"],
                     "r": e["R"]}
    return out


@dataclass(frozen=True)
class DiskModel:
    """Sigma = sigma0 M6^.. alpha_0.01^.. f_0.1^.. r_10^.. kg/m^2, H likewise in m."""

    name: str
    sigma0: float
    sigma_exp: dict  # exponents of M, alpha, f, r
    h0: float
    h_exp: dict
    label: str

    @property
    def slope(self):
        """n of Eq. 6 implied by the radial profiles: 9/2 + s_Sigma - 2 (s_H - 1)."""
        return 4.5 + self.sigma_exp["r"] - 2.0 * (self.h_exp["r"] - 1.0)

    def profiles(self, m1_msun, alpha, f_edd, r10=1.0):
        """(Sigma [kg/m^2], H [m]) at r = 10 r10 M1."""
        m6 = np.asarray(m1_msun, float) / 1e6
        a, f = np.asarray(alpha, float) / 0.01, np.asarray(f_edd, float) / 0.1
        e, g = self.sigma_exp, self.h_exp
        sigma = self.sigma0 * m6 ** e["M"] * a ** e["alpha"] * f ** e["f"] * r10 ** e["r"]
        h = self.h0 * m6 ** g["M"] * a ** g["alpha"] * f ** g["f"] * r10 ** g["r"]
        return sigma, h

    def forward(self, m1_msun, alpha, f_edd):
        """(Sigma_0 [kg/m^2], Mach, A, n) at r = 10 M1; broadcasts."""
        sigma0, h = self.profiles(m1_msun, alpha, f_edd)
        mach = 10.0 * G_SI * np.asarray(m1_msun, float) * MSUN_SI / C_SI**2 / h
        return sigma0, mach, amplitude_type_I(sigma0, mach, m1_msun), self.slope

    def amplitude_exponents(self):
        """(p, s): A ~ alpha^p f^s at fixed M1 (A ~ Sigma_0 Mach^2, Mach ~ 1 / H)."""
        return (self.sigma_exp["alpha"] - 2 * self.h_exp["alpha"],
                self.sigma_exp["f"] - 2 * self.h_exp["f"])

    def f_edd_from_sigma(self, m1_msun, alpha, sigma0):
        """The f_Edd that gives surface density sigma0 [kg/m^2] at r = 10 M1."""
        ref = self.profiles(m1_msun, alpha, 0.1)[0]
        return 0.1 * (sigma0 / ref) ** (1.0 / self.sigma_exp["f"])


def measured_combination(model):
    """k such that A depends on (Sigma_0, f_Edd) only through Sigma_0 f_Edd^k at fixed M1:
    with A ~ alpha^p f^s and Sigma_0 ~ alpha^a f^b, eliminating alpha leaves
    A ~ Sigma_0^(p/a) f^(s - p b / a), so k = (s - p b / a) / (p / a)."""
    p, s = model.amplitude_exponents()
    a, b = model.sigma_exp["alpha"], model.sigma_exp["f"]
    return (s - p * b / a) / (p / a)


_CONST_MACH = disk_exponents((1.0, -1.0))
_CONST_KAPPA = disk_exponents((0.0, 0.0))
MODELS = {
    "constant_mach": DiskModel("constant_mach", 1.5e6, _CONST_MACH["Sigma"], 4.2e8,
                               _CONST_MACH["H"], "constant Mach, derived (Eq. 10; Eq. 11 "
                                                 "with alpha^-2/15)"),
    "constant_opacity": DiskModel("constant_opacity", 1.1e5, _CONST_KAPPA["Sigma"], 9.6e7,
                                  _CONST_KAPPA["H"], "constant opacity, derived"),
    "constant_opacity_printed": DiskModel(
        "constant_opacity_printed", 1.1e5, {"M": 1 / 5, "alpha": -4 / 5, "f": 38 / 5, "r": -3 / 5},
        9.6e7, {"M": 1 / 10, "alpha": 0.0, "f": 1 / 5, "r": 21 / 20},
        "constant opacity, as printed (Eqs. 12-13)"),
}
PAPER = {"slope_constant_opacity": 22 / 5, "combination_constant_mach": -2 / 7,
         "combination_constant_opacity": -1 / 3, "f_Edd_case1": 287.0}


MIN_DISTINCT_SAMPLES = 20


def invert(model, m1_msun, amp_samples, n_samples, log_alpha_range, log_f_range, n_grid=300):
    """Posterior of (log10 alpha, log10 f_Edd) on an n_grid x n_grid grid (module docstring).
    Returns (log10 alpha, log10 f_Edd, weights summing to 1) as flattened grid arrays."""
    from scipy.stats import gaussian_kde

    la = np.linspace(*log_alpha_range, n_grid)
    lf = np.linspace(*log_f_range, n_grid)
    la_g, lf_g = np.meshgrid(la, lf, indexing="ij")
    _, _, amp, n_model = model.forward(m1_msun, 10.0**la_g, 10.0**lf_g)
    samples = np.vstack([np.asarray(amp_samples, float), np.asarray(n_samples, float)])
    distinct = np.unique(samples, axis=1).shape[1]
    if distinct < MIN_DISTINCT_SAMPLES:
        raise ValueError(
            f"only {distinct} distinct posterior samples of (A, n) (at least "
            f"{MIN_DISTINCT_SAMPLES} needed for a density estimate): the posterior run did not "
            "converge; see its stopped_by_maxcall attribute and raise sampler.maxcall")
    scale = samples.std(axis=1)
    kde = gaussian_kde(samples / scale[:, None])
    points = np.vstack([amp.ravel() / scale[0], np.full(amp.size, n_model / scale[1])])
    w = kde(points)  # log-uniform priors: uniform on the grid in the logs
    total = w.sum()
    return la_g.ravel(), lf_g.ravel(), (w / total if total > 0 else w)


def credible_level(weights, at):
    """Posterior mass of the cells denser than cell ``at``: the truth is outside the X%
    highest-density region when this exceeds X/100."""
    return float(np.sum(weights[weights > weights[at]]))


def inversion_dataset(model_name, case, amp_samples, n_samples, log_alpha_range, log_f_range):
    """``results/{case}/disk_{model}.nc``: the (alpha, f_Edd) posterior on its grid, the
    model's exponents and slope beside the paper's, the truth of the case config and where
    the posterior puts it, the effective sample size and the mass on the grid's edges."""
    import xarray as xr

    model = MODELS[model_name]
    la, lf, w = invert(model, case["M1"], amp_samples, n_samples, log_alpha_range, log_f_range)
    f_true = float(model.f_edd_from_sigma(case["M1"], case["alpha"], case["Sigma0"]))
    _, mach_true, amp_true, n_model = model.forward(case["M1"], case["alpha"], f_true)
    n_side = int(round(np.sqrt(la.size)))
    grid = w.reshape(n_side, n_side)
    edge_mass = float(grid[:, [0, -1]].sum() + grid[[0, -1], 1:-1].sum())
    at = int(np.argmin((la - np.log10(case["alpha"])) ** 2 + (lf - np.log10(f_true)) ** 2))
    inside = (log_f_range[0] <= np.log10(f_true) <= log_f_range[1])
    p, s = model.amplitude_exponents()
    ds = xr.Dataset(
        {"log10_alpha": ("cell", la, {"units": "1", "long_name": "log10 viscosity alpha"}),
         "log10_f_Edd": ("cell", lf, {"units": "1", "long_name": "log10 Eddington ratio"}),
         "weight": ("cell", w, {"units": "1", "long_name": "posterior mass of the cell"})},
        coords={"cell": ("cell", np.arange(la.size), {"units": "1"})})
    ds.attrs.update({
        "model": model_name, "model_label": model.label, "n_model": model.slope,
        "sigma_exponents_M_alpha_f_r": [model.sigma_exp[k] for k in ("M", "alpha", "f", "r")],
        "H_exponents_M_alpha_f_r": [model.h_exp[k] for k in ("M", "alpha", "f", "r")],
        "amplitude_exponents_alpha_f": [p, s],
        "measured_combination_exponent": measured_combination(model),
        "paper_slope_constant_opacity": PAPER["slope_constant_opacity"],
        "paper_combination_exponent": PAPER["combination_" + ("constant_mach" if model_name ==
                                                              "constant_mach" else
                                                              "constant_opacity")],
        "alpha_true": case["alpha"], "f_Edd_true": f_true, "f_0.1_true": f_true / 0.1,
        "Mach_true": float(mach_true), "A_model_true": float(amp_true),
        "f_Edd_paper": PAPER["f_Edd_case1"], "paper_over_f_Edd": PAPER["f_Edd_case1"] / f_true,
        "effective_sample_size": float(1.0 / np.sum(w**2)) if w.sum() > 0 else 0.0,
        "grid_cells": int(la.size), "mass_on_grid_edges": edge_mass,
        "truth_inside_grid": bool(inside),
        "truth_credible_level": credible_level(w, at) if inside else 1.0,
        "f_Edd_definition": "accretion rate / Eddington rate for the formulas' radiative "
                            "efficiency; f_0.1 = f_Edd / 0.1 (docs/physics.md section 8)",
        "prior": f"log-uniform: log10 alpha in {list(log_alpha_range)}, "
                 f"log10 f_Edd in {list(log_f_range)}",
        "method": "grid posterior: (A, n) posterior KDE at the model's (A, n)",
        "n_posterior_median": float(np.median(n_samples)),
        "A_posterior_median": float(np.median(amp_samples))})
    return ds
