"""In-silico studies: virtual subjects through the same session runner on the simulator."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml

from quadshake_cli.study.insilico import make_tasks, run_tasks, study_figures
from quadshake_cli.study.protocol import load_protocol
from quadshake_cli.study.virtual_cohort import load_cohort

TINY = Path(__file__).resolve().parents[1] / "data" / "tiny.yaml"


@pytest.fixture(scope="module")
def protocol():
    return load_protocol(TINY)


def answers_of(folder: Path) -> list:
    s = yaml.safe_load((folder / "session.yaml").read_text())
    return [(t["trial"], t["answer"], t["handshakes"]) for t in s["trials"]]


def test_the_same_seed_draws_the_same_subjects(protocol, tmp_path):
    cohort = load_cohort("default")
    a = make_tasks(protocol, cohort, 4, seed=3, sessions_dir=tmp_path)
    b = make_tasks(protocol, cohort, 4, seed=3, sessions_dir=tmp_path)
    c = make_tasks(protocol, cohort, 4, seed=4, sessions_dir=tmp_path)
    assert a == b and a != c
    assert [t.subject for t in a] == ["sim001", "sim002", "sim003", "sim004"]
    assert len({t.seed for t in a}) == 4


@pytest.mark.slow
def test_a_three_subject_study_with_one_failing_subject(protocol, tmp_path):
    cohort = load_cohort("default")
    tasks = make_tasks(protocol, cohort, 3, seed=1, sessions_dir=tmp_path)
    broken = dict(tasks[1].description, hand={**tasks[1].description["hand"], "fingers": 5})
    tasks[1] = dataclasses.replace(tasks[1], description=broken)
    seen = []
    outcomes = run_tasks(tasks, workers=2, on_done=seen.append)
    assert [o.subject for o in outcomes] == ["sim001", "sim002", "sim003"]
    assert [o.ok for o in outcomes] == [True, False, True]
    assert outcomes[1].attempts == 2 and "fingers" in outcomes[1].error
    assert len(seen) == 3
    for good in ("sim001", "sim003"):
        s = yaml.safe_load((tmp_path / good / "session.yaml").read_text())
        assert s["status"] == "complete" and s["simulated"] and s["pilot"]
        assert s["answers"] == {"training": 2, "optimized": 1, "validation": 1}
        assert len(list((tmp_path / good / "handshakes").glob("*.csv"))) == 2 * 2 + 1 + 2
        assert "ideal_point" in s["metadata"]["virtual_subject"]
    figures = study_figures(outcomes)["subjects"]
    assert [r["subject"] for r in figures] == ["sim001", "sim003"]
    assert all(r["regret"] >= 0 and r["distance"] >= 0 for r in figures)
    # The same seed gives the same records: rerun subject 1 alone elsewhere.
    again = tmp_path / "again"
    again.mkdir()
    rerun = run_tasks([dataclasses.replace(tasks[0], sessions_dir=str(again))], workers=1)
    assert rerun[0].ok
    assert answers_of(again / "sim001") == answers_of(tmp_path / "sim001")
    first = sorted((tmp_path / "sim001" / "handshakes").glob("*.csv"))
    second = sorted((again / "sim001" / "handshakes").glob("*.csv"))
    assert [p.read_bytes() for p in first] == [p.read_bytes() for p in second]


def test_each_protocol_on_its_own_has_means_with_intervals():
    from quadshake_cli.study.compare import summarize

    good = [
        {
            "regret": 0.01 * i,
            "distance": 0.1,
            "validation_wins": 5,
            "validation_pairs": 6,
            "rating": "happy",
        }
        for i in range(20)
    ]
    bad = [
        {
            "regret": 0.5 + 0.01 * i,
            "distance": 0.4,
            "validation_wins": 2,
            "validation_pairs": 6,
            "rating": "neutral",
        }
        for i in range(20)
    ]
    g, b = summarize("good", good, 0), summarize("bad", bad, 0)
    assert g.regret.mean == pytest.approx(0.095) and g.regret.low <= 0.095 <= g.regret.high
    assert g.regret.high < b.regret.low  # separated intervals
    assert g.win_rate.mean == pytest.approx(5 / 6) and b.satisfaction["neutral"].mean == 1.0
    from quadshake_cli.study.compare import marginal_table

    table = marginal_table([b, g])  # in the order given: no rank from marginal intervals
    assert [row[0] for row in table.rows] == ["bad", "good"]
    assert table.rows[1][2] == g.regret.text(4) and "[" in table.rows[1][2]


def test_cohort_errors_name_the_key(tmp_path):
    from quadshake_cli.study.virtual_cohort import CohortError

    data = yaml.safe_load((Path(load_cohort("default").source)).read_text())
    data["groups"]["female"] = 0.9
    bad = tmp_path / "c.yaml"
    bad.write_text(yaml.safe_dump(data))
    with pytest.raises(
        CohortError, match="groups: found shares summing to 1.46, expected a sum of 1"
    ):
        load_cohort(bad)
    data = yaml.safe_load((Path(load_cohort("default").source)).read_text())
    data["hand"]["mass_kg"] = {"dist": "uniform", "low": 2.0, "high": 1.0}
    bad.write_text(yaml.safe_dump(data))
    with pytest.raises(CohortError, match="hand.mass_kg.low"):
        load_cohort(bad)


def test_leaders_cohort_draws_people_who_lead_and_the_default_draws_as_before(tmp_path):
    from quadshake_cli.study.responders import VirtualSubject
    from quadshake_cli.study.virtual_cohort import CohortError

    ranges = load_protocol("chappuis2024").ranges
    default, leaders = load_cohort("default"), load_cohort("leaders")
    assert default.lead_share == 0.0 and leaders.lead_share == 1.0
    drawn = [default.draw(np.random.default_rng(7), ranges) for _ in range(2)]
    led = leaders.draw(np.random.default_rng(7), ranges)
    assert drawn[0] == drawn[1] and drawn[0]["leads"] is False and led["leads"] is True
    # the leaders are the default's people, drawn from the same numbers, who lead
    assert {k: v for k, v in led.items() if k != "leads"} == {
        k: v for k, v in drawn[0].items() if k != "leads"
    }
    subject = VirtualSubject.from_description(1, led, ranges)
    assert subject.user.leads and subject.describe()["leads"] is True
    data = yaml.safe_load((Path(default.source)).read_text())
    data["preference"]["lead_share"] = 1.5
    bad = tmp_path / "c.yaml"
    bad.write_text(yaml.safe_dump(data))
    with pytest.raises(CohortError, match="preference.lead_share: found 1.5"):
        load_cohort(bad)


def choices_of(summary: dict) -> dict:
    """What the learner and the subject decided: everything but times and recordings."""
    timeless = [{k: v for k, v in b.items() if k != "t"} for b in summary["beliefs"]]
    trials = [{k: v for k, v in t.items() if k != "recordings"} for t in summary["trials"]]
    optimum = {k: v for k, v in summary["optimum"].items() if k != "t"}
    return {
        "candidates": summary["candidates"],
        "trials": trials,
        "beliefs": timeless,
        "optimum": optimum,
        "rating": summary["rating"],
        "validation": summary["validation"],
        "answers": summary["answers"],
    }


@pytest.mark.slow
def test_both_physics_give_the_same_answers_plans_optimum_and_rating(protocol, tmp_path):
    from quadshake_cli.study.compact import read_study_file
    from quadshake_cli.study.insilico import run_study

    cohort = load_cohort("default")
    physical = make_tasks(protocol, cohort, 2, seed=11, sessions_dir=tmp_path / "pb")
    free = make_tasks(protocol, cohort, 2, 11, tmp_path / "none", physics="none")
    assert [dataclasses.replace(t, sessions_dir="", physics="") for t in physical] == [
        dataclasses.replace(t, sessions_dir="", physics="") for t in free
    ]  # the same people
    with_physics = run_study(physical, workers=1)
    without = run_study(free, workers=1)
    assert all(o.ok for o in with_physics + without)
    stored = read_study_file(tmp_path / "none")
    for a, b in zip(with_physics, without, strict=True):
        on_disk = yaml.safe_load((tmp_path / "pb" / a.subject / "session.yaml").read_text())
        assert choices_of(on_disk) == choices_of(a.summary) == choices_of(b.summary)
        assert choices_of(stored[b.subject]) == choices_of(b.summary)
        assert len(on_disk["trials"]) == 2 + 1 + 1 and on_disk["rating"] in (
            "happy",
            "neutral",
            "displeased",
        )
        # the physics only adds recordings, and the records say which physics made them
        assert on_disk["backend"] == "sim" and on_disk["metadata"]["physics"] == "pybullet"
        assert b.summary["backend"] == "instant" and b.summary["metadata"]["physics"] == "none"
        csvs = [r["csv"] for t in on_disk["trials"] for r in t["recordings"]]
        assert len(csvs) == 7 and all(
            len((tmp_path / "pb" / a.subject / c).read_text().splitlines()) > 100 for c in csvs
        )
        assert [r["csv"] for t in b.summary["trials"] for r in t["recordings"]] == [None] * 7
        assert all(r["grasp_s"] > 0 for t in on_disk["trials"] for r in t["recordings"])


def test_a_sessions_folder_belongs_to_one_study(protocol, tmp_path):
    from quadshake_cli.study.errors import SessionExists
    from quadshake_cli.study.insilico import claim_folder, study_manifest

    cohort = load_cohort("default")
    manifest = study_manifest(protocol, cohort, 3, "none")
    assert claim_folder(tmp_path / "a", manifest) is False  # new: made this study's
    assert claim_folder(tmp_path / "a", manifest) is True  # the same study: continue it
    for key, value in (("physics", "pybullet"), ("seed", 4)):
        with pytest.raises(SessionExists, match=f"holds a study with {key}"):
            claim_folder(tmp_path / "a", {**manifest, key: value})
    leaders = study_manifest(protocol, load_cohort("leaders"), 3, "none")
    with pytest.raises(SessionExists, match="holds a study with cohort"):
        claim_folder(tmp_path / "a", leaders)
    (tmp_path / "old" / "sim001").mkdir(parents=True)  # records of no known study
    with pytest.raises(SessionExists, match="of no known study"):
        claim_folder(tmp_path / "old", manifest)
    assert not (tmp_path / "old" / "study.json").exists()


@pytest.mark.slow
def test_a_subject_killed_before_its_first_event_starts_again_and_is_kept_aside(protocol, tmp_path):
    from quadshake_cli.study.insilico import run_study

    tasks = make_tasks(protocol, load_cohort("default"), 1, seed=6, sessions_dir=tmp_path)
    (tmp_path / "sim001" / "handshakes").mkdir(parents=True)  # kill -9 after mkdir
    outcomes = run_study(tasks, workers=1)
    assert outcomes[0].ok and outcomes[0].attempts == 1
    assert (tmp_path / "sim001.partial-1" / "handshakes").is_dir()  # set aside, not deleted
    s = yaml.safe_load((tmp_path / "sim001" / "session.yaml").read_text())
    assert s["status"] == "complete" and s["resumes"] == []
