"""Every job a random number does, named once: the registry of seed purposes.

A Generator is seeded by (seed, purpose, *index): a subject's (or a study's) seed, one purpose
from :class:`Purpose`, and whatever indexes the draw (a trial, a subject, the number of answers).
Two jobs never share a purpose, so no draw depends on how many numbers another job took; resume
reproducibility rests on these values, so a value is never changed once sessions were made with it.
"""

from __future__ import annotations

from enum import IntEnum

import numpy as np


class Purpose(IntEnum):
    """The purpose mixed into a seed. Values are historical (kept so old sessions resume alike)."""

    CANDIDATES = 1  #: the subject's random candidate handshakes
    TRAINING_ORDER = 2  #: which candidate of a training pair is shown first (per trial)
    VALIDATION = 3  #: the order of the validation pairs and of their two sides
    BELIEF = 7  #: the belief's samples after n answers (per number of answers)
    QUERY = 11  #: the choice of the next training pair (per trial)
    VIRTUAL_HAND = 0x4A1D  #: a virtual subject's hand (grip, tug, own oscillation)
    VIRTUAL_PREFERENCES = 0x5EED  #: a virtual subject's hidden preferences
    RATING_REFERENCE = 0xA7E  #: the random handshakes a virtual subject's rating is judged among
    SIM_TRIAL_VARIATION = 0x51A  #: the simulator's trial-to-trial variation of the hand
    STUDY_SUBJECT = 0x5C0  #: a simulated study's subject seeds (per subject)
    PROTOCOL_BOOTSTRAP = 0xB007  #: `simulate compare`: one protocol's bootstrap intervals
    PAIRED_BOOTSTRAP = 0xD1FF  #: `simulate compare`: the bootstrap of paired protocol differences


class EmulatorPurpose(IntEnum):
    """The purpose mixed into an emulated Go1's own seed (``robot emulate --seed``), not a subject's.

    A separate registry: its values are historical and overlap :class:`Purpose`'s small ones, which
    is harmless because the two are never mixed into the same seed (a robot's vs a person's)."""

    PLANT = 1  #: the emulated robot's PyBullet plant (its hand's trial-to-trial variation)


def generator(seed: int, purpose: Purpose | EmulatorPurpose, *index: int) -> np.random.Generator:
    """The Generator for ``purpose`` under ``seed`` (and an optional index, e.g. the trial)."""
    return np.random.default_rng([int(seed), int(purpose), *(int(i) for i in index)])
