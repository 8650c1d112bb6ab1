"""A toy study written in the session runner's layout, for benchmarks and end-to-end dry runs.

The files go through the records' own writers (`records.recording.write_recording`,
`records.summary_file.write_summary`): the CSVs and session.yaml are those a session writes.

Every summary is marked ``pilot: true, simulated: true``. Each toy person has a hidden preferred
handshake, moves their hand at it, chooses the closer handshake of a pair (softmax on a scaled
distance) and rates the optimum by its distance from the preference.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from quadshake_cli.analysis.synthetic import ToyHand, synthetic_frame
from quadshake_cli.records.layout import HANDSHAKES_DIR, SESSION_FILE
from quadshake_cli.records.recording import Recording, write_recording
from quadshake_cli.records.summary_file import write_summary

GRASP_S = 0.4  # s: synthetic_frame's default wait before the shake

RANGES = {"amplitude_cm": (1.0, 10.0), "frequency_hz": (1.0, 3.5), "stiffness": (30.0, 200.0)}
PERTURBATIONS = (
    ("amplitude_cm", -2.0),
    ("amplitude_cm", 2.0),
    ("frequency_hz", -0.5),
    ("frequency_hz", 0.5),
    ("stiffness", -40.0),
    ("stiffness", 40.0),
)
CHOICE_TEMPERATURE = 0.08


def _distance(h: dict[str, float], pref: dict[str, float]) -> float:
    """Range-scaled Euclidean distance of a handshake from a preference."""
    return math.sqrt(sum(((h[p] - pref[p]) / (hi - lo)) ** 2 for p, (lo, hi) in RANGES.items()))


def _choose(a: dict, b: dict, pref: dict, rng: np.random.Generator) -> str:
    gap = (_distance(b, pref) - _distance(a, pref)) / CHOICE_TEMPERATURE
    return "A" if rng.random() < 1.0 / (1.0 + math.exp(-gap)) else "B"


def _perform(folder: Path, name: str, slot: str, h: dict, hand: ToyHand, rng) -> dict:
    frame = synthetic_frame(h["amplitude_cm"], h["frequency_hz"], h["stiffness"], hand, rng)
    csv = f"{HANDSHAKES_DIR}/{name}.csv"
    write_recording(folder / csv, Recording.from_frame(frame, grasp_s=GRASP_S))
    return {"slot": slot, "csv": csv, "grasp_s": GRASP_S, "replay": 0}


def _candidates(rng: np.random.Generator) -> list[dict[str, float]]:
    active = [
        {
            "amplitude_cm": round(float(rng.uniform(1, 10)), 1),
            "frequency_hz": round(float(rng.uniform(1, 3.5)), 2),
            "stiffness": float(round(rng.uniform(30, 200))),
        }
        for _ in range(12)
    ]
    passive = [
        {"amplitude_cm": 0.0, "frequency_hz": 0.0, "stiffness": k} for k in (30.0, 115.0, 200.0)
    ]
    return active + passive


def _subject(folder: Path, sid: str, rng, training_pairs: int, validation_pairs: int) -> dict:
    """Write one subject's CSVs; return its session summary."""
    (folder / HANDSHAKES_DIR).mkdir(parents=True, exist_ok=True)
    group = ("female", "male", "undisclosed")[int(rng.choice(3, p=[0.45, 0.45, 0.1]))]
    pref = {
        "amplitude_cm": float(rng.uniform(3, 7)),
        "frequency_hz": float(rng.uniform(1.5, 2.8)),
        "stiffness": float(rng.uniform(60, 140)),
    }
    hand = ToyHand(pref["amplitude_cm"] / 100.0, pref["frequency_hz"], float(rng.normal(0.2, 0.3)))
    candidates = _candidates(rng)
    trials, beliefs = [], []
    start = {p: float(rng.uniform(lo, hi)) for p, (lo, hi) in RANGES.items()}
    for t in range(1, training_pairs + 1):
        i, j = (int(v) for v in rng.choice(len(candidates), size=2, replace=False))
        tid = f"T{t:02d}"
        hs = {"A": candidates[i], "B": candidates[j]}
        recs = [_perform(folder, f"{tid}{slot}", slot, h, hand, rng) for slot, h in hs.items()]
        answer = _choose(hs["A"], hs["B"], pref, rng)
        trials.append(
            {
                "trial": tid,
                "phase": "training",
                "answer": answer,
                "handshakes": hs,
                "candidates": [i, j],
                "recordings": recs,
            }
        )
        w = t / training_pairs
        beliefs.append(
            {"answers": t, "best": {p: (1 - w) * start[p] + w * pref[p] for p in RANGES}}
        )
    optimum = {
        "amplitude_cm": round(float(np.clip(pref["amplitude_cm"] + rng.normal(0, 0.7), 3, 8)), 1),
        "frequency_hz": round(float(np.clip(pref["frequency_hz"] + rng.normal(0, 0.2), 1.5, 3)), 2),
        "stiffness": float(round(np.clip(pref["stiffness"] + rng.normal(0, 15), 70, 160))),
    }
    d = _distance(optimum, pref)
    rating = "happy" if d < 0.08 else "neutral" if d < 0.16 else "displeased"
    trials.append(
        {
            "trial": "OPT",
            "phase": "optimized",
            "answer": rating,
            "handshakes": {"O": optimum},
            "recordings": [_perform(folder, "OPT", "O", optimum, hand, rng)],
        }
    )
    wins = 0
    for v, index in enumerate(rng.permutation(len(PERTURBATIONS))[:validation_pairs], start=1):
        param, delta = PERTURBATIONS[int(index)]
        alt = {**optimum, param: optimum[param] + delta}
        opt_slot = "A" if rng.random() < 0.5 else "B"
        hs = {"A": optimum, "B": alt} if opt_slot == "A" else {"A": alt, "B": optimum}
        tid = f"V{v:02d}"
        recs = [_perform(folder, f"{tid}{slot}", slot, h, hand, rng) for slot, h in hs.items()]
        answer = _choose(hs["A"], hs["B"], pref, rng)
        wins += answer == opt_slot
        trials.append(
            {
                "trial": tid,
                "phase": "validation",
                "answer": answer,
                "handshakes": hs,
                "optimized_slot": opt_slot,
                "alternative": {"parameter": param, "delta": delta},
                "recordings": recs,
            }
        )
    return {
        "subject": sid,
        "status": "complete",
        "pilot": True,
        "simulated": True,
        "responder": "synthetic",
        "backend": "none",
        "seed": int(rng.integers(2**31)),
        "metadata": {"group": group},
        "trials": trials,
        "beliefs": beliefs,
        "optimum": {"handshake": optimum},
        "rating": rating,
        "validation": {"pairs": validation_pairs, "optimized_wins": int(wins)},
    }


def write_synthetic_study(
    root: Path,
    n_subjects: int,
    rng: np.random.Generator,
    *,
    training_pairs: int = 10,
    validation_pairs: int = 6,
) -> list[Path]:
    """Write ``n_subjects`` toy sessions (session.yaml + handshakes/*.csv) under root.

    With the defaults each subject has 2·10 + 1 + 2·6 = 33 handshakes. Returns the subject folders.
    """
    folders = []
    for n in range(1, n_subjects + 1):
        sid = f"{n:02d}"
        folder = Path(root) / sid
        summary = _subject(folder, sid, rng, training_pairs, validation_pairs)
        write_summary(folder / SESSION_FILE, summary)
        folders.append(folder)
    return folders
