"""Learning-curve pictures and the progress bar of long runs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from learner_node.plots import learning_curve, moving_mean
from learner_node.progress import ProgressBar


def test_moving_mean_averages_the_last_window() -> None:
    assert moving_mean([1, 2, 3, 4, 5], 2).tolist() == [1.0, 1.5, 2.5, 3.5, 4.5]
    assert moving_mean([4.0], 10).tolist() == [4.0]
    values = np.random.default_rng(0).normal(size=50)
    assert moving_mean(values, 7)[-1] == pytest.approx(values[-7:].mean())


def test_learning_curve_writes_a_png_and_refuses_mismatched_input(tmp_path: Path) -> None:
    path = learning_curve([1, 2, 3], [-200.0, -150.0, -20.0], tmp_path / 'sub' / 'c.png', 't')
    with Image.open(path) as png:
        assert png.format == 'PNG' and png.size == (800, 450)
    with pytest.raises(ValueError, match='as many episodes as returns'):
        learning_curve([1, 2], [1.0], tmp_path / 'bad.png', 't')
    assert not (tmp_path / 'bad.png').exists()


def test_progress_into_a_file_is_a_line_per_tenth(capsys: pytest.CaptureFixture) -> None:
    bar = ProgressBar(1000, 'skill', enabled=True)
    for done in range(1, 1001):
        bar.update(done, f'success {done / 10:.0f} %')
    lines = capsys.readouterr().err.splitlines()
    assert '\r' not in ''.join(lines)
    # The start, then a line at every tenth of the way (tqdm's closing line may repeat it).
    assert 11 <= len(lines) <= 12 and lines[0].startswith('skill   0%|') and '0/1000' in lines[0]
    assert [line.split('| ')[1].split(',')[0] for line in lines[1:11]] == [
        f'{100 * k}/1000' for k in range(1, 11)]
    assert lines[-1].startswith('skill 100%|') and 'success 100 %' in lines[-1]


def test_progress_is_silent_when_off(capsys: pytest.CaptureFixture) -> None:
    bar = ProgressBar(10, 'skill', enabled=False)
    for done in range(1, 11):
        bar.update(done, 'x')
    assert capsys.readouterr().err == ''
