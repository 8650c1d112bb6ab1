from pathlib import Path

import pytest
import yaml

TINY = Path(__file__).resolve().parents[1] / "data" / "tiny.yaml"


@pytest.mark.slow
def test_simulate_leaves_sessions_and_their_report(cli, tmp_path: Path):
    out = tmp_path / "study"
    r = cli("simulate", "--subjects", "2", "--protocol", str(TINY), "--out", str(out),
            "--workers", "2", "--seed", "3")  # fmt: skip
    assert r.code == 0, r.err
    assert "2 of 2 subjects complete" in r.err
    for sid in ("sim001", "sim002"):
        s = yaml.safe_load((out / "sessions" / sid / "session.yaml").read_text())
        assert s["status"] == "complete" and s["simulated"] and s["pilot"]
    assert (out / "report" / "handshakes.csv").is_file() and (
        out / "report" / "tables.md"
    ).is_file()
    again = cli("simulate", "--subjects", "1", "--protocol", str(TINY), "--out", str(out))
    assert again.code == 5 and "choose a new --out" in again.err  # never overwritten


@pytest.mark.slow
def test_compare_ranks_two_protocols_with_intervals(cli, tmp_path: Path):
    variant = tmp_path / "tiny-infogain.yaml"
    variant.write_text(
        f"base: {TINY}\nname: tiny-infogain\ntraining: {{query: information_gain}}\n"
    )
    out = tmp_path / "cmp"
    r = cli("simulate", "compare", str(TINY), str(variant), "--subjects", "2", "--out", str(out),
            "--workers", "2", "--seed", "5")  # fmt: skip
    assert r.code == 0, r.err
    table = (out / "comparison.md").read_text().splitlines()
    assert table[0].startswith("| rank | protocol | subjects | regret")
    rows = table[2:]
    assert {row.split(" | ")[1] for row in rows} == {"tiny-test", "tiny-infogain"}
    assert [row.split(" | ")[0] for row in rows] == ["| 1", "| 2"]
    assert all("[" in row.split(" | ")[3] for row in rows)  # an interval beside each mean
    assert (out / "1-tiny-test" / "sessions" / "sim001").is_dir()


def test_compare_needs_two_protocols(cli):
    r = cli("simulate", "compare", str(TINY))
    assert r.code == 2 and "at least two protocols" in r.err
