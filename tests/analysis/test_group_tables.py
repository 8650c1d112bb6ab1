"""Tables II and III on the hand-built study (conftest): means known by construction."""

from __future__ import annotations

import numpy as np

from quadshake_cli.analysis.group_tables import metrics_by_category, optimized_parameters


def _cell_mean(cell: str) -> float:
    return float(cell.split(" ± ")[0])


def test_table_ii_means_per_group(study, spec):
    _, subjects = study
    table = optimized_parameters(subjects)
    assert table.columns == ("Parameter", "Female", "Male", "Total")
    amp = table.rows[0]
    fem = [v[1] for v in spec.SUBJECTS.values() if v[0] == "female"]
    male = [v[1] for v in spec.SUBJECTS.values() if v[0] == "male"]
    assert _cell_mean(amp[1]) == np.mean(fem)
    assert _cell_mean(amp[2]) == np.mean(male)
    assert _cell_mean(amp[3]) == np.mean(fem + male)
    assert amp[3].endswith(f"{np.std(fem + male, ddof=1):.2f}")


def test_table_iii_means_per_category_and_group(study, spec):
    handshakes, _ = study
    table = metrics_by_category(handshakes)
    assert table.columns[2:] == ("Learning phase", "Testing", "Optimized")
    rows = {(r[0], r[1]): r for r in table.rows}
    for cat_index, cat in enumerate(("learning", "testing", "optimized")):
        for g, label in (("female", "F"), ("male", "M")):
            cell = rows[("Amplitude error [%]", label)][2 + cat_index]
            assert _cell_mean(cell) == spec.BASE[cat][g]
            torque = rows[("Mean torque [N·m]", label)][2 + cat_index]
            assert _cell_mean(torque) == spec.BASE[cat][g] / 20
        total = rows[("Amplitude error [%]", "T")][2 + cat_index]
        assert _cell_mean(total) == np.mean(list(spec.BASE[cat].values()))


def test_table_iii_std_and_passive_exclusion(study, spec):
    handshakes, _ = study
    table = metrics_by_category(handshakes)
    rows = {(r[0], r[1]): r for r in table.rows}
    # learning, female: 18 active values per subject ×2 subjects = 36 values of 60 ± 4
    expected = np.std([60 + spec.SPREAD] * 18 + [60 - spec.SPREAD] * 18, ddof=1)
    assert rows[("Amplitude error [%]", "F")][2] == f"60.00 ± {expected:.2f}"
    assert any("8 passive" in n for n in table.notes)


def test_undisclosed_column_appears_only_when_present(study):
    handshakes, subjects = study
    assert "Undisclosed" not in optimized_parameters(subjects).columns
    subjects.loc[0, "group"] = "undisclosed"
    assert "Undisclosed" in optimized_parameters(subjects).columns
    handshakes.loc[handshakes["subject"] == "01", "group"] = "undisclosed"
    groups = {r[1] for r in metrics_by_category(handshakes).rows}
    assert groups == {"F", "M", "U", "T"}


def test_frequency_flags_are_counted_in_the_notes(study):
    handshakes, _ = study
    handshakes["frequency_flag"] = False
    handshakes.loc[:2, "frequency_flag"] = True
    notes = metrics_by_category(handshakes).notes
    assert any(n.startswith("3 handshake(s) flagged") for n in notes)
