"""One command per world state: the learner node's logic, and the headless trainer's.

The driver reads the world state's validity and events and runs the agent's episode protocol:
an episode starts with EVENT_EPISODE_START; a goal (EVENT_GOAL_FOR / EVENT_GOAL_AGAINST) ends
it as a terminal state; a new episode without a goal (a timeout or a reset) cuts the old one
off without a last update; a stale or invalid state stops the robot and closes the open steps
without learning across the gap, and so does a state marked valid whose features are unsound
(NaN, infinite or out of bounds: ``unsound_feature``), which is also counted; a change of
source closes the open steps too. Both the graph (through
worldmodel_node) and the headless trainer (through the same ``WorldModelProcessor``) feed it, so
a seed gives the same episodes either way.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from learner_node.hierarchy import HierarchicalAgent
from worldmodel_node.features import unsound_feature
from worldmodel_node.processing import (
    EVENT_EPISODE_START,
    EVENT_GOAL_AGAINST,
    EVENT_GOAL_FOR,
    EVENT_SOURCE_CHANGED,
    EVENT_TIMEOUT,
    WorldStateData,
)

STOP = (0.0, 0.0, False)


@dataclass
class DriverCommand:
    """The command answering one world state."""

    v: float
    omega: float
    kick: bool
    safety_stop: bool = False
    """True when the stop is ordered because the input is stale or invalid."""


@dataclass
class EpisodeSummary:
    """One finished episode."""

    episode: int
    """The agent's episode counter (continues across restarts)."""
    episode_return: float
    steps: int
    reason: str
    """GOAL_FOR, GOAL_AGAINST, TIMEOUT or RESET."""
    goals_for: int
    goals_against: int
    skill_use: Counter
    """Executions started per skill."""
    owning_use: Counter = field(default_factory=Counter)
    """Skills chosen while owning the ball."""
    outcomes: Counter = field(default_factory=Counter)
    """Executions that ended, per (skill, 'success'|'failure')."""
    skill_return: Counter = field(default_factory=Counter)
    """Sum of the skill-level returns of the executions that ended, per skill."""
    last_kick: str = ''
    """The skill that last kicked the ball from the fingers ('' if none kicked)."""
    choices: int = 0
    """The selector's choices (options started)."""
    chosen_value: float = 0.0
    """Their values when chosen, summed (``HierarchicalAgent.episode_calibration``)."""
    received: float = 0.0
    """The selection-level returns received from each choice to the episode's end, summed."""


class LearnerDriver:
    """Runs a HierarchicalAgent from world states."""

    def __init__(self, agent: HierarchicalAgent) -> None:
        self.agent = agent
        self.in_episode = False
        self.finished_count = 0
        """Episodes finished since the driver was made."""
        self.last: EpisodeSummary | None = None
        """The last of them (only the last is kept: a driver runs for a robot's life)."""
        self.safety_stops = 0
        """Stops ordered because a state was stale, invalid or refused."""
        self.refused_states = 0
        """States marked valid that were refused for unsound features."""
        self.last_refusal = ''
        """Why the last of them was refused."""
        self._goals = [0, 0]
        """Goals for and against in the open episode, counted from the goal events."""

    def _finish(self, reason: str) -> None:
        a = self.agent
        self.finished_count += 1
        self.last = EpisodeSummary(
            a.episodes, a.episode_return, a.episode_steps, reason,
            self._goals[0], self._goals[1],
            Counter(a.episode_skill_use), Counter(a.episode_owning), Counter(a.episode_outcomes),
            Counter(a.episode_skill_return), a.last_kick, *a.episode_calibration())
        self.in_episode = False

    def on_state(self, state: WorldStateData) -> DriverCommand:
        """The command for one world state (a stop when it cannot be acted on)."""
        agent, f = self.agent, state.features
        refusal = unsound_feature(f) if state.valid else None
        if refusal is not None:
            self.refused_states += 1
            self.last_refusal = refusal
        if not state.valid or refusal is not None:
            self.safety_stops += 1
            agent.abandon()
            return DriverCommand(*STOP, safety_stop=True)
        if state.events & EVENT_SOURCE_CHANGED:
            agent.abandon()
        if state.events & EVENT_EPISODE_START:
            if self.in_episode:
                agent.truncate_episode(timeout=bool(state.events & EVENT_TIMEOUT))
                self._finish('TIMEOUT' if state.events & EVENT_TIMEOUT else 'RESET')
            self._goals = [0, 0]
            self.in_episode = True
            return DriverCommand(*agent.begin_episode(f))
        if not self.in_episode:
            return DriverCommand(*STOP)
        self._goals[0] += bool(state.events & EVENT_GOAL_FOR)
        self._goals[1] += bool(state.events & EVENT_GOAL_AGAINST)
        if state.events & (EVENT_GOAL_FOR | EVENT_GOAL_AGAINST):
            agent.end_episode(f)
            self._finish('GOAL_FOR' if state.events & EVENT_GOAL_FOR else 'GOAL_AGAINST')
            return DriverCommand(*STOP)
        return DriverCommand(*agent.act(f))
