"""Passive vs active handshakes: how often passive was chosen, and the stiffness of the passive ones."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.pairs import pairs
from quadshake_cli.analysis.table import Table, fmt, fmt_p, fmt_share


@dataclass(frozen=True)
class PassiveSummary:
    """mixed: decided pairs with one passive and one active handshake; passive_chosen: of those;
    p_value: exact two-sided binomial test against 50 %; k_chosen / k_discarded: mean stiffness
    (N/m) of the passive handshakes chosen / discarded in any decided pair, with their counts."""

    mixed: int
    passive_chosen: int
    p_value: float
    k_chosen: float
    n_chosen: int
    k_discarded: float
    n_discarded: int


def passive_summary(handshakes) -> PassiveSummary:
    from scipy.stats import binomtest

    s.check_handshakes(handshakes)
    frame = pairs(handshakes)
    frame = frame[frame["decided"]]
    a_p = frame["A_is_passive"].astype(bool).to_numpy()
    b_p = frame["B_is_passive"].astype(bool).to_numpy()
    a_won = frame["A_won"].to_numpy()
    mixed = a_p != b_p
    chose_passive = np.where(a_p, a_won, ~a_won)
    n_mixed = int(mixed.sum())
    n_passive = int((mixed & chose_passive).sum())
    k_a, k_b = frame["A_stiffness"].to_numpy(float), frame["B_stiffness"].to_numpy(float)
    chosen = np.concatenate((k_a[a_p & a_won], k_b[b_p & ~a_won]))
    discarded = np.concatenate((k_a[a_p & ~a_won], k_b[b_p & a_won]))
    return PassiveSummary(
        n_mixed,
        n_passive,
        float(binomtest(n_passive, n_mixed, 0.5).pvalue) if n_mixed else float("nan"),
        float(chosen.mean()) if chosen.size else float("nan"),
        int(chosen.size),
        float(discarded.mean()) if discarded.size else float("nan"),
        int(discarded.size),
    )


def passive_table(handshakes) -> Table:
    r = passive_summary(handshakes)
    rows = (
        ("Active-vs-passive pairs", str(r.mixed)),
        ("Passive chosen", f"{r.passive_chosen} ({fmt_share(r.passive_chosen, r.mixed)})"),
        ("p (binomial vs 50 %)", fmt_p(r.p_value)),
        ("Mean k of chosen passive [N/m]", f"{fmt(r.k_chosen, 1)} (n = {r.n_chosen})"),
        ("Mean k of discarded passive [N/m]", f"{fmt(r.k_discarded, 1)} (n = {r.n_discarded})"),
    )
    return Table(
        key="passive",
        title="Passive vs active handshakes",
        columns=("Quantity", "Value"),
        rows=rows,
        notes=("Stiffness means are over every decided pair that contains a passive handshake.",),
    )
