"""tools/skill_scan.py plays a skill's designs and the hand-coded skill from the same starts."""

from __future__ import annotations

import importlib.util
import math
import sys
from dataclasses import asdict
from pathlib import Path
from types import ModuleType

import pytest

from learner_node.experiments.decomposition import measure
from learner_node.skill_variants import APPROACH_FINGER_GAP, TURN_SPEED_FITTED
from learner_node.skills import SKILLS

TOOL = Path(__file__).resolve().parent.parent / 'tools' / 'skill_scan.py'


def _tool() -> ModuleType:
    spec = importlib.util.spec_from_file_location('skill_scan', TOOL)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up there
    spec.loader.exec_module(module)
    return module


def test_a_skills_designs_are_the_adopted_one_and_the_ablations_that_replace_it_alone() -> None:
    found = _tool().designs('approachBall')
    assert found['all_changes'] is SKILLS['approachBall']
    assert found['approach_finger_gap'] is APPROACH_FINGER_GAP
    # a variant that replaces two skills is not approachBall's alone
    assert 'approach_any_speed_turn_drives_on' not in found
    assert _tool().designs('turnBall')['turn_speed_fitted'] is TURN_SPEED_FITTED


def test_designs_meet_the_hand_coded_skill_on_the_same_starts() -> None:
    tool = _tool()
    adopted = tool.scan(SKILLS['approachBall'], seed=2, executions=10, starts=6)
    gap = tool.scan(APPROACH_FINGER_GAP, seed=2, executions=10, starts=6)
    # the same starts and conditions: the hand-coded approach does the same from each
    assert adopted.handcoded == gap.handcoded
    assert len(adopted.learned) == 6 and 0.0 <= adopted.success[0] <= 1.0
    learned, handcoded = adopted.cycles
    if adopted.success[0] > 0:
        assert adopted.ratio == pytest.approx(learned / handcoded)
    else:
        assert math.isnan(learned)
    won = [(a.cycles, b.cycles) for a, b in zip(adopted.learned, adopted.handcoded, strict=True)
           if a.outcome == b.outcome == 'success']
    if won:
        assert adopted.paired_ratio == pytest.approx(
            sum(a for a, _ in won) / sum(b for _, b in won))
    # a seed fixes the scan
    assert tool.scan(SKILLS['approachBall'], seed=2, executions=10, starts=6) == adopted


def test_the_command_rejects_a_variant_of_another_skill(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(SystemExit):
        _tool().main(['approachBall', '--variants', 'turn_speed_fitted'])
    assert 'not variants of approachBall alone: turn_speed_fitted' in capsys.readouterr().err


def test_a_designs_game_alone_is_the_skills_experiments_game_of_it() -> None:
    """The scan pre-trains one skill and plays one variant: the experiment's numbers anyway.

    Barely trained, the skill breaks most ties of its greedy choice with the agent's generator,
    so the game must start from the state the experiment starts it from, whatever the scenario
    runs before it drew.
    """
    scanned = _tool().scan(SKILLS['turnBall'], seed=2, executions=1, starts=3, episodes=2)
    measured = measure(seed=2, pretrain_executions=1, executions=1, episodes=2)
    assert scanned.game_return == measured['game']['only_turnBall']
    assert asdict(scanned.game) == measured['game_executions']['only_turnBall']['turnBall']
    assert math.isnan(_tool().scan(SKILLS['turnBall'], seed=2, executions=1,
                                   starts=3).game_return)
