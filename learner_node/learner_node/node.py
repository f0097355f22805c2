"""``learner_node``: the learner in the graph.

Subscribes ``world_state`` (soccer_interfaces/WorldState) and answers each with one ``command``
(soccer_interfaces/Command naming the cycle it answers; mirrored on ``cmd_vel``) and a
``learner_status``; each finished episode is published on ``learner_episodes``; states refused,
stops and publish failures are counted on ``/diagnostics``. The decisions
are ``driver.LearnerDriver``'s, the same as in the headless trainer. A stale or invalid world
state gets a stop at once and nothing is learned across the gap; a change of source closes the
open steps without an update. The learner's weights and counters are loaded from
``checkpoint`` at start, saved every ``checkpoint_every`` episodes, on shutdown (Ctrl-C,
SIGTERM) and through the ``~/save`` service.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Twist
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from learner_node.checkpoint import CheckpointError, load, save
from learner_node.driver import DriverCommand, LearnerDriver
from learner_node.hierarchy import AgentConfig, HierarchicalAgent
from learner_node.msgconv import summary_to_msg
from learner_node.skills import SKILL_NAMES
from soccer_interfaces.msg import Command, EpisodeSummary, LearnerStatus, WorldState
from soccer_interfaces.srv import SaveCheckpoint
from worldmodel_node.msgconv import to_uint, world_state_from_msg
from worldmodel_node.node_support import declare, diagnostics, diagnostics_timer, run_node
from worldmodel_node.processing import WorldStateData
from worldmodel_node.topics import (
    CMD_VEL,
    COMMAND,
    COMMAND_QOS,
    DIAGNOSTICS,
    EPISODES_QOS,
    LEARNER_EPISODES,
    LEARNER_STATUS,
    STREAM_PUBLISHER_QOS,
    STREAM_QOS,
    WORLD_STATE,
)

_SWITCHES = ('learn_skills', 'learn_selection', 'random_selection')


class LearnerNode(Node):
    """The thin ROS adapter around LearnerDriver and HierarchicalAgent."""

    def __init__(self) -> None:
        super().__init__('learner_node')
        seed = declare(self, 'seed', 0, 'Seed of the learner (exploration, tie-breaking).',
                       read_only=True)
        switches = {name: declare(self, name, name != 'random_selection', description)
                    for name, description in (
                        ('learn_skills', 'Learn inside the skills (Sarsa(lambda)).'),
                        ('learn_selection', 'Learn the skill selection (SMDP Q(lambda)).'),
                        ('random_selection', 'Choose skills uniformly at random.'))}
        skill_eps = declare(self, 'skill_epsilon', 0.05, 'Exploration rate inside the skills.',
                            low=0.0, high=1.0)
        selection_eps = declare(self, 'selection_epsilon', 0.3,
                                'Exploration rate of the skill selection.', low=0.0, high=1.0)
        self._checkpoint = declare(self, 'checkpoint', '',
                                   'Checkpoint file to load at start and save to; empty: none.')
        self._every = declare(self, 'checkpoint_every', 10,
                              'Save every N finished episodes (0: only on shutdown and request).',
                              low=0, high=1_000_000)
        config = AgentConfig(**switches)
        config.skill_params = replace(config.skill_params, epsilon=skill_eps)
        config.selection_params = replace(config.selection_params, epsilon=selection_eps)
        self.agent = HierarchicalAgent(config, seed=int(seed))
        self.driver = LearnerDriver(self.agent)
        if self._checkpoint and Path(self._checkpoint).exists():
            try:
                load(self.agent, self._checkpoint)
            except CheckpointError as exc:
                raise SystemExit(f'learner_node: {exc}') from exc
            for name, value in switches.items():  # parameters win over the saved switches
                setattr(self.agent.config, name, value)
            self._set_epsilons(skill_eps, selection_eps)
            self.agent.apply_switches()
            self.get_logger().info(f'loaded {self._checkpoint} (episode {self.agent.episodes})')
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self.add_on_set_parameters_callback(self._check_parameters)
        self._command = self.create_publisher(Command, COMMAND, STREAM_PUBLISHER_QOS)
        self._cmd_vel = self.create_publisher(Twist, CMD_VEL, COMMAND_QOS)
        self._status = self.create_publisher(LearnerStatus, LEARNER_STATUS,
                                            STREAM_PUBLISHER_QOS)
        self._episodes = self.create_publisher(EpisodeSummary, LEARNER_EPISODES,
                                               EPISODES_QOS)
        self.create_subscription(WorldState, WORLD_STATE, self._on_state, STREAM_QOS)
        self.create_service(SaveCheckpoint, '~/save', self._on_save)
        self._saved_at = self.agent.episodes
        self.publish_failures = 0
        """Messages that could not be built or published (logged, never fatal)."""
        self._diagnostics = self.create_publisher(DiagnosticArray, DIAGNOSTICS, 10)
        self._diagnostics_timer = diagnostics_timer(self, self._publish_diagnostics)
        self.get_logger().info(f'learning: skills {config.learn_skills}, selection '
                               f'{config.learn_selection}, random {config.random_selection}')

    def _set_epsilons(self, skill: float, selection: float) -> None:
        c = self.agent.config
        c.skill_params = replace(c.skill_params, epsilon=skill)
        c.selection_params = replace(c.selection_params, epsilon=selection)
        for runner in self.agent.skills.values():
            runner.learner.params = c.skill_params
        self.agent.selector.params = c.selection_params

    def _check_parameters(self, params: list[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name == 'checkpoint' and p.value and Path(p.value).is_dir():
                return SetParametersResult(successful=False,
                                           reason=f'checkpoint {p.value!r} is a directory')
        return SetParametersResult(successful=True)

    def _on_parameters_set(self, params: list[Parameter]) -> None:
        """Switches take effect with the next skill step; exploration at once."""
        for p in params:
            if p.name in _SWITCHES:
                setattr(self.agent.config, p.name, p.value)
                self.agent.apply_switches()
            elif p.name == 'skill_epsilon':
                self._set_epsilons(p.value, self.agent.config.selection_params.epsilon)
            elif p.name == 'selection_epsilon':
                self._set_epsilons(self.agent.config.skill_params.epsilon, p.value)
            elif p.name == 'checkpoint':
                self._checkpoint = p.value
            elif p.name == 'checkpoint_every':
                self._every = p.value
            self.get_logger().info(f'{p.name} now {p.value}')

    def _on_state(self, msg: WorldState) -> None:
        state = world_state_from_msg(msg)
        finished = self.driver.finished_count
        decision = self.driver.on_state(state)
        self._guarded('command and status', self._publish, msg, state, decision)
        if decision.safety_stop:
            why = (f'refused ({self.driver.last_refusal})' if msg.valid
                   else 'stale or invalid')
            self.get_logger().warning(f'world state {why}: stopping the robot',
                                      throttle_duration_sec=2.0)
        if self.driver.finished_count > finished:
            done = self.driver.last
            self._guarded('episode summary',
                          lambda: self._episodes.publish(summary_to_msg(done, msg)))
            self.get_logger().info(f'episode {done.episode}: {done.reason}, return '
                                   f'{done.episode_return:.0f} in {done.steps} cycles')
            if (self._checkpoint and self._every
                    and self.agent.episodes - self._saved_at >= self._every):
                self._save_logged()

    def _publish(self, msg: WorldState, state: WorldStateData, decision: DriverCommand) -> None:
        command = Command(header=msg.header, source=msg.source, cycle=msg.cycle, v=decision.v,
                          omega=decision.omega, kick=decision.kick,
                          safety_stop=decision.safety_stop)
        self._command.publish(command)
        twist = Twist()
        twist.linear.x, twist.angular.z = decision.v, decision.omega
        self._cmd_vel.publish(twist)
        a = self.agent
        status = LearnerStatus(
            header=msg.header, cycle=msg.cycle, episode=to_uint(a.episodes, 32),
            source=msg.source, active_skill=a.active or '', skill_age=to_uint(a.skill_age, 32),
            skill_names=list(SKILL_NAMES), episode_return=a.episode_return,
            episode_steps=to_uint(a.episode_steps, 32),
            last_episode_return=(self.driver.last.episode_return
                                 if self.driver.last else 0.0),
            total_steps=to_uint(a.total_steps, 64), learn_skills=a.config.learn_skills,
            learn_selection=a.config.learn_selection,
            random_selection=a.config.random_selection,
            skill_epsilon=a.config.skill_params.epsilon,
            selection_epsilon=a.config.selection_params.epsilon,
            refused_updates=to_uint(a.refused_updates, 64))
        if not decision.safety_stop:
            status.selector_q = [float(q) for q in a.selector_values(state.features)]
        self._status.publish(status)

    def _publish_diagnostics(self) -> None:
        d = self.driver
        trouble = d.refused_states + self.publish_failures + self.agent.refused_updates
        values = [('episodes', self.agent.episodes), ('total_steps', self.agent.total_steps),
                  ('safety_stops', d.safety_stops), ('refused_states', d.refused_states),
                  ('last_refusal', d.last_refusal),
                  ('refused_updates', self.agent.refused_updates),
                  ('publish_failures', self.publish_failures)]
        self._guarded('diagnostics', lambda: self._diagnostics.publish(diagnostics(
            self, DiagnosticStatus.WARN if trouble else DiagnosticStatus.OK,
            'learner_node: input', '', f'{d.refused_states} world states refused, '
            f'{self.publish_failures} publish failures', values)))

    def _guarded(self, what: str, publish: Callable[..., None], *args: object) -> None:
        """Publish; a message that cannot be built or sent is logged and counted, not fatal."""
        try:
            publish(*args)
        except (AssertionError, OverflowError, TypeError, ValueError) as exc:
            self.publish_failures += 1
            self.get_logger().error(f'could not publish the {what}: {exc} '
                                    f'({self.publish_failures} failures so far)',
                                    throttle_duration_sec=2.0)

    def _log(self, level: str, text: str) -> None:
        """Log, also while shutting down, when rosout is already gone with the context."""
        if self.context.ok():
            getattr(self.get_logger(), level)(text)
        else:
            print(f'[{level.upper()}] [{self.get_name()}]: {text}', file=sys.stderr, flush=True)

    def _save(self, path: str | None = None) -> Path:
        target = save(self.agent, path or self._checkpoint)
        self._saved_at = self.agent.episodes
        self._log('info', f'saved {target} (episode {self.agent.episodes})')
        return target

    def _save_logged(self) -> None:
        """Save to the checkpoint parameter; a failure is logged, learning goes on."""
        try:
            self._save()
        except (OSError, CheckpointError) as exc:
            self._log('error', f'could not save {self._checkpoint}: {exc}')

    def _on_save(self, request: SaveCheckpoint.Request,
                 response: SaveCheckpoint.Response) -> SaveCheckpoint.Response:
        path = request.path or self._checkpoint
        if not path:
            response.success, response.message = False, 'no path given and no checkpoint set'
            return response
        try:
            response.path = str(self._save(path))
        except (OSError, CheckpointError) as exc:
            response.success, response.message = False, f'cannot save {path}: {exc}'
            return response
        response.success, response.episode = True, self.agent.episodes
        response.message = f'saved episode {self.agent.episodes}'
        return response

    def destroy_node(self) -> None:
        """Save on the way out (Ctrl-C, SIGTERM), then go."""
        if self._checkpoint:
            self._save_logged()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run learner_node learner_node``."""
    return run_node(LearnerNode, args if args is not None else sys.argv)


if __name__ == '__main__':
    sys.exit(main())
