"""``soak``: the realtime graph's memory, streams and gaps, reported over a short run."""

from __future__ import annotations

import os
import re

import pytest

from soccer_bringup.soak import longest_gap, resident_mb, soak

pytestmark = [pytest.mark.ros, pytest.mark.timeout(180)]


def test_gaps_and_resident_memory() -> None:
    assert longest_gap([0.0, 0.1, 0.35, 0.4]) == pytest.approx(0.25)
    assert longest_gap([1.0]) == 0.0
    assert 1.0 < resident_mb(os.getpid()) < 10_000.0
    assert resident_mb(2**22 + 12345) is None  # no such process


def test_a_short_soak_reports_every_process_and_stream(ros_domain: int) -> None:
    status, report = soak(0.25, 2.0)
    assert status == 0, report
    for name in ('learner_node', 'worldmodel_node', 'field_view', 'sim_node'):
        assert re.search(rf'{name} +[\d.]+ MB at the start, +[\d.]+ MB at the end', report)
    rates = dict(re.findall(r'(\w+) ([\d.]+) Hz', report))
    assert set(rates) == {'world_model', 'world_state', 'command', 'field_markers'}
    assert all(float(r) == pytest.approx(10.0, rel=0.1) for r in rates.values()), report
    gap = int(re.search(r'longest gap between world models: (\d+) ms', report)[1])
    assert 0 < gap < 1000, report
