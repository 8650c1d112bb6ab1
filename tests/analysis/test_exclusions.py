from __future__ import annotations

import numpy as np
import pytest

from quadshake_cli.analysis.exclusions import (
    ExclusionError,
    ExclusionRule,
    apply_exclusions,
    exclusions_table,
    find_exclusions,
    load_exclusion_rules,
)
from quadshake_cli.analysis.report import study_tables
from quadshake_cli.analysis.within_subject import compare


def raise_torque(handshakes, subject: str, factor: float):
    mask = (handshakes["subject"] == subject) & (handshakes["category"] == "optimized")
    handshakes.loc[mask, "mean_abs_torque_nm"] *= factor


def test_the_papers_kind_of_rule_finds_subjects_whose_torque_rose(study):
    handshakes, _ = study
    # female learning torque 3.0 N·m, optimized 1.0: ×4 → 4.0 (+33 %); ×6 → 6.0 (+100 %)
    raise_torque(handshakes, "01", 4.0)
    raise_torque(handshakes, "02", 6.0)
    found = find_exclusions(
        handshakes, [ExclusionRule("mean_abs_torque_nm", optimized_increase_pct=50)]
    )
    assert [(e.metric, e.subject) for e in found] == [("mean_abs_torque_nm", "02")]
    assert "+100 %" in found[0].reason
    kept = apply_exclusions(handshakes, found)
    assert kept.loc[kept["subject"] == "02", "mean_abs_torque_nm"].isna().all()
    assert kept.loc[kept["subject"] == "02", "dtw_m"].notna().all()  # other metrics stay
    assert handshakes["mean_abs_torque_nm"].notna().all()  # the input is not changed
    assert compare(kept, "mean_abs_torque_nm").n_subjects == 3


def test_named_subjects_and_the_report(study, tmp_path):
    handshakes, subjects = study
    file = tmp_path / "exclusions.yaml"
    file.write_text(
        "mean_abs_torque_nm:\n"
        "  - optimized_increase_pct: 50\n"
        "dtw_m:\n"
        "  - subjects: ['04', '99']\n"
        "    reason: moved away from the robot\n"
    )
    rules = load_exclusion_rules(file)
    assert len(rules) == 2 and rules[1].subjects == ("04", "99")
    tables = {t.key: t for t in study_tables(handshakes, subjects, rules)}
    assert tables["exclusions"].rows == (("DTW [m]", "04", "moved away from the robot"),)
    # Table III's DTW total now lacks subject 04: its optimized mean is the others'
    within = {r[0]: r for r in tables["within_subject"].rows}
    assert within["DTW [m]"][1] == "3" and within["Mean torque [N·m]"][1] == "4"
    assert any("DTW [m]: left out 1 subject(s) (04)" in n for n in tables["within_subject"].notes)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("torque: []\n", "not a metric"),
        ("dtw_m: {a: 1}\n", "a list of rules"),
        ("dtw_m:\n  - subjects: ['01']\n", "say why"),
        ("dtw_m:\n  - optimized_increase_pct: -5\n", "a number ≥ 0"),
        ("dtw_m:\n  - everyone: true\n", "unknown key 'everyone'"),
        ("[1, 2]\n", "a mapping"),
    ],
)
def test_a_bad_exclusions_file_is_one_clear_line(tmp_path, text, message):
    file = tmp_path / "exclusions.yaml"
    file.write_text(text)
    with pytest.raises(ExclusionError, match=message) as info:
        load_exclusion_rules(file)
    assert "\n" not in str(info.value) and str(file) in str(info.value)


def test_no_rules_no_exclusions(study, tmp_path):
    handshakes, _ = study
    assert load_exclusion_rules(tmp_path / "absent.yaml") == []
    table = exclusions_table(find_exclusions(handshakes, []), [])
    assert table.rows == () and "every subject counts" in table.notes[0]
    assert np.isfinite(handshakes["mean_abs_torque_nm"]).all()
