"""Speed-ups must not change results: tiny missions give the summaries stored before them.

``test/data/same_results`` holds the summaries (wall clock and planning times left out) that
the code gave before the planning caches (issue 17). Re-record them only for a change that is
meant to change results: ``python -m bodyguards.bench.same_results record test/data/same_results --pinned``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from bodyguards import core
from bodyguards.bench.same_results import PINNED, run_name, run_one

DATA = Path(__file__).resolve().parents[1] / "data" / "same_results"


@pytest.mark.parametrize("spec", PINNED, ids=run_name)
def test_summary_is_the_stored_one(spec):
    want = json.loads((DATA / f"{run_name(spec)}.json").read_text())
    got, _ = run_one(*spec)
    got = json.loads(json.dumps(got, sort_keys=True))
    assert {k: v for k, v in got.items() if want.get(k) != v} == {}
    assert set(got) == set(want)


def test_cached_results_are_read_only_and_follow_their_input():
    data = np.zeros((20, 20), np.int8)
    data[:, 10] = core.OCCUPIED
    grid = core.GridMap(data, 1.0)
    first = core.distance_field(grid, (2.5, 2.5))
    assert not first.flags.writeable  # a caller cannot change what the next one is given
    assert np.isinf(first[2, 15])
    data[5, 10] = core.FREE  # the same array, changed in place: a new input, a new field
    second = core.distance_field(grid, (2.5, 2.5))
    assert np.isfinite(second[2, 15])
    assert np.isinf(first[2, 15])


def test_inside_disabled_every_call_computes():
    from bodyguards import memo

    grid = core.GridMap(np.zeros((8, 8), np.int8), 1.0)
    with memo.disabled():
        first = core.distance_field(grid, (0.5, 0.5))
        second = core.distance_field(grid, (0.5, 0.5))
    assert first is not second and np.array_equal(first, second)
    assert core.distance_field(grid, (0.5, 0.5)) is core.distance_field(grid, (0.5, 0.5))
