"""The simulated mid-size world: a pymunk space with the walled field, goals, ball and robots.

Fixed time step (``SUBSTEPS`` physics steps per 0.1 s cycle), every random draw from one seeded
generator, so a seed fixes a run. The learner's robot is velocity controlled through the drive
model; a kick acts only on a ball between the fingers and needs the kicker recharged; goals are
counted once when the whole ball crosses a goal line between the posts. Each cycle ends with the
learner's world model as its sensors report it. No ROS in here: the node and the headless
trainer drive the same object.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pymunk

from sim_node import bodies
from sim_node.config import (
    CYCLE_DT,
    MAX_SUBSTEPS,
    NORMAL_KICKER,
    SUBSTEPS,
    KickerConfig,
    WorldConfig,
)
from sim_node.drive import clamp_command, drive_velocities
from sim_node.noise import Noise
from sim_node.perception import Perception
from worldmodel_node.geometry import wrap_angle
from worldmodel_node.model import EpisodeEnd, OpponentRole, WorldModel

_CYCLE_NS = round(CYCLE_DT * 1e9)

Controller = Callable[[WorldModel], tuple[float, float, bool]]
"""A robot's driver: its own world model in, (v m/s, omega rad/s, kick) out."""

_BALL, _ROBOT, _WALL = 1, 2, 3


@dataclass
class Robot:
    """One robot on the field: its body, drive velocities, kicker, and who drives it."""

    body: pymunk.Body
    shapes: list[pymunk.Shape]
    kicker: KickerConfig
    track_id: int
    role: OpponentRole = OpponentRole.UNKNOWN
    controller: Controller | None = None
    speed_factor: float = 1.0
    attacks_positive_x: bool = True
    v: float = 0.0
    omega: float = 0.0
    v_cmd: float = 0.0
    kick_ready_at: float = 0.0
    stalled: bool = False
    measured_v: float = 0.0
    measured_omega: float = 0.0
    last_model: WorldModel | None = None
    static: bool = False
    """Kinematic: placed, never driven or pushed (a static goalkeeper)."""
    _start: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))

    @property
    def pose(self) -> tuple[float, float, float]:
        """True pose (m, m, rad in (-pi, pi])."""
        x, y = bodies.position(self.body)
        return x, y, wrap_angle(bodies.angle(self.body))


@dataclass
class Truth:
    """The true state of the world (for pictures and tests; robots only know their models)."""

    time: float
    learner: tuple[float, float, float]
    ball: tuple[float, float]
    ball_velocity: tuple[float, float]
    opponents: list[tuple[float, float, float]]


class World:
    """The field, its ball and robots, stepped one 10 Hz cycle at a time."""

    def __init__(self, config: WorldConfig | None = None, seed: int = 0,
                 source: str = 'sim/learner') -> None:
        self.config = config or WorldConfig()
        self.source = source
        self.seed = seed
        """The seed of the draws since the world was made or last ``reseed``."""
        self.rng = np.random.default_rng(seed)
        self.noise = Noise(self.rng)
        self.perception = Perception(self.config.sensor, self.noise)
        self.space = pymunk.Space()
        self.space.iterations = 10
        self.space.collision_slop = 0.005  # metres of overlap allowed (pymunk: 0.1)
        self._add_walls()
        self.ball = self._add_ball()
        self.learner = self._add_robot(self.config.kicker, track_id=0)
        self.opponents: list[Robot] = []
        self._time_ns = 0
        self.episode_time = 0.0
        self.episode_timeout = self.config.episode_timeout
        self.cycle = 0
        self.episode = 0
        self.goals_for = 0
        self.goals_against = 0
        self.done: EpisodeEnd | None = None
        """Why the current episode ended, None while it runs."""
        self._last_end = EpisodeEnd.NONE
        self._model: WorldModel | None = None
        self._last_dt = CYCLE_DT / SUBSTEPS
        """Length of the last physics step, seconds (see ``_advance``)."""

    @property
    def time(self) -> float:
        """Simulated time since the world was made, seconds.

        Kept in whole nanoseconds and given as ``sec + nanosec * 1e-9``, exactly the value a
        ``builtin_interfaces/Time`` stamp converts back to: the graph (stamps on the wire) and
        the headless trainer (stamps in memory) then compute with the same numbers.
        """
        sec, nanosec = divmod(self._time_ns, 1_000_000_000)
        return sec + nanosec * 1e-9

    def reseed(self, seed: int) -> None:
        """Restart every random draw (placements, noise, kicks) from a seed."""
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.noise = Noise(self.rng)
        self.perception = Perception(self.config.sensor, self.noise)

    # --- building -------------------------------------------------------------------------

    def _add_walls(self) -> None:
        """Side walls, end walls beside the goals, posts and the goal boxes, thick and static."""
        f = self.config.field
        hl, hw, hg, depth, r = f.half_length, f.half_width, f.half_goal, f.goal_depth, (
            f.wall_thickness / 2)
        gx = hl + depth
        wall, net = self.config.ball.wall_elasticity, self.config.ball.net_elasticity
        segments = [
            ((-hl - r, hw + r), (hl + r, hw + r), wall),
            ((-hl - r, -hw - r), (hl + r, -hw - r), wall),
        ]
        for s in (1.0, -1.0):
            segments += [
                ((s * (hl + r), hg + r), (s * (hl + r), hw + r), wall),    # end wall, left part
                ((s * (hl + r), -hg - r), (s * (hl + r), -hw - r), wall),  # end wall, right part
                ((s * (gx + r), -hg - r), (s * (gx + r), hg + r), net),    # back of the goal
                # Sides of the goal, from inside the end wall: a rounded end at the goal line
                # would stick a wall's half thickness into the field at each post.
                ((s * (hl + r), hg + r), (s * (gx + r), hg + r), net),
                ((s * (hl + r), -hg - r), (s * (gx + r), -hg - r), net),
            ]
        body = self.space.static_body
        shapes = [(pymunk.Segment(body, a, b, r), elasticity) for a, b, elasticity in segments]
        # Square posts fill the corner between end wall and goal side up to the goal line.
        shapes += [(pymunk.Poly(body, [(s * hl, t * hg), (s * (hl + 2 * r), t * hg),
                                       (s * (hl + 2 * r), t * (hg + 2 * r)),
                                       (s * hl, t * (hg + 2 * r))]), wall)
                   for s in (1.0, -1.0) for t in (1.0, -1.0)]
        for shape, elasticity in shapes:
            shape.elasticity = elasticity
            shape.friction = 0.3
            shape.collision_type = _WALL
            self.space.add(shape)

    def _add_ball(self) -> pymunk.Body:
        b = self.config.ball
        body = pymunk.Body(b.mass, math.inf)
        shape = pymunk.Circle(body, b.radius)
        shape.elasticity = b.elasticity
        shape.friction = 0.2
        shape.collision_type = _BALL
        self.space.add(body, shape)
        return body

    def _add_robot(self, kicker: KickerConfig, track_id: int, static: bool = False) -> Robot:
        """A robot body: a box with two fingers at its front face, the cavity between them."""
        rc = self.config.robot
        if static:
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        else:
            body = pymunk.Body(rc.mass, pymunk.moment_for_box(rc.mass, (rc.length, rc.width)))
        front, half_w, half_gap = rc.front, rc.width / 2, rc.cavity_width / 2
        tip = front + rc.finger_length
        outline = [pymunk.Poly(body, [(-front, -half_w), (front, -half_w), (front, half_w),
                                      (-front, half_w)])]
        for s in (1.0, -1.0):
            inner, outer = s * half_gap, s * min(half_w, half_gap + rc.finger_width)
            outline.append(pymunk.Poly(body, [(front, inner), (tip, inner), (tip, outer),
                                              (front, outer)]))
        for shape in outline:
            shape.elasticity = 0.2
            shape.friction = 0.4
            shape.collision_type = _ROBOT
        self.space.add(body, *outline)
        return Robot(body=body, shapes=outline, kicker=kicker, track_id=track_id, static=static)

    def add_opponent(self, role: OpponentRole, controller: Controller | None = None,
                     speed_factor: float = 1.0, kicker: KickerConfig = NORMAL_KICKER) -> Robot:
        """Put an opponent on the field (a static one when it has no controller)."""
        robot = self._add_robot(kicker, track_id=len(self.opponents) + 1,
                                static=controller is None)
        robot.role, robot.controller, robot.speed_factor = role, controller, speed_factor
        robot.attacks_positive_x = False
        self.opponents.append(robot)
        return robot

    def clear_opponents(self) -> None:
        """Take every opponent off the field."""
        for robot in self.opponents:
            self.space.remove(robot.body, *robot.shapes)
        self.opponents = []

    # --- placing (scenarios) ----------------------------------------------------------------

    def place_robot(self, robot: Robot, x: float, y: float, theta: float,
                    v: float = 0.0) -> None:
        """Put a robot at a pose, kicker charged: at rest, or already driving ``v`` m/s ahead.

        A robot under way is how a scenario starts where another skill hands over.
        """
        robot.body.position = (x, y)
        robot.body.angle = theta
        robot.body.velocity = (v * math.cos(theta), v * math.sin(theta))
        robot.body.angular_velocity = 0.0
        robot.omega = robot.measured_omega = 0.0
        robot.v = robot.v_cmd = robot.measured_v = v
        robot.stalled = False
        robot.kick_ready_at = self.time
        robot.last_model = None
        robot._start = (x, y, theta)
        self.space.reindex_shapes_for_body(robot.body)

    def press(self, robot: Robot, v: float, cycles: int) -> bool:
        """Drive a robot straight at ``v`` m/s for up to ``cycles`` cycles, till it stalls.

        A scenario's run-in, before its episode starts: no time, cycle or episode is counted,
        and nothing else is driven. Whether the robot ended stalled, pressed against what
        stopped it as the game leaves it; one merely placed beside an obstacle slides off it
        in most poses. Returns False when it got past.
        """
        for _ in range(cycles):
            self._drive(robot, v, 0.0)
            before = robot.pose
            self._advance()
            self._measure(robot, before)
            if robot.stalled:
                return True
        return False

    def place_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        """Put the ball at a position with a velocity (m, m/s)."""
        self.ball.position = (x, y)
        self.ball.velocity = (vx, vy)
        self.space.reindex_shapes_for_body(self.ball)

    def ball_in_front(self, robot: Robot) -> tuple[float, float]:
        """Where the ball sits when held between a robot's fingers, field frame (m)."""
        x, y, theta = robot.pose
        d = self.config.robot.front + self.config.ball.radius + 0.005
        return x + d * math.cos(theta), y + d * math.sin(theta)

    def holds_ball(self, robot: Robot) -> bool:
        """Whether the ball sits between a robot's fingers now (true pose, not perceived)."""
        return self._in_fingers(robot.pose, self.ball.position)

    def start_episode(self, reason: EpisodeEnd = EpisodeEnd.RESET) -> WorldModel:
        """Count a new episode (after the scenario placed everything) and observe it.

        The reset takes one cycle of its own, so cycle numbers and stamps keep rising by one
        cycle at a time.
        """
        self._time_ns += _CYCLE_NS
        self.cycle += 1
        self.episode += 1
        self._last_end = reason
        self.episode_time = 0.0
        self.done = None
        self._model = self._observe_for(self.learner)
        return self._model

    # --- stepping ---------------------------------------------------------------------------

    def step(self, v: float, omega: float, kick: bool = False) -> WorldModel:
        """Advance one cycle under the learner's command (finite values; clamped to the limits)."""
        commands = [(self.learner, v, omega, kick)]
        for robot in self.opponents:
            if robot.controller is not None:
                model = self._observe_for(robot)
                commands.append((robot, *robot.controller(model)))
        for robot, rv, romega, rkick in commands:
            if rkick:
                self._kick(robot)
            self._drive(robot, rv, romega)
        self._roll_ball()
        before = [(r, r.pose) for r in (self.learner, *self.opponents) if not r.static]
        self._advance()
        poses = [self._measure(robot, pose) for robot, pose in before]
        self._time_ns += _CYCLE_NS
        self.episode_time += CYCLE_DT
        self.cycle += 1
        if self.done is None and self.episode_time >= self.episode_timeout - 1e-9:
            self.done = EpisodeEnd.TIMEOUT
        self._model = self._observe_for(self.learner, poses[0])  # the learner is first
        return self._model

    def _advance(self) -> None:
        """Step the physics through one cycle, finely enough that the ball never tunnels.

        A fast ball gets finer steps: it never moves more than half its radius per step. The
        plan allows a robot to push it at up to twice the top speed; a ball sped up beyond that
        within the cycle gets the rest of the cycle cut finer, or it would cross a wall in one
        step and come out behind it.

        pymunk (Chipmunk) starts each contact from the impulse of the step before, times the
        ratio of the two step lengths, and the solver can take back only the unscaled impulse.
        A cycle that begins longer steps with the ball touching something (say, just after a
        fast ball hit a robot in a fine step) therefore takes its first step at the last
        length: a 7.65 m/s impact in a 0.0056 s step followed by a 0.02 s one shot the ball
        off at 22 m/s.
        """
        limit = 0.5 * self.config.ball.radius
        ball, space = self.ball, self.space
        reach = (math.hypot(*bodies.velocity(ball)) + 2 * self.config.robot.max_v) * CYCLE_DT
        steps = max(SUBSTEPS, math.ceil(reach / limit))
        dt = CYCLE_DT / steps
        # Only a ball within reach of a goal line this cycle needs watching step by step.
        watch = self.done is None and (
            abs(bodies.position(ball)[0]) + reach > self.config.field.half_length)
        done = 0
        if dt > self._last_dt and self._ball_touches():
            bodies.step(space, self._last_dt)
            done, dt = 1, (CYCLE_DT - self._last_dt) / (steps - 1)
            if watch:
                self._check_goal()
        while done < steps:
            speed = math.hypot(*bodies.velocity(ball))
            if speed * dt > limit:
                left = (steps - done) * dt
                finer = min(MAX_SUBSTEPS, math.ceil(speed * left / limit))
                dt, steps = left / finer, done + finer
                watch = watch or (self.done is None and abs(bodies.position(ball)[0])
                                  + speed * left > self.config.field.half_length)
            bodies.step(space, dt)
            done += 1
            if watch and self.done is None:
                self._check_goal()
        self._last_dt = dt

    def _ball_touches(self) -> bool:
        """Whether the ball is in contact with anything (a robot, a wall, a goal's net)."""
        touching = []
        self.ball.each_arbiter(touching.append)
        return bool(touching)

    def observe(self) -> WorldModel:
        """The learner's world model of the current cycle (the same object until the next step)."""
        if self._model is None:
            self._model = self._observe_for(self.learner)
        return self._model

    def _drive(self, robot: Robot, v_cmd: float, omega_cmd: float) -> None:
        """Set a robot's velocities for this cycle from the drive model (statics never move)."""
        if robot.static:
            return
        rc = self.config.robot
        robot.v_cmd = clamp_command(v_cmd, omega_cmd, rc, robot.speed_factor)[0]
        robot.v, robot.omega = drive_velocities(robot.measured_v, robot.measured_omega, v_cmd,
                                                omega_cmd, CYCLE_DT, rc, robot.speed_factor)
        # Velocity along the heading of mid-cycle: the path follows the arc to second order.
        theta = bodies.angle(robot.body) + robot.omega * CYCLE_DT / 2
        bodies.set_velocity(robot.body, robot.v * math.cos(theta), robot.v * math.sin(theta))
        bodies.set_angular_velocity(robot.body, robot.omega)

    def _kick(self, robot: Robot) -> None:
        """Fire a charged kicker; the ball flies only if it sits between the fingers."""
        if self.time < robot.kick_ready_at - 1e-9:
            return
        robot.kick_ready_at = self.time + robot.kicker.recharge
        if not self.holds_ball(robot):
            return
        k = robot.kicker
        direction = robot.body.angle + self.noise.normal(k.direction_sigma)
        speed = max(0.0, k.speed + self.noise.normal(k.speed_sigma))
        rvx, rvy = robot.body.velocity
        self.ball.velocity = (rvx + speed * math.cos(direction), rvy + speed * math.sin(direction))

    def _roll_ball(self) -> None:
        """Rolling friction and damping over one cycle."""
        vx, vy = bodies.velocity(self.ball)
        speed = math.hypot(vx, vy)
        if speed == 0.0:
            return
        b = self.config.ball
        slower = max(0.0, speed - b.rolling_deceleration * CYCLE_DT) * (1.0 - b.damping * CYCLE_DT)
        bodies.set_velocity(self.ball, vx * slower / speed, vy * slower / speed)

    def _check_goal(self) -> None:
        """End the episode when the whole ball is over a goal line between the posts."""
        f, r = self.config.field, self.config.ball.radius
        x, y = bodies.position(self.ball)
        if abs(y) >= f.half_goal or abs(x) <= f.half_length + r:
            return
        if x > 0:
            self.goals_for += 1
            self.done = EpisodeEnd.GOAL_FOR
        else:
            self.goals_against += 1
            self.done = EpisodeEnd.GOAL_AGAINST

    def _measure(self, robot: Robot,
                 before: tuple[float, float, float]) -> tuple[float, float, float]:
        """Velocities over the cycle as odometry measures them, and the stall flag; the pose."""
        x, y, theta = pose = robot.pose
        dx, dy = x - before[0], y - before[1]
        robot.measured_v = (dx * math.cos(theta) + dy * math.sin(theta)) / CYCLE_DT
        robot.measured_omega = math.remainder(theta - before[2], math.tau) / CYCLE_DT
        rc = self.config.robot
        robot.stalled = (abs(robot.v_cmd) > rc.stall_command
                         and math.hypot(dx, dy) / CYCLE_DT < rc.stall_speed)
        return pose

    def _in_fingers(self, pose: tuple[float, float, float],
                    ball: tuple[float, float]) -> bool:
        """True when the ball sits in the cavity between the fingers of a robot at ``pose``."""
        rc, r = self.config.robot, self.config.ball.radius
        x, y, theta = pose
        dx, dy = ball[0] - x, ball[1] - y
        forward = dx * math.cos(theta) + dy * math.sin(theta) - rc.front
        lateral = -dx * math.sin(theta) + dy * math.cos(theta)
        return 0.0 < forward <= r + rc.finger_length * 0.5 and abs(lateral) < rc.cavity_width / 2

    # --- perception -------------------------------------------------------------------------

    def _observe_for(self, robot: Robot,
                     pose: tuple[float, float, float] | None = None) -> WorldModel:
        """A robot's world model: what its sensors report, in its own field frame.

        An opponent attacks -x, so its field frame is the learner's turned by pi: the same
        hand-coded player then drives either robot. ``pose``: the robot's, when just read.
        """
        p = self.perception
        pose = robot.pose if pose is None else pose
        x, y, theta = pose
        ball = bx, by = bodies.position(self.ball)
        bvx, bvy = bodies.velocity(self.ball)
        seen_ball = p.ball(x, y, theta, bx, by, bvx, bvy)
        seen = []
        for other in (self.learner, *self.opponents):
            if other is robot:
                continue
            ox, oy, otheta = other.pose
            ovx, ovy = bodies.velocity(other.body)
            role = OpponentRole.FIELD_PLAYER if other is self.learner else other.role
            opponent = p.robot(x, y, theta, other.track_id, role, ox, oy, otheta, ovx, ovy)
            if opponent is not None:
                seen.append(opponent)
        mx, my, mtheta = p.own_pose(x, y, theta)
        model = WorldModel(
            stamp=self.time, source=self.source, cycle=self.cycle, episode=self.episode,
            last_episode_end=self._last_end, x=mx, y=my, theta=mtheta,
            v=p.velocity(robot.measured_v), omega=p.velocity(robot.measured_omega),
            stalled=robot.stalled, ball_in_fingers=self._in_fingers(pose, ball),
            kick_ready=self.time >= robot.kick_ready_at - 1e-9, opponents=seen,
            goals_for=self.goals_for, goals_against=self.goals_against)
        if seen_ball is not None:
            model.ball_visible = True
            # Like a real robot's world model, keep the noisy estimate within the walls: a ball
            # at a wall 5 m away is otherwise reported a few tenths of a metre behind it.
            model.ball_x, model.ball_y = self.config.field.nearest_inside(*seen_ball[:2])
            model.ball_vx, model.ball_vy = seen_ball[2:]
        if not robot.attacks_positive_x:
            _mirror(model)
        robot.last_model = model
        return model

    def truth(self) -> Truth:
        """The true state now."""
        return Truth(time=self.time, learner=self.learner.pose,
                     ball=tuple(self.ball.position), ball_velocity=tuple(self.ball.velocity),
                     opponents=[o.pose for o in self.opponents])


def _mirror(model: WorldModel) -> None:
    """Turn a world model into the frame of a robot attacking the other goal (in place)."""
    model.x, model.y = -model.x, -model.y
    model.theta = wrap_angle(model.theta + math.pi)
    model.ball_x, model.ball_y = -model.ball_x, -model.ball_y
    model.ball_vx, model.ball_vy = -model.ball_vx, -model.ball_vy
    model.goals_for, model.goals_against = model.goals_against, model.goals_for
    for o in model.opponents:
        o.x, o.y, o.vx, o.vy = -o.x, -o.y, -o.vx, -o.vy
        o.theta = wrap_angle(o.theta + math.pi)
