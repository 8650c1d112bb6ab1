"""Passive vs active handshakes: how often passive was chosen, and the stiffness of the passive ones.

The one definition (PASSIVE_SHARE): of the decided **training** pairs that hold exactly one passive
and one active handshake, the share in which the passive one was chosen. Training pairs are drawn
at random from the candidates, so they sample the subject's taste; validation pairs are built
around the learned optimum (a passive optimum meets active alternatives), which would bias the
share towards the optimum's kind. The paper ("of the pairwise comparisons that involved one passive
and one active handshake") does not say which phases it counted (docs/paper.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.pairs import pairs
from quadshake_cli.analysis.table import Table, fmt, fmt_p, fmt_share

PASSIVE_SHARE = (
    "passive choice share: decided training pairs with one passive and one active handshake, "
    "share in which the passive one was chosen"
)
PASSIVE_SHARE_PHASE = "training"


@dataclass(frozen=True)
class PassiveSummary:
    """mixed: decided training pairs with one passive and one active handshake; passive_chosen:
    of those; p_value: exact two-sided binomial test against 50 % (pooled over trials; the test
    across subjects is analysis.per_subject); k_chosen / k_discarded: mean stiffness (N/m) of the
    passive handshakes chosen / discarded in those pairs, with their counts."""

    mixed: int
    passive_chosen: int
    p_value: float
    k_chosen: float
    n_chosen: int
    k_discarded: float
    n_discarded: int


def mixed_pairs(handshakes):
    """(pairs, chose_passive): the decided training pairs with exactly one passive handshake
    (a pairs() frame) and, per pair, whether the passive one was chosen."""
    s.check_handshakes(handshakes)
    frame = pairs(handshakes, phase=PASSIVE_SHARE_PHASE)
    frame = frame[frame["decided"]]
    a_p = frame["A_is_passive"].astype(bool).to_numpy()
    b_p = frame["B_is_passive"].astype(bool).to_numpy()
    frame = frame[a_p != b_p].reset_index(drop=True)
    a_p = frame["A_is_passive"].astype(bool).to_numpy()
    chose_passive = np.where(a_p, frame["A_won"].to_numpy(bool), frame["B_won"].to_numpy(bool))
    return frame, chose_passive


def passive_summary(handshakes) -> PassiveSummary:
    from scipy.stats import binomtest

    frame, chose_passive = mixed_pairs(handshakes)
    a_p = frame["A_is_passive"].astype(bool).to_numpy()
    k_passive = np.where(a_p, frame["A_stiffness"], frame["B_stiffness"]).astype(float)
    chosen, discarded = k_passive[chose_passive], k_passive[~chose_passive]
    n_mixed, n_passive = int(len(frame)), int(chose_passive.sum())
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
        ("Active-vs-passive training pairs", str(r.mixed)),
        ("Passive chosen", f"{r.passive_chosen} ({fmt_share(r.passive_chosen, r.mixed)})"),
        ("p (binomial vs 50 %, pooled)", fmt_p(r.p_value)),
        ("Mean k of chosen passive [N/m]", f"{fmt(r.k_chosen, 1)} (n = {r.n_chosen})"),
        ("Mean k of discarded passive [N/m]", f"{fmt(r.k_discarded, 1)} (n = {r.n_discarded})"),
    )
    return Table(
        key="passive",
        title="Passive vs active handshakes",
        columns=("Quantity", "Value"),
        rows=rows,
        notes=(
            f"Definition — {PASSIVE_SHARE}. Stiffness means are over the same pairs. The pooled "
            "p treats trials as independent; the per-subject table tests across subjects.",
        ),
    )
