"""``make demo``: pre-training, the learning graph, its outputs, and carrying on next time."""

from __future__ import annotations

import csv
import re
import subprocess
from pathlib import Path

import pytest
import yaml
from conftest import ROS2
from PIL import Image

from learner_node import checkpoint
from learner_node.checkpoint import save
from learner_node.hierarchy import HierarchicalAgent
from soccer_bringup.demo import main as demo_main
from soccer_bringup.demo import set_aside_if_unusable

pytestmark = [pytest.mark.ros, pytest.mark.timeout(300)]
LINE = re.compile(r'^episode +(\d+) +(GOAL_FOR|GOAL_AGAINST|TIMEOUT|RESET) +return +(-?\d+) '
                  r'+goals (\d+):(\d+)', re.MULTILINE)


def _demo(ros_env: dict[str, str], out: Path, episodes: int) -> subprocess.CompletedProcess:
    return subprocess.run(
        [ROS2, 'run', 'soccer_bringup', 'demo', '--episodes', str(episodes), '--pretrain', '30',
         '--episode-timeout', '8', '--out', str(out), '--bags', str(out / 'bags')],
        capture_output=True, text=True, env=ros_env, timeout=240, cwd=out)


def test_the_demo_learns_records_plots_and_carries_on(ros_env: dict[str, str],
                                                      tmp_path: Path) -> None:
    first = _demo(ros_env, tmp_path, 4)
    assert first.returncode == 0, first.stdout[-3000:] + first.stderr[-3000:]
    assert 'pre-training the seven skills' in first.stdout
    lines = LINE.findall(first.stdout)
    assert [int(n) for n, *_ in lines] == [1, 2, 3, 4]
    for where in ('learning curve', 'episodes', 'checkpoint', 'bag'):
        assert re.search(rf'^demo: {where} +\S', first.stdout, re.MULTILINE), first.stdout

    with Image.open(tmp_path / 'learning_curve.png') as png:
        assert png.format == 'PNG' and png.size[0] > 300
    with (tmp_path / 'episodes.csv').open() as f:
        rows = list(csv.DictReader(f))
    assert [(r['episode'], r['reason'], round(float(r['return']))) for r in rows] == [
        (n, reason, int(ret)) for n, reason, ret, *_ in lines]
    (bag,) = (tmp_path / 'bags').iterdir()
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in info['topics_with_message_count']}
    assert counts['/learner_episodes'] == 4
    assert counts['/world_model'] >= sum(int(r['steps']) for r in rows)

    # The second run starts from the checkpoint the first one left: no pre-training, and the
    # learner's episode counter carries on.
    second = _demo(ros_env, tmp_path, 2)
    assert second.returncode == 0, second.stdout[-3000:] + second.stderr[-3000:]
    assert 'pre-training' not in second.stdout
    assert [int(n) for n, *_ in LINE.findall(second.stdout)] == [5, 6]
    assert len(list((tmp_path / 'bags').iterdir())) == 2


def test_a_checkpoint_of_an_older_learner_is_set_aside_not_lost(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / 'learner.npz'
    monkeypatch.setattr(checkpoint, 'VERSION', 1)
    save(HierarchicalAgent(), path)
    monkeypatch.undo()
    old = path.read_bytes()
    set_aside_if_unusable(path)
    assert not path.exists() and (tmp_path / 'learner.npz.unusable').read_bytes() == old
    save(HierarchicalAgent(), path)
    set_aside_if_unusable(path)  # a loadable one stays where it is
    assert path.exists()


@pytest.mark.parametrize('value', ['0', '-5', 'nan', 'inf'])
def test_an_episode_timeout_that_is_no_duration_is_refused(
        value: str, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit) as exit_info:
        demo_main(['--episode-timeout', value, '--out', str(tmp_path / 'demo')])
    assert exit_info.value.code == 2
    assert '--episode-timeout must be a positive number of seconds' in capsys.readouterr().err
    assert not (tmp_path / 'demo').exists()
