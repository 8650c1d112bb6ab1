"""Benchmark of quadshake_cli.learning: update speed beside an APReL-style reference, posterior
accuracy against a brute-force posterior, what a wrong β costs, and an in-silico study (whole
sessions through the study's session runner without physics, one per learner variant).

    .venv/bin/python bench/bench_learning.py            # full (about 6 min of CPU)
    .venv/bin/python bench/bench_learning.py --quick    # short version
    .venv/bin/python bench/bench_learning.py --markdown out.md   # also write the tables

Every subject has a fixed seed; the same command prints the same accuracy figures (times vary).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # tiny matrices: threads only add jitter

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from quadshake_cli.handshake.params import ParameterRanges
from quadshake_cli.learning import (
    IdealPointBelief,
    LinearBelief,
    SimulatedUser,
    features,
    optimum,
    pair_diversity,
)
from quadshake_cli.learning.training_loop import paper_candidates, run_training
from quadshake_cli.learning.user_model import Answer, AnswerArrays

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from support.dense_posterior import dense_sphere_posterior_mean  # noqa: E402 (the tests' oracles)
from support.reference_belief import ReferenceLinearBelief  # noqa: E402

RANGES = ParameterRanges()
SUBJECT_BETA = (
    50.0  # virtual subjects' rationality (the true optimum then wins ~67 % of validation)
)
SUBJECT_LAPSE = 0.05  # probability of a random answer


def table(title: str, header: list[str], rows: list[list[str]]) -> str:
    """A markdown table with a bold title line."""
    lines = [f"**{title}**", "", "| " + " | ".join(header) + " |"]
    lines.append("|" + "|".join("---" for _ in header) + "|")
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def linear_subject(seed: int, beta: float, count: int = 10) -> tuple[np.ndarray, list[Answer]]:
    """A linear-world subject (w uniform on the sphere) answering `count` random candidate pairs."""
    rng = np.random.default_rng(seed)
    w = rng.standard_normal(3)
    w /= np.linalg.norm(w)
    phi = features(paper_candidates(rng, RANGES), RANGES)
    answers = []
    for _ in range(count):
        i, j = rng.choice(len(phi), 2, replace=False)
        p = 1.0 / (1.0 + np.exp(-beta * (phi[i] - phi[j]) @ w))
        answers.append(Answer(phi[i], phi[j], 0 if rng.random() < p else 1))
    return w, answers


def timed_tenth_update(belief, answers: list[Answer], cpu: list[float] | None = None) -> float:
    """Add answers 1–9, then return the wall seconds the 10th update takes (CPU seconds of this
    process appended to `cpu`: other jobs on the machine inflate wall time, not CPU time)."""
    for a in answers[:9]:
        belief.update(a.phi_a, a.phi_b, a.preferred)
    start, start_cpu = time.perf_counter(), time.process_time()
    belief.update(answers[9].phi_a, answers[9].phi_b, answers[9].preferred)
    if cpu is not None:
        cpu.append(time.process_time() - start_cpu)
    return time.perf_counter() - start


def reference_tenth_update(answers: list[Answer], seed: int, cpu: list[float]) -> float:
    """The reference's cost depends only on the answers held: give it 9, time the 10th."""
    ref = ReferenceLinearBelief(3, np.random.default_rng(seed))
    ref.answers = list(answers[:9])
    ref._started = True  # noqa: SLF001 — skip the 9 earlier chains, which do not change the cost
    start, start_cpu = time.perf_counter(), time.process_time()
    ref.update(answers[9].phi_a, answers[9].phi_b, answers[9].preferred)
    cpu.append(time.process_time() - start_cpu)
    return time.perf_counter() - start


def ms(values: list[float], q: float) -> float:
    return 1e3 * float(np.percentile(values, q))


def bench_speed(n_ours: int, n_ref: int) -> str:
    names = (
        "ours: linear, resample-move, 100 chains × 20 moves",
        "ours: ideal-point, resample-move",
        "APReL's single chain, likelihood vectorized",
        "reference: APReL's way, answer-by-answer loop",
    )
    wall: dict[str, list[float]] = {n: [] for n in names}
    cpu: dict[str, list[float]] = {n: [] for n in names}
    for s in range(n_ours):
        _, answers = linear_subject(s, 10.0)
        belief = LinearBelief(3, np.random.default_rng(s))
        wall[names[0]].append(timed_tenth_update(belief, answers, cpu[names[0]]))
        belief = IdealPointBelief(3, np.random.default_rng(s))
        wall[names[1]].append(timed_tenth_update(belief, answers, cpu[names[1]]))
    for s in range(n_ref):
        _, answers = linear_subject(s, 10.0)
        belief = LinearBelief(3, np.random.default_rng(s), sampler="single_chain")
        wall[names[2]].append(timed_tenth_update(belief, answers, cpu[names[2]]))
        wall[names[3]].append(reference_tenth_update(answers, s, cpu[names[3]]))
    base_wall, base_cpu = ms(wall[names[0]], 95), ms(cpu[names[0]], 95)
    rows = []
    for name in names:
        w, c = wall[name], cpu[name]
        rows.append(
            [
                name,
                str(len(w)),
                f"{ms(w, 50):.2f}",
                f"{ms(w, 95):.2f}",
                f"{ms(c, 50):.2f}",
                f"{ms(c, 95):.2f}",
                f"{ms(w, 95) / base_wall:.1f}× / {ms(c, 95) / base_cpu:.1f}×",
            ]
        )
    return table(
        "Update time after 10 answers (paper sizes: 100 samples, burn-in 200, thin 20; "
        "target p95 ≤ 3 ms)",
        [
            "implementation",
            "updates",
            "wall p50 ms",
            "wall p95 ms",
            "CPU p50 ms",
            "CPU p95 ms",
            "p95 vs ours (wall / CPU)",
        ],
        rows,
    )


def bench_accuracy(n: int) -> str:
    configs = (
        ("APReL defaults (single chain, = reference)", {"sampler": "single_chain"}),
        ("ours, 100 samples (the protocol default)", {}),
        ("ours, 100 samples, adaptive steps", {"adaptive": True}),
        ("ours, 300 samples", {"samples": 300}),
        ("ours, 1000 samples", {"samples": 1000}),
    )
    rows = []
    for beta in (1.0, 10.0):
        cosines: dict[str, list[float]] = {name: [] for name, _ in configs}
        times: dict[str, list[float]] = {name: [] for name, _ in configs}
        for s in range(n):
            _, answers = linear_subject(1000 + s, beta)
            exact = dense_sphere_posterior_mean(answers, beta, points=200_000)
            for name, kw in configs:
                belief = LinearBelief(3, np.random.default_rng(s), beta=beta, **kw)
                timed_tenth_update(belief, answers, times[name])
                cosines[name].append(float(belief.mean @ exact))
        for name, _ in configs:
            c = np.array(cosines[name])
            rows.append(
                [
                    f"{beta:g}",
                    name,
                    f"{c.mean():.3f}",
                    f"{np.percentile(c, 5):.3f}",
                    f"{ms(times[name], 95):.1f}",
                ]
            )
    return table(
        f"Posterior-mean direction vs a brute-force posterior (200 000 sphere points), "
        f"10 answers, {n} linear subjects per β (learner β = subject β)",
        ["β", "sampler", "mean cosine", "5th pct cosine", "p95 update CPU ms"],
        rows,
    )


def bench_wrong_beta(n: int) -> str:
    rows = []
    for learner_beta in (1.0, 3.0, 10.0, 30.0, 100.0):
        found, cos = [], []
        for s in range(n):
            w, answers = linear_subject(2000 + s, 10.0)
            belief = LinearBelief.from_answers(answers, np.random.default_rng(s), beta=learner_beta)
            phi = features(paper_candidates(np.random.default_rng(2000 + s), RANGES), RANGES)
            found.append(int(np.argmax(phi @ belief.mean)) == int(np.argmax(phi @ w)))
            cos.append(float(belief.mean @ w))
        regret, cover, width = [], [], []
        for s in range(n):
            rng = np.random.default_rng(3000 + s)
            user = SimulatedUser.sample(rng, RANGES, beta=30.0, lapse_rate=0.0)
            belief = IdealPointBelief(3, np.random.default_rng(s), beta=learner_beta)
            run_training(user, belief, paper_candidates(rng, RANGES), 10, "random", rng)
            result = optimum(belief, RANGES, mode="continuous")
            regret.append(user.regret(list(result.parameters.values())))
            ci = belief.credible_intervals(RANGES)
            cover += [
                lo <= t <= hi for (lo, hi), t in zip(ci.values(), user.ideal_point, strict=True)
            ]
            width.append(ci["amplitude_cm"][1] - ci["amplitude_cm"][0])
        rows.append(
            [
                f"{learner_beta:g}",
                f"{100 * np.mean(found):.0f} %",
                f"{np.mean(cos):.2f}",
                f"{np.mean(regret):.4f}",
                f"{100 * np.mean(cover):.0f} %",
                f"{np.mean(width):.1f}",
            ]
        )
    return table(
        f"What a wrong β costs ({n} subjects each; linear subjects have β = 10, ideal-point subjects "
        "β = 30, both answer 10 random pairs)",
        [
            "learner β",
            "linear: best candidate found",
            "linear: cos(w)",
            "ideal-point: regret",
            "ideal-point: 90 % CI coverage",
            "amplitude CI width cm",
        ],
        rows,
    )


def _variant(base, model: str, mode: str, query: str, beta: float):
    """The paper's protocol with another learner (model, optimum, β) and query selection."""
    from quadshake_cli.study.protocol import protocol_from_mapping

    mapping = dict(base.mapping)
    mapping["learner"] = {
        **mapping.get("learner", {}),
        "model": model,
        "optimum": mode,
        "beta": beta,
    }
    mapping["training"] = {**mapping.get("training", {}), "query": query}
    return protocol_from_mapping(mapping, source=f"bench:{model}/{mode}/{query}/β{beta:g}")


def _oracle_wins(user, protocol) -> float:
    """Expected share of the validation pairs the true optimum would win (the study's pairs)."""
    from quadshake_cli.handshake.params import Handshake
    from quadshake_cli.study.candidates import validation_alternatives

    a, f, k = (float(x) for x in user.best_parameters())
    best = Handshake(a, f, k, protocol.ranges.duration_s)
    alts = validation_alternatives(best, protocol)
    params = [[h.amplitude_cm, h.frequency_hz, h.stiffness] for h in (x.handshake for x in alts)]
    return float(np.mean([user.probability_a([a, f, k], p) for p in params]))


def in_silico(n: int) -> str:
    """Whole virtual sessions through the study's session runner without physics
    (study.insilico.run_virtual_subject): the protocol's candidates, query selection, optimum,
    validation pairs and rating, for each learner variant, on the same virtual subjects."""
    from quadshake_cli.study.insilico import run_virtual_subject
    from quadshake_cli.study.protocol import load_protocol
    from quadshake_cli.study.responders import VirtualSubject

    base = load_protocol("chappuis2024")
    rows = []
    variants = (
        ("linear", "candidates"),
        ("ideal_point", "candidates"),
        ("ideal_point", "continuous"),
    )
    people = []
    for s in range(n):
        rng = np.random.default_rng(10_000 + s)
        user = SimulatedUser.sample(
            rng, RANGES, beta=SUBJECT_BETA, lapse_rate=SUBJECT_LAPSE, population="paper"
        )
        people.append((20_000 + s, user))
    for learner_beta in (1.0, SUBJECT_BETA):
        for query in ("random", "information_gain"):
            for model, mode in variants:
                protocol = _variant(base, model, mode, query, learner_beta)
                regret, dist, win, hit, cpu, distinct, passive = [], [], [], [], [], [], []
                for seed, user in people:
                    start = time.process_time()
                    summary = run_virtual_subject(
                        protocol, VirtualSubject(seed, RANGES, user), seed
                    )
                    cpu.append(time.process_time() - start)
                    h = summary["optimum"]["handshake"]
                    x = np.array([h["amplitude_cm"], h["frequency_hz"], h["stiffness"]])
                    regret.append(user.regret(x))
                    dist.append(float(np.linalg.norm(features(x, RANGES) - user.ideal_features)))
                    v = summary["validation"]
                    win.append(v["optimized_wins"] / v["pairs"] if v["pairs"] else np.nan)
                    cands = np.array(
                        [
                            [c["amplitude_cm"], c["frequency_hz"], c["stiffness"]]
                            for c in summary["candidates"]
                        ]
                    )
                    if mode == "candidates":
                        hit.append(
                            int(np.argmax(user.utility(cands))) == summary["optimum"]["candidate"]
                        )
                    pairs = [t["candidates"] for t in summary["trials"] if t["phase"] == "training"]
                    d, p = pair_diversity(pairs, (cands[:, 0] == 0) & (cands[:, 1] == 0))
                    distinct.append(d)
                    passive.append(p)
                rows.append(
                    [
                        f"{learner_beta:g}",
                        query,
                        f"{model} / {mode}",
                        f"{np.mean(regret):.4f}",
                        f"{np.mean(dist):.3f}",
                        f"{100 * np.nanmean(win):.1f} %",
                        f"{100 * np.mean(hit):.0f} %" if mode == "candidates" else "–",
                        f"{np.mean(distinct):.1f}",
                        f"{100 * np.mean(passive):.0f} %",
                        f"{1000 * np.mean(cpu):.0f}",
                    ]
                )
    oracle, random_pick, passive_choice = [], [], []
    for s, (_, user) in enumerate(people):
        rng = np.random.default_rng(10_000 + s)
        cands = paper_candidates(rng, RANGES)
        oracle.append(_oracle_wins(user, base))
        random_pick.append(user.regret(cands[rng.integers(len(cands))]))
        passive_choice += [
            user.probability_a(cands[p], cands[a]) for p in (12, 13, 14) for a in range(12)
        ]
    note = (
        f"\nFor scale: the true optimum would win {100 * np.mean(oracle):.1f} % of the study's "
        f"validation pairs; a random candidate has regret {np.mean(random_pick):.4f}; these subjects "
        f"choose the passive handshake in {100 * np.mean(passive_choice):.0f} % of active-vs-passive "
        "pairs (the paper's: 58 %). Validation win is the share the subjects actually chose in their "
        "sessions' validation pairs.\n"
    )
    return (
        table(
            f"In-silico study through the session runner (physics none): {n} virtual subjects (ideal "
            f"point around the paper's Table II, β = {SUBJECT_BETA:g}, lapse {SUBJECT_LAPSE:g}), the "
            "paper's protocol with each learner",
            [
                "learner β",
                "query",
                "model / optimum",
                "regret",
                "distance to ideal",
                "validation win",
                "best candidate",
                "distinct pairs",
                "passive shown",
                "CPU ms / subject",
            ],
            rows,
        )
        + note
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer subjects, about 30 s")
    parser.add_argument("--markdown", type=Path, help="also write the tables to this file")
    args = parser.parse_args(argv)
    sizes = (
        {"ours": 40, "ref": 4, "acc": 4, "beta": 12, "silico": 20}
        if args.quick
        else {"ours": 200, "ref": 20, "acc": 30, "beta": 100, "silico": 200}
    )
    AnswerArrays.build([], 3, "ignore")  # warm the imports before timing
    started = time.perf_counter()
    parts = []
    for run in (
        lambda: bench_speed(sizes["ours"], sizes["ref"]),
        lambda: bench_accuracy(sizes["acc"]),
        lambda: bench_wrong_beta(sizes["beta"]),
        lambda: in_silico(sizes["silico"]),
    ):
        part = run()
        print(part, flush=True)
        parts.append(part)
    footer = f"({'quick' if args.quick else 'full'} run, {time.perf_counter() - started:.0f} s)"
    print(footer)
    if args.markdown:
        args.markdown.write_text("\n".join(parts) + "\n" + footer + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
