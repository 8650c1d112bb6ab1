"""Linear mixed-effects models for Table III, reported beside the Friedman tests.

Per metric, over every handshake (not per-subject means):

    metric ~ category + a + f + k [+ passive] + (1 | subject)

category is a fixed effect with the learning phase as reference (the estimates are testing −
learning and optimized − learning, in the metric's unit), a random intercept per subject absorbs
that a subject's handshakes are not independent, and the handshake's own parameters (a cm, f Hz,
k N/m) are covariates, so a category effect is not merely the optimized handshakes' parameters
differing from random ones. ``passive`` (a = f = 0) enters when the metric has both kinds of
handshake. Fitted by REML with statsmodels' MixedLM; intervals are Wald 95 %.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.table import DASH, Table, fmt, fmt_p

REFERENCE = "learning"
COVARIATES = ("amplitude_cm", "frequency_hz", "stiffness")
MIN_SUBJECTS = 3


@dataclass(frozen=True)
class Effect:
    """One fixed effect: estimate, Wald 95 % interval, p (metric unit per covariate unit)."""

    estimate: float
    low: float
    high: float
    p_value: float


@dataclass(frozen=True)
class MixedFit:
    """metric; n_obs handshakes from n_subjects; effects by term ("testing", "optimized",
    "amplitude_cm", "frequency_hz", "stiffness", "passive"); formula; converged; error ("" if
    fitted); group_var: the random-intercept variance."""

    metric: str
    n_obs: int
    n_subjects: int
    formula: str
    effects: dict[str, Effect] = field(default_factory=dict)
    group_var: float = float("nan")
    converged: bool = False
    error: str = ""


def model_frame(handshakes, metric: str):
    """The rows a model of `metric` uses: finite metric, with subject, category, parameters and
    passive (0/1); and the formula for them."""
    s.check_handshakes(handshakes, (metric,))
    cols = ["subject", "category", *COVARIATES, "is_passive", metric]
    frame = handshakes[cols].copy()
    frame = frame[np.isfinite(frame[metric].astype(float))]
    frame["y"] = frame[metric].astype(float)
    frame["passive"] = frame["is_passive"].astype(bool).astype(float)
    frame["subject"] = frame["subject"].astype(str)
    terms = [f"C(category, Treatment('{REFERENCE}'))", *COVARIATES]
    if 0.0 < frame["passive"].mean() < 1.0:
        terms.append("passive")
    return frame.reset_index(drop=True), "y ~ " + " + ".join(terms)


def _term(name: str) -> str:
    if name.startswith("C(category"):
        return name.split("[T.")[1].rstrip("]")
    return name


def fit_metric(handshakes, metric: str) -> MixedFit:
    """The mixed model of one metric (REML); a fit that fails says why in ``error``."""
    import statsmodels.formula.api as smf
    from statsmodels.tools.sm_exceptions import ConvergenceWarning

    frame, formula = model_frame(handshakes, metric)
    n_subjects = int(frame["subject"].nunique())
    base = MixedFit(metric, int(len(frame)), n_subjects, formula)
    if n_subjects < MIN_SUBJECTS or frame["category"].nunique() < 2:
        return _replace(base, error=f"needs {MIN_SUBJECTS} subjects and 2 categories")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = smf.mixedlm(formula, frame, groups=frame["subject"]).fit(reml=True)
        except (ValueError, np.linalg.LinAlgError) as exc:
            return _replace(base, error=f"not fitted ({type(exc).__name__}: {exc})")
        interval = result.conf_int()
        effects = {}
        for name in result.fe_params.index:
            if name == "Intercept":
                continue
            effects[_term(name)] = Effect(
                float(result.fe_params[name]),
                float(interval.loc[name, 0]),
                float(interval.loc[name, 1]),
                float(result.pvalues[name]),
            )
        group_var = float(np.asarray(result.cov_re)[0, 0])
    warned = any(issubclass(w.category, ConvergenceWarning) for w in caught)
    return _replace(
        base,
        effects=effects,
        group_var=group_var,
        converged=bool(result.converged) and not warned,
    )


def _replace(fit: MixedFit, **changes) -> MixedFit:
    from dataclasses import replace

    return replace(fit, **changes)


def _effect_cell(effect: Effect | None, digits: int) -> str:
    if effect is None:
        return DASH
    return f"{fmt(effect.estimate, digits)} [{fmt(effect.low, digits)}, {fmt(effect.high, digits)}]"


def _slope_cell(effect: Effect | None, scale: float = 1.0) -> str:
    if effect is None:
        return DASH
    return f"{effect.estimate * scale:.3g} (p {fmt_p(effect.p_value)})"


def mixed_model_table(handshakes, metrics: dict[str, str] | None = None) -> Table:
    metrics = dict(s.METRICS if metrics is None else metrics)
    rows, notes = [], []
    for metric, label in metrics.items():
        fit = fit_metric(handshakes, metric)
        e = fit.effects
        rows.append(
            (
                label,
                f"{fit.n_obs} / {fit.n_subjects}",
                _effect_cell(e.get("testing"), 2),
                fmt_p(e["testing"].p_value) if "testing" in e else DASH,
                _effect_cell(e.get("optimized"), 2),
                fmt_p(e["optimized"].p_value) if "optimized" in e else DASH,
                _slope_cell(e.get("amplitude_cm")),
                _slope_cell(e.get("frequency_hz")),
                _slope_cell(e.get("stiffness"), 100.0),
            )
        )
        if fit.error:
            notes.append(f"{label}: {fit.error}.")
        elif not fit.converged:
            notes.append(f"{label}: the optimizer reported no convergence; read with care.")
    notes.insert(
        0,
        "Linear mixed model per metric over handshakes: metric ~ category + a + f + k "
        "(+ passive where both kinds occur) + (1 | subject), REML (statsmodels MixedLM). "
        "T − L and O − L: the testing and optimized categories against the learning phase, "
        "in the metric's unit, Wald 95 % interval. Slopes per cm, per Hz and per 100 N/m.",
    )
    return Table(
        key="mixed",
        title="Mixed-effects models of the metrics (beside the Friedman tests)",
        columns=(
            "Metric",
            "Handshakes / subjects",
            "T − L [95 % CI]",
            "p (T − L)",
            "O − L [95 % CI]",
            "p (O − L)",
            "a slope",
            "f slope",
            "k slope (×100)",
        ),
        rows=tuple(rows),
        notes=tuple(notes),
    )
