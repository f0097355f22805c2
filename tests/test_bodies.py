"""The simulator's direct Chipmunk reads and steps agree with pymunk's own properties and step."""

from __future__ import annotations

import math

from sim_node import bodies
from sim_node.scenarios import reset
from sim_node.world import World
from worldmodel_node.model import OpponentRole


def _run(world: World, cycles: int) -> None:
    for i in range(cycles):
        if world.done is not None:
            reset(world, 'goalkeeper', world.done)
        world.step(0.8, 1.2 * math.sin(i / 9), i % 25 == 0)


def test_reads_are_pymunks_properties() -> None:
    world = World(seed=2)
    reset(world, 'goalkeeper')
    _run(world, 40)
    for body in (world.ball, world.learner.body, *(o.body for o in world.opponents)):
        assert bodies.position(body) == tuple(body.position)
        assert bodies.velocity(body) == tuple(body.velocity)
        assert bodies.angle(body) == body.angle
    bodies.set_velocity(world.ball, 0.25, -1.5)
    bodies.set_angular_velocity(world.learner.body, 0.75)
    assert tuple(world.ball.velocity) == (0.25, -1.5)
    assert world.learner.body.angular_velocity == 0.75


def test_step_is_pymunks_step() -> None:
    direct, through = World(seed=4), World(seed=4)
    for world in (direct, through):
        reset(world, 'goalkeeper')
        world.place_ball(1.0, 0.2, 3.0, -1.0)
    for _ in range(200):
        bodies.step(direct.space, 0.02)
        through.space.step(0.02)
    assert bodies.position(direct.ball) == bodies.position(through.ball)
    assert bodies.velocity(direct.ball) == bodies.velocity(through.ball)


def test_step_does_pymunks_bookkeeping_when_some_is_pending() -> None:
    world = World(seed=0)
    world.add_opponent(OpponentRole.GOALKEEPER)
    world.clear_opponents()  # removed shapes stay referenced until pymunk's next step
    assert world.space._removed_shapes
    bodies.step(world.space, 0.02)
    assert not world.space._removed_shapes
