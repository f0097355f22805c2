"""Reading, setting and stepping pymunk objects at the cost of the Chipmunk call.

pymunk's properties build a ``Vec2d`` and check their argument in Python, and ``Space.step``
does its bookkeeping for callbacks and deferred changes around the C step: in the simulator's
loop that Python cost as much as the physics (profile in the README, "Speed"). These call
Chipmunk through pymunk's own cffi binding, with the same values; pymunk is pinned in the lock,
and ``tests/test_bodies.py`` checks them against pymunk's properties and ``Space.step``.
"""

from __future__ import annotations

import pymunk
from pymunk._chipmunk import lib


def position(body: pymunk.Body) -> tuple[float, float]:
    """A body's position (m)."""
    p = lib.cpBodyGetPosition(body._body)
    return p.x, p.y


def velocity(body: pymunk.Body) -> tuple[float, float]:
    """A body's velocity (m/s)."""
    v = lib.cpBodyGetVelocity(body._body)
    return v.x, v.y


def angle(body: pymunk.Body) -> float:
    """A body's angle (rad, not wrapped)."""
    return lib.cpBodyGetAngle(body._body)


def set_velocity(body: pymunk.Body, vx: float, vy: float) -> None:
    """Set a body's velocity (m/s)."""
    lib.cpBodySetVelocity(body._body, (vx, vy))


def set_angular_velocity(body: pymunk.Body, omega: float) -> None:
    """Set a body's angular velocity (rad/s)."""
    lib.cpBodySetAngularVelocity(body._body, omega)


def step(space: pymunk.Space, dt: float) -> None:
    """``space.step(dt)``, through pymunk when it has bookkeeping to do, else straight to C.

    pymunk's step also checks newly added bodies, releases removed shapes, and runs deferred
    additions, removals and post-step callbacks; with none of those pending it only calls
    ``cpSpaceStep``.
    """
    if (space._bodies_to_check or space._removed_shapes or space._add_later
            or space._remove_later or space._post_step_callbacks):
        space.step(dt)
    else:
        lib.cpSpaceStep(space._space, dt)
