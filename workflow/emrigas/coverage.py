r"""Coverage (P-P) test of the whole inference chain (``docs/physics.md`` section 12).

Injections theta_i are drawn from the very prior the analysis uses: uniform in an
axis-aligned box about a case's binary, each parameter within ``half_width`` of its Fisher
sigma (the torque-model fit's) of the fit and n uniform over ``n_range``, truncated at the
physical limits and where ln L is -inf (outside the template's domain or its torque regime).
Each injection is a power-law template in its own seeded noise realisation. Its posterior is
computed in slices of fixed n (``slices``): over a short signal the likelihood is a ridge that
runs through the box along n, hundreds to thousands of its cross-section's widths long and
curved, which a 12-parameter sampler started from prior draws does not find (below) and a box
whitened at one point does not follow. At each node of n the slice's box is centred on the
fit with n held (started from the true parameters: the test is of the posterior's
calibration, not of a global search) and ln L is -inf outside the prior box.

If the posteriors are calibrated, the quantile of each true value in its marginal posterior,

    u_ik = sum_j w_j [theta_jk < theta_ik]        (weighted samples j of injection i),

is uniform on [0, 1] over injections for every parameter k: the fraction of injections with
u_ik <= X is X for every credible level X. n's quantile is its continuous CDF from the
slices (``slices.cdf_on_grid``); the others' come from the slices' samples moved along the
ridge to continuous n (``slices.combine``). A Kolmogorov-Smirnov test per parameter and
Fisher's combination of the 12 p-values quantify it, as in LIGO/LISA P-P tests.

A diagnostic beside them separates the likelihood from the sampler: the prior is uniform, so
the posterior is L restricted to the box and the truth, a draw from it, has an ln L that ranks
uniformly among the posterior's,

    v_i = sum_j w_j [ln L_j < ln L(theta_i)].

A wrong likelihood or noise model (a mis-scaled PSD, a biased fast ln L) moves v away from
uniform; a sampler that settles in a region of the right ln L but misses the truth's leaves v
uniform while the parameters' u fail.

A second diagnostic says how hard a global search would be: ln L at uniform draws from the
prior, below the posterior's best sample (``prior_draws_below_best``). If almost no draw comes
within a typical posterior point's distance of the best (chi^2_12 / 2 = 6 +- 2.4), the
posterior fills a tiny share of the box: a sampler started from prior draws must find it among
the likelihood's secondary maxima (case2_analytic's binary: a median deficit of about SNR^2).
"""

import numpy as np

from .heterodyne import noise_dataset, noise_terms
from .likelihood import case_likelihood
from .parameters import INDEX, PARAMETERS, PERIODIC, case_at, in_domain
from .sampling import initial_box


def fit_center_sigma(fit):
    """(best fit, Fisher sigma) of a torque-model fit Dataset as 12-vectors; sigma is NaN for
    the parameters the fit leaves out (those a case samples directly)."""
    sigma = np.full(len(PARAMETERS), np.nan)
    sigma[[PARAMETERS.index(p) for p in fit["parameter"].values]] = fit["sigma"].values
    return fit["theta_best"].values, sigma


def injection_likelihoods(base, base_case, truth, traj_cfg, wf_cfg, het, noise_seed):
    """A coverage injection's data: the power-law template at ``truth`` (12-vector) of
    ``base_case``'s binary, with ``base`` (the coverage case's ``CaseLikelihood``) giving its
    flux and inspiral; returns (noise-free likelihood, noise Dataset of seed ``noise_seed``
    with the heterodyne settings ``het`` and no posterior to refine its bins, the likelihood
    of template plus that noise)."""
    a, n = float(truth[INDEX["A"]]), float(truth[INDEX["n"]])
    case = case_at(base_case, truth)
    case["torque"] = {"source": "power_law", "A": a, "n": n}
    inspiral = base.template_inspiral(truth)
    d_l = truth[INDEX["D_L"]]
    clean = case_likelihood(case, inspiral, d_l, base.flux, traj_cfg, wf_cfg, expected=(a, n))
    noise = noise_dataset(clean, noise_seed, het, {})
    like = case_likelihood(case, inspiral, d_l, base.flux, traj_cfg, wf_cfg, expected=(a, n),
                           noisy=noise_terms(noise))
    return clean, noise, like


def coverage_box(center, sigma, half_width, n_range, limits, explicit=None):
    """The coverage prior (a ``sampling.Box`` of direct coordinates): each parameter but n
    uniform within ``half_width`` x ``sigma`` (12-vector, e.g. the fit's Fisher sigma) of
    ``center``, or over its bounds in ``explicit`` (name -> [lower, upper]: the parameters
    a case samples directly, which have no Fisher sigma), n uniform over ``n_range``; clipped
    at the physical ``limits``. An azimuth's interval is not cut at 0 or 2 pi (ln L is
    periodic in it) and spans at most the full circle."""
    spec = {}
    for i, name in enumerate(PARAMETERS):
        half = half_width * sigma[i]
        if name in PERIODIC:
            half = min(half, np.pi)
        spec[name] = [float(center[i] - half), float(center[i] + half)]
    spec.update({k: [float(a), float(b)] for k, (a, b) in (explicit or {}).items()})
    spec["n"] = [float(v) for v in n_range]
    bad = [name for name, (lo, hi) in spec.items() if not (np.isfinite(lo) and np.isfinite(hi)
                                                          and hi > lo)]
    if bad:
        raise ValueError(f"coverage box: no finite positive width for {bad} (a Fisher sigma of "
                         "0, NaN or inf, or an empty range)")
    linear = {k: v for k, v in limits.items() if k not in PERIODIC}
    return initial_box(center, np.zeros((len(PARAMETERS), 0)), [], spec, linear)


def draw_injection(box, rng, valid, max_tries=10000):
    """theta uniform over the box's sampling coordinates, redrawn until ``valid(theta)`` (and
    the box's limits) hold: a draw from the prior the sampler sees. Returns (theta, tries)."""
    for tries in range(1, max_tries + 1):
        x = box.lower + rng.uniform(size=box.lower.size) * (box.upper - box.lower)
        theta = box.theta(x)[0]
        if box.inside_limits(theta) and valid(theta):
            return theta, tries
    raise RuntimeError(f"no valid injection in {max_tries} draws from the coverage box")


def valid_template(flux, stop_offset):
    """theta where the fast ln L is finite: inside the domain and the torque regime."""
    from .likelihood import within_torque_regime

    def valid(theta):
        return (in_domain(theta, flux.spin_range, stop_offset)
                and within_torque_regime(theta, flux, stop_offset))
    return valid


def truth_quantiles(samples, weights, truth):
    """u_k = posterior mass below truth_k for each column k of weighted samples."""
    w = np.asarray(weights, float) / np.sum(weights)
    # clipped: a sum of normalised weights can exceed 1 by round-off
    return np.clip([np.sum(w[samples[:, k] < truth[k]]) for k in range(samples.shape[1])],
                   0.0, 1.0)


def truth_lnl_quantile(logl, weights, lnl_truth):
    """v = posterior mass with ln L below ln L(truth) (uniform over injections if the
    likelihood is the data's; module docstring)."""
    w = np.asarray(weights, float) / np.sum(weights)
    return float(min(np.sum(w[np.asarray(logl) < lnl_truth]), 1.0))


def prior_draws_below_best(box, like, lnl_best, rng, draws=2000):
    """ln L(best) - ln L at ``draws`` uniform points of the box's sampling coordinates (inf
    where ln L is -inf)."""
    x = box.lower + rng.uniform(size=(draws, box.lower.size)) * (box.upper - box.lower)
    return np.array([lnl_best - like(t) for t in box.theta(x)])


def pp_band(n, x, level=0.9):
    """(lower, upper) of the fraction of n uniform quantiles below each x: the central
    ``level`` interval of Binomial(n, x) / n (the band a calibrated P-P curve stays in)."""
    from scipy.stats import binom

    lo = binom.ppf(0.5 * (1 - level), n, x) / n
    hi = binom.ppf(0.5 * (1 + level), n, x) / n
    return lo, hi


def ks_pvalues(quantiles):
    """(per-parameter KS p-values against U[0, 1], Fisher's combined p-value)."""
    from scipy.stats import combine_pvalues, kstest

    p = np.array([kstest(quantiles[:, k], "uniform").pvalue for k in range(quantiles.shape[1])])
    return p, float(combine_pvalues(p, method="fisher").pvalue)
