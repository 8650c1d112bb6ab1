"""Names, labels and checks for the two tidy DataFrames every analysis function takes.

handshakes: one row per performed handshake — subject, group, phase, category, trial, slot,
amplitude_cm, frequency_hz, stiffness, is_passive, chosen (True / False / NaN when no choice applies
or the answer was "about equal") and the metric columns of METRICS.

subjects: one row per subject — subject, group, optimum_amplitude_cm, optimum_frequency_hz,
optimum_stiffness, rating (happy / neutral / displeased, NaN if not given), validation_wins,
validation_pairs.
"""

from __future__ import annotations

from quadshake_cli.records.schema import GROUPS, PHASES, RATINGS  # the records' vocabularies

GROUP_LABELS = {"female": "F", "male": "M", "undisclosed": "U", "total": "T"}
CATEGORIES = ("learning", "testing", "optimized")
CATEGORY_LABELS = {"learning": "Learning phase", "testing": "Testing", "optimized": "Optimized"}
RATING_SCORE = {"displeased": 0.0, "neutral": 1.0, "happy": 2.0}
PARAMETERS = ("amplitude_cm", "frequency_hz", "stiffness")
OPTIMUM = {p: f"optimum_{p}" for p in PARAMETERS}
PARAMETER_LABELS = {
    "amplitude_cm": "Amplitude [cm]",
    "frequency_hz": "Frequency [Hz]",
    "stiffness": "Stiffness [N/m]",
}

# The metrics of Table III and the correlation matrix, with their labels (unit in brackets).
METRICS = {
    "amplitude_error_pct": "Amplitude error [%]",
    "frequency_error_pct": "Frequency error [%]",
    "dtw_m": "DTW [m]",
    "mean_abs_torque_nm": "Mean torque [N·m]",
    "plv": "PLV",
}
EXTRA_METRICS = {
    "amplitude_error_signed_pct": "Signed amplitude error [%]",
    "frequency_error_signed_pct": "Signed frequency error [%]",
    "dtw_mean_m": "DTW / |P| [m]",
    "plv_phase_rad": "PLV phase ψ [rad]",
    "plv_hand": "PLV vs the hand's own motion (simulation only)",
    "abs_mean_torque_nm": "Torque Σ |mean τ| [N·m]",
    "mean_abs_power_w": "Mean power [W]",
}
# Table III's torque row is Σ_j mean_t|τ_j| (docs/specs/metrics.md), not the paper's literal
# "absolute mean torque" Σ_j |mean_t τ_j|: the second cancels the oscillating torque the paper
# reads as the robot fighting the hand, and is ~1/3 smaller; both are in handshakes.csv.
TORQUE_DEFINITIONS = {
    "mean_abs_torque_nm": "Σ_j mean_t |τ_j(t)| (the spec; Table III's row)",
    "abs_mean_torque_nm": "Σ_j |mean_t τ_j(t)| (the paper's literal wording)",
}

HANDSHAKE_COLUMNS = (
    "subject",
    "group",
    "phase",
    "category",
    "trial",
    "slot",
    *PARAMETERS,
    "is_passive",
    "chosen",
)
SUBJECT_COLUMNS = ("subject", "group", *OPTIMUM.values(), "rating")


class SchemaError(ValueError):
    """A DataFrame lacks columns or holds values the analysis does not know."""


def _check(frame, required, name: str) -> None:
    missing = [c for c in required if c not in frame.columns]
    if missing:
        raise SchemaError(f"{name} DataFrame lacks columns: {', '.join(missing)}")


def check_handshakes(frame, metrics=()) -> None:
    """Raise SchemaError unless ``frame`` is a handshakes table with the given metric columns."""
    _check(frame, (*HANDSHAKE_COLUMNS, *metrics), "handshakes")
    for column, allowed in (("group", GROUPS), ("phase", PHASES), ("category", CATEGORIES)):
        bad = sorted(set(frame[column].dropna()) - set(allowed))
        if bad:
            raise SchemaError(f"handshakes.{column} has unknown values {bad}; allowed {allowed}")


def check_subjects(frame) -> None:
    """Raise SchemaError unless ``frame`` is a subjects table."""
    _check(frame, SUBJECT_COLUMNS, "subjects")
    bad = sorted(set(frame["rating"].dropna()) - set(RATINGS))
    if bad:
        raise SchemaError(f"subjects.rating has unknown values {bad}; allowed {RATINGS}")
    bad = sorted(set(frame["group"].dropna()) - set(GROUPS))
    if bad:
        raise SchemaError(f"subjects.group has unknown values {bad}; allowed {GROUPS}")


def present_groups(frame) -> list[str]:
    """female and male always (the paper's columns), undisclosed only when someone is in it."""
    groups = ["female", "male"]
    if (frame["group"] == "undisclosed").any():
        groups.append("undisclosed")
    return groups
