"""Finished episodes between ``driver.EpisodeSummary`` and soccer_interfaces/EpisodeSummary.

Received messages are checked: a skill list that does not match the message's names is
refused with a ValueError saying so.
"""

from __future__ import annotations

from collections import Counter

from learner_node.driver import EpisodeSummary
from learner_node.skills import SKILL_NAMES
from soccer_interfaces import msg


def summary_to_msg(summary: EpisodeSummary, ending: msg.WorldState) -> msg.EpisodeSummary:
    """The message of a finished episode; ``ending`` is the world state that ended it."""
    return msg.EpisodeSummary(
        header=ending.header, episode=summary.episode, source=ending.source,
        end_reason=summary.reason, episode_return=float(summary.episode_return),
        steps=summary.steps, goals_for=summary.goals_for, goals_against=summary.goals_against,
        skill_names=list(SKILL_NAMES),
        skill_executions=[summary.skill_use[name] for name in SKILL_NAMES])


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
