"""Finished episodes between ``driver.EpisodeSummary`` and soccer_interfaces/EpisodeSummary.

Counters are clamped into their fields' ranges on the way out (a message never fails to be
built). Received messages are checked: a skill list that does not match the message's names is
refused with a ValueError saying so.
"""

from __future__ import annotations

from collections import Counter

from learner_node.driver import EpisodeSummary
from learner_node.skills import SKILL_NAMES
from soccer_interfaces import msg
from worldmodel_node.msgconv import to_uint


def summary_to_msg(summary: EpisodeSummary, ending: msg.WorldState) -> msg.EpisodeSummary:
    """The message of a finished episode; ``ending`` is the world state that ended it."""
    return msg.EpisodeSummary(
        header=ending.header, episode=to_uint(summary.episode, 32), source=ending.source,
        end_reason=summary.reason, episode_return=float(summary.episode_return),
        steps=to_uint(summary.steps, 32), goals_for=to_uint(summary.goals_for, 32),
        goals_against=to_uint(summary.goals_against, 32), skill_names=list(SKILL_NAMES),
        skill_executions=[to_uint(summary.skill_use[name], 32) for name in SKILL_NAMES])


def summary_from_msg(message: msg.EpisodeSummary) -> EpisodeSummary:
    """The summary a message carries."""
    if len(message.skill_names) != len(message.skill_executions):
        raise ValueError(f'episode {message.episode}: {len(message.skill_names)} skill names '
                         f'but {len(message.skill_executions)} skill execution counts')
    return EpisodeSummary(
        message.episode, message.episode_return, message.steps, message.end_reason,
        message.goals_for, message.goals_against,
        Counter(dict(zip(message.skill_names, (int(c) for c in message.skill_executions),
                         strict=True))))
