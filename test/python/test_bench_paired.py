"""Paired-seed statistics of ``bench table1``: bootstrap intervals and the statistics table."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bodyguards.bench.paired import bootstrap_mean_interval, paired_difference
from bodyguards.bench.table1 import STALL_S, statistics_markdown, table1_specs

WORLD = "tiny_corridor"


def test_the_interval_holds_the_mean_and_narrows_with_more_samples():
    rng = np.random.default_rng(1)
    few = rng.normal(10.0, 5.0, 8)
    many = rng.normal(10.0, 5.0, 200)
    low_f, high_f = bootstrap_mean_interval(few)
    low_m, high_m = bootstrap_mean_interval(many)
    assert low_f <= few.mean() <= high_f
    assert low_m <= many.mean() <= high_m
    assert high_m - low_m < high_f - low_f
    assert bootstrap_mean_interval(few) == (low_f, high_f)  # seeded: the same table every time


def test_a_constant_difference_has_a_point_interval():
    diff = paired_difference({0: 15.0, 1: 25.0, 2: 35.0}, {0: 10.0, 1: 20.0, 2: 30.0})
    assert (diff.pairs, diff.mean, diff.low, diff.high) == (3, 5.0, 5.0, 5.0)
    assert diff.format() == "+5 [+5, +5]"


def test_only_seeds_both_have_are_paired():
    diff = paired_difference({0: 1.0, 1: 2.0, 3: float("nan")}, {1: 1.0, 2: 5.0, 3: 1.0})
    assert diff.pairs == 1 and diff.mean == 1.0
    assert paired_difference({0: 1.0}, {1: 1.0}) is None


@pytest.mark.parametrize("values, level", [([], 0.95), ([1.0], 1.0), ([1.0], 0.0)])
def test_bad_arguments_are_rejected(values, level):
    with pytest.raises(ValueError):
        bootstrap_mean_interval(values, level)


def _row(method, seed, reach, status="reached", stall=0.0, rules=None, dist=12.0, back=1.0):
    return {"world": WORLD, "method": method, "robots": 1, "seed": seed, "overrides": None, "status": status,
            "safety_violations": 0, "find_time_s": reach - 5, "reach_time_s": reach if status == "reached" else None,
            "operator_distance_m": dist, "shortest_safe_path_m": 10.0, "operator_backtrack_m": back,
            "longest_stall_s": stall,
            "return_events_by_rule": json.dumps(rules or {})}


def test_the_statistics_table_pairs_seeds_and_counts_stalls_and_rules():
    specs = table1_specs([WORLD], ["bodyguards", "etc"], [1], 3)
    rows = [
        _row("bodyguards", 0, 100, rules={"optimisation": 3, "contact": 1}),
        _row("bodyguards", 1, 110, rules={"optimisation": 1}),
        _row("bodyguards", 2, 120, stall=STALL_S + 1, rules={"news": 1, "contact": 1}),
        _row("etc", 0, 130, rules={"news": 2}), _row("etc", 1, 150, dist=15.0, back=4.0),
        _row("etc", 2, 0, status="timeout", stall=3000.0),
    ]
    lines = statistics_markdown(rows, specs).splitlines()
    cells = {row[2]: row[3:] for row in ([c.strip() for c in line.strip("|").split("|")] for line in lines[4:6])}
    # Runs, Success, Viol., mean, median, delta, stall rate, dist ratio, backtrack, find, returns by optimisation
    assert cells["Ours"] == ["3", "3/3", "0.0", "110", "110", "--", "33%", "1.20", "1", "105", "57% of 7"]
    assert cells["ETC"][:5] == ["3", "2/3", "0.0", "140", "140"]
    assert cells["ETC"][5] == "+35 [+30, +40] (2)"  # seeds 0 and 1: +30 and +40
    assert cells["ETC"][6:] == ["33%", "1.35", "2", "135", "0% of 2"]  # backtrack: (1 + 4) / 2, reached runs


def test_table1_runs_every_method_of_the_table_by_default():
    from bodyguards import cli
    from bodyguards.bench.table1 import DISPLAY_NAMES
    from bodyguards.strategy.registry import METHODS

    args = cli.build_parser().parse_args(["bench", "table1"])
    assert "etc-literal" in args.methods and args.methods[0] == "bodyguards"
    assert set(args.methods) <= set(METHODS) and set(args.methods) <= set(DISPLAY_NAMES)
