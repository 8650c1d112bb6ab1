from __future__ import annotations

import math

import pytest

from quadshake_cli.analysis.table import Table, fmt, fmt_mean_std, fmt_p, fmt_share


def test_mean_std_uses_sample_std_and_skips_nan():
    assert fmt_mean_std([1.0, 3.0, math.nan]) == "2.00 ± 1.41"
    assert fmt_mean_std([5.0]) == "5.00 ± –"
    assert fmt_mean_std([math.nan]) == "–"


def test_number_formats():
    assert fmt(math.nan) == "–" and fmt(1.234, 1) == "1.2"
    assert fmt_p(0.0004) == "< 0.001" and fmt_p(0.0456) == "0.046"
    assert fmt_share(1, 3) == "33.3 %" and fmt_share(0, 0) == "–"


def test_rows_must_match_columns():
    with pytest.raises(ValueError, match="2 cells"):
        Table("k", "t", ("a", "b", "c"), (("1", "2"),))


def test_a_table_refuses_two_columns_of_one_name() -> None:
    import pytest

    from quadshake_cli.analysis.table import Table

    with pytest.raises(ValueError, match="repeated"):
        Table("mixed", "t", ("Metric", "p", "p"), (("a", "1", "2"),))
