"""``ros2 run robot_bridge robot_emulator``: a stand-in robot speaking the protocol on loopback.

It runs the simulator's world, but as a real robot differs from the simulation: its motors lag
behind the command (first-order, ``motor_lag`` seconds) and accelerate less, its sensors are
noisier, and its datagrams arrive late (``latency`` plus jitter) or not at all (``loss``). The
kicker is configurable. Robot-side safety: with no command for ``command_timeout`` seconds it
stops its own motors. It sends a world model every 0.1 s of wall-clock time and reports, when
it ends, how many cycles were answered and the round trip from sending a world model to
receiving the command answering it. It talks to loopback addresses only. No ROS in here: a
robot does not speak ROS.
"""

from __future__ import annotations

import argparse
import heapq
import ipaddress
import math
import signal
import socket
import sys
import time
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from robot_bridge.link import MAX_DATAGRAM, resolve
from robot_bridge.protocol import (
    KIND_COMMAND,
    MAX_OPPONENTS,
    ProtocolError,
    RobotCommand,
    decode,
    encode_world_model,
)
from sim_node.config import CYCLE_DT, KICKERS, RobotConfig, SensorConfig, WorldConfig
from sim_node.scenarios import SCENARIOS, reset
from sim_node.world import World
from worldmodel_node.model import EpisodeEnd, WorldModel


@dataclass(frozen=True)
class EmulatorConfig:
    """How the emulated robot differs from the simulation."""

    scenario: str = 'goalkeeper'
    kicker: str = 'normal'
    motor_lag: float = 0.15
    """Time constant of the motors' response to a command, seconds."""
    accel_factor: float = 0.7
    """Acceleration limits relative to the simulated robot's."""
    noise_factor: float = 2.0
    """Sensor noise relative to the simulated robot's."""
    latency: float = 0.02
    """Added one-way delay of each world-model datagram, seconds."""
    jitter: float = 0.005
    """Standard deviation of the delay, seconds."""
    loss: float = 0.02
    """Probability that a world-model datagram is lost."""
    command_timeout: float = 0.5
    """Seconds without a command before the robot stops its motors by itself."""

    def __post_init__(self) -> None:
        if self.scenario not in SCENARIOS or self.kicker not in KICKERS:
            raise ValueError(f'scenario {self.scenario!r} / kicker {self.kicker!r} unknown')
        for name in ('motor_lag', 'latency', 'jitter', 'command_timeout'):
            if not 0.0 <= getattr(self, name) <= 10.0:
                raise ValueError(f'{name} {getattr(self, name)}: 0 to 10 s')
        if not 0.0 <= self.loss < 1.0 or not 0.1 <= self.accel_factor <= 1.0 \
                or not 0.0 <= self.noise_factor <= 10.0:
            raise ValueError('loss in [0, 1), accel_factor in [0.1, 1], noise_factor in [0, 10]')


def robot_world(config: EmulatorConfig, seed: int) -> World:
    """The simulator's world with the emulated robot's weaker drive and noisier sensors."""
    robot = RobotConfig()
    robot = replace(robot, max_accel=robot.max_accel * config.accel_factor,
                    max_alpha=robot.max_alpha * config.accel_factor)
    sensor = SensorConfig()
    sensor = replace(sensor, **{name: getattr(sensor, name) * config.noise_factor for name in (
        'pose_sigma', 'heading_sigma', 'ball_sigma', 'ball_sigma_per_metre', 'robot_sigma',
        'velocity_sigma')})
    return World(WorldConfig(robot=robot, sensor=sensor, kicker=KICKERS[config.kicker]),
                 seed=seed, source='robot/emulated')


def loopback(host: str, port: int) -> tuple[str, int]:
    """A loopback address and port; ValueError for anything that leaves the machine."""
    address = resolve(host, port)
    if not ipaddress.ip_address(address[0]).is_loopback:
        raise ValueError(f'{host}: the emulator talks to loopback addresses only')
    return address


class RobotEmulator:
    """One emulated robot: its world, motors, safety stop and lossy, late link."""

    def __init__(self, config: EmulatorConfig, seed: int = 0,
                 address: tuple[str, int] = ('127.0.0.1', 7401),
                 bridge: tuple[str, int] = ('127.0.0.1', 7400)) -> None:
        self.config = config
        self.world = robot_world(config, seed)
        self.rng = np.random.default_rng([seed, 1])
        """Draws of the link (loss, delay), apart from the world's own."""
        self.bridge = loopback(*bridge)
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.socket.bind(loopback(*address))
        self.socket.setblocking(False)
        self.model: WorldModel = reset(self.world, config.scenario, EpisodeEnd.NONE)
        self.command: RobotCommand | None = None
        self.motors = (0.0, 0.0)
        """Velocities the motors deliver now: m/s, rad/s."""
        self.cycles = self.answered = self.lost = self.self_stops = self.bad_commands = 0
        self.round_trips: deque[float] = deque(maxlen=10_000)
        self._last_command = -math.inf
        self._stopped = True
        self._kicked_cycle = -1
        self._sequence = 0
        self._outbox: list[tuple[float, int, bytes]] = []
        self._sent_at: dict[int, float] = {}

    def receive(self) -> None:
        """Take every waiting command datagram; the newest valid one counts."""
        while True:
            try:
                data, sender = self.socket.recvfrom(MAX_DATAGRAM)
            except BlockingIOError:
                return
            if sender[:2] != self.bridge:
                continue
            try:
                command = decode(data, KIND_COMMAND).content
            except ProtocolError:
                self.bad_commands += 1
                continue
            now = time.monotonic()
            self.command, self._last_command = command, now
            sent = self._sent_at.pop(command.cycle, None)
            if sent is not None and not command.safety_stop:
                self.answered += 1
                self.round_trips.append(now - sent)

    def _motor_targets(self) -> tuple[float, float, bool]:
        """What the motors aim for this cycle: the command, or a stop when it is stale."""
        if self.command is None or time.monotonic() - self._last_command > \
                self.config.command_timeout:
            if not self._stopped:
                self.self_stops += 1
                self._stopped = True
            return 0.0, 0.0, False
        self._stopped = self.command.safety_stop
        kick = self.command.kick and self.command.cycle != self._kicked_cycle
        return self.command.v, self.command.omega, kick

    def cycle(self) -> None:
        """One 0.1 s cycle: motors follow the command with their lag, the world steps."""
        v, omega, kick = self._motor_targets()
        gain = 1.0 if self.config.motor_lag == 0 else 1.0 - math.exp(
            -CYCLE_DT / self.config.motor_lag)
        mv, momega = self.motors
        self.motors = (mv + (v - mv) * gain, momega + (omega - momega) * gain)
        if self.world.done is not None:
            self.model = reset(self.world, self.config.scenario, self.world.done)
        else:
            self.model = self.world.step(*self.motors, kick)
        if kick:  # a command's kick is done once, however often the command is repeated
            self._kicked_cycle = self.command.cycle
        self.cycles += 1
        self._queue(self.model)

    def _queue(self, model: WorldModel) -> None:
        model.opponents = model.opponents[:MAX_OPPONENTS]
        self._sequence = (self._sequence + 1) & 0xFFFFFFFF
        if self.rng.random() < self.config.loss:
            self.lost += 1
            return
        delay = max(0.0, self.config.latency + self.rng.normal(0.0, self.config.jitter))
        due = time.monotonic() + delay
        heapq.heappush(self._outbox, (due, self._sequence, encode_world_model(
            model, self._sequence, time.time_ns())))
        self._sent_at[model.cycle] = due
        if len(self._sent_at) > 100:
            del self._sent_at[next(iter(self._sent_at))]

    def flush(self) -> None:
        """Send the datagrams whose delay is over."""
        now = time.monotonic()
        while self._outbox and self._outbox[0][0] <= now:
            _, _, data = heapq.heappop(self._outbox)
            self.socket.sendto(data, self.bridge)

    def run(self, duration: float | None = None) -> None:
        """Cycle every 0.1 s of wall-clock time (until ``duration`` seconds, if given)."""
        start = next_cycle = time.monotonic()
        while duration is None or time.monotonic() - start < duration:
            now = time.monotonic()
            if now >= next_cycle:
                self.cycle()
                next_cycle += CYCLE_DT
            self.flush()
            self.receive()
            wake = min([next_cycle, *(d for d, _, _ in self._outbox[:1])])
            time.sleep(max(0.0, min(0.002, wake - time.monotonic())))

    def report(self) -> str:
        """What happened, in one line."""
        trips = np.fromiter(self.round_trips, float) * 1e3
        spread = (f'round trip p50 {np.percentile(trips, 50):.1f} ms, '
                  f'p99 {np.percentile(trips, 99):.1f} ms' if trips.size else 'no round trip')
        return (f'robot_emulator: {self.cycles} cycles, {self.answered} answered, {self.lost} '
                f'world models lost on purpose, stopped itself {self.self_stops} times, '
                f'{self.bad_commands} bad commands; {spread}')

    def close(self) -> None:
        """Close the socket."""
        self.socket.close()


def main(argv: list[str] | None = None) -> int:
    """Run an emulated robot until Ctrl-C or SIGTERM (or ``--duration``)."""
    parser = argparse.ArgumentParser(prog='ros2 run robot_bridge robot_emulator',
                                     description=__doc__.split('\n')[0])
    defaults = EmulatorConfig()
    parser.add_argument('--address', default='127.0.0.1', help='own (loopback) address')
    parser.add_argument('--port', type=int, default=7401, help='own UDP port (default 7401)')
    parser.add_argument('--bridge-address', default='127.0.0.1', help="the bridge's address")
    parser.add_argument('--bridge-port', type=int, default=7400,
                        help="the bridge's UDP port (default 7400)")
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--duration', type=float, help='stop after this many seconds')
    parser.add_argument('--scenario', default=defaults.scenario, choices=list(SCENARIOS))
    parser.add_argument('--kicker', default=defaults.kicker, choices=list(KICKERS))
    for name in ('motor_lag', 'accel_factor', 'noise_factor', 'latency', 'jitter', 'loss',
                 'command_timeout'):
        parser.add_argument('--' + name.replace('_', '-'), type=float,
                            default=getattr(defaults, name),
                            help=f'(default {getattr(defaults, name)})')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        config = EmulatorConfig(**{k: getattr(args, k) for k in (
            'scenario', 'kicker', 'motor_lag', 'accel_factor', 'noise_factor', 'latency',
            'jitter', 'loss', 'command_timeout')})
        emulator = RobotEmulator(config, args.seed, (args.address, args.port),
                                 (args.bridge_address, args.bridge_port))
    except (ValueError, OSError) as exc:
        print(f'robot_emulator: {exc}', file=sys.stderr)
        return 2

    signal.signal(signal.SIGTERM, signal.default_int_handler)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    print(f'robot_emulator: robot on {args.address}:{args.port}, bridge at '
          f'{emulator.bridge[0]}:{emulator.bridge[1]}, scenario {config.scenario}', flush=True)
    try:
        emulator.run(args.duration)
    except KeyboardInterrupt:
        pass
    finally:
        print(emulator.report(), flush=True)
        emulator.close()
    return 0


if __name__ == '__main__':
    sys.exit(main())
