"""Skill designs tried, taken back or kept for comparison: the ablation's variants.

Each is the adopted skill of ``skills.SKILLS`` with one thing changed (its features, actions,
conditions, scenario or budget), named for that change and documented with what it measured.
``AgentConfig.skill_overrides`` puts one in an agent's place of the skill it varies.
"""

from __future__ import annotations

from dataclasses import replace

from learner_node.skills import (
    _AHEAD,
    _HELD_SPEED,
    _OMEGA,
    _SHOT_AIM,
    _TURN_AIM,
    _V,
    APPROACH_DIMS,
    APPROACH_DIMS_NO_REACH,
    FREE_DIMS_NO_BALL,
    PI,
    SKILLS,
    Progress,
    _ball_seen,
    _clearance_failed_released,
    _freed,
    _in_clearing_domain,
    _in_danger,
    _in_dribble_domain,
    _in_shooting_range,
    _in_shot_domain,
    _in_turn_domain,
    _lost_or_stalled,
    _shot_missed_released,
    _way_to_ball_blocked,
)
from learner_node.tilecoding import Dimension
from sim_node.handcoded import AIM_TOLERANCE, aim_angle
from worldmodel_node.features import Features

APPROACH_DIMS_FITTED = (Dimension('ball_dist', 0.0, 4.0, 16), _AHEAD,
                        Dimension('v', 0.0, 1.0, 4))
"""Tried, not adopted (README, "approachBall brakes to the fingers"): distance in 0.25 m tiles
up to 4 m, speed over the 0-1 m/s approachBall commands. Quicker in its scenario, worse in the
game. The ablation's ``approach_features_fitted`` plays it."""


OBSTACLE_DIMS = (Dimension('obstacle_bearing', -PI / 2, PI / 2, 8),
                 Dimension('obstacle_dist', 0.0, 3.0, 6))
"""The nearest opponent as an obstacle on the way to the ball: its bearing from the ball's in
22.5 degree tiles (beyond 90 degrees, the end tiles: beside or behind, out of the way), its
distance in 0.5 m tiles up to 3 m (farther, or none seen: the end tile)."""

APPROACH_BLIND_TO_REACH = replace(SKILLS['approachBall'], dims=APPROACH_DIMS_NO_REACH,
                                  table_size=2**14)
"""approachBall before it saw its reach time (the ablation's ``approach_blind_to_reach``)."""
APPROACH_FIXED_TURNS = replace(
    APPROACH_BLIND_TO_REACH, omega_levels=(-1.0, -0.5, -0.2, 0.0, 0.2, 0.5, 1.0),
    steer_gains=False)
"""approachBall before its turns were gains on the ball's bearing (and before it saw its reach
time): seven fixed turn rates (fractions of the top rate) at each of its four speeds, 28
actions (the ablation's ``approach_fixed_turns``). The designs below that were tried and not
adopted were tried on it."""
APPROACH_FITTED = replace(APPROACH_FIXED_TURNS, dims=APPROACH_DIMS_FITTED)
"""approachBall with ``APPROACH_DIMS_FITTED`` (tried, not adopted; the ablation plays it)."""
APPROACH_SEES_KEEPER = replace(
    APPROACH_FIXED_TURNS, dims=(*APPROACH_DIMS_NO_REACH, *OBSTACLE_DIMS),
    groups=(('ball_dist', 'ball_angle', 'v'), ('ball_dist', 'obstacle_bearing', 'obstacle_dist')),
    table_size=2**15, scenario='approachBallNearKeeper')
"""Tried, not adopted (README, "approachBall's pre-training budget"): approachBall that sees the
goalkeeper, the nearest opponent's bearing from the ball's and its distance (``OBSTACLE_DIMS``)
tiled with the ball's distance in a group of its own beside the ball's group, pre-trained with
the keeper near the ball in half the executions (blind, 127 of its 144 stalls of a game, seed 0,
were within 0.9 m of the keeper). Its two groups learn at half the step size each: after 3000
executions seeds 0-1 succeed 90-94 % in the open, the blind approach 99 %. In the game it is
level with the blind approach pre-trained alike. The ablation's ``approach_sees_keeper``."""
APPROACH_BLIND_NEAR_KEEPER = replace(APPROACH_FIXED_TURNS, scenario='approachBallNearKeeper')
"""The blind approach pre-trained in ``APPROACH_SEES_KEEPER``'s scenario (the ablation's
``approach_blind_near_keeper``: what the features alone buy, against it)."""
APPROACH_LOOSE_STARTS = replace(APPROACH_FIXED_TURNS, scenario='approachBallLoose')
"""Tried, not adopted (README, "approachBall pre-trained on loose balls"; the ablation's
``approach_loose_starts``): half the pre-training executions start with a loose ball at the
fingers, where 2 of 3 of approachBall's game executions start and where it took 4.6 cycles to
the hand-coded approach's 1.2. In fig1's game (10 seeds, last 100 episodes) +69.4 against +74.4
(paired p = 0.013); under the hand-coded choice alone -85.9 against -78.6."""
APPROACH_LOOSE_STARTS_6X = replace(APPROACH_LOOSE_STARTS, pretrain_factor=6)
"""``APPROACH_LOOSE_STARTS`` pre-trained 6x, so that the starts from afar keep the adopted 3x
budget and the loose ones come on top (the ablation's ``approach_loose_starts_6x``): +71.6
against +74.4 (p = 0.15)."""
APPROACH_BEARING_FINE = replace(APPROACH_FIXED_TURNS, dims=(
    APPROACH_DIMS_NO_REACH[0], Dimension('ball_angle', -PI / 4, PI / 4, 12),
    APPROACH_DIMS_NO_REACH[2]))
"""Tried, not adopted (README, "approachBall's bearing in 7.5 degree tiles"; the ablation's
``approach_bearing_fine``): the ball's bearing in 7.5 degree tiles within +-45 degrees, where
the approach steers (beyond, the end tiles: turn hard), instead of 15 degree tiles within +-90.
From afar the learned approach zigzags at about +-5 degrees, inside one of those tiles. In
fig1's game (10 seeds, last 100 episodes) +72.4 against +74.4 (p = 0.13 the other way)."""
APPROACH_ONE_BUDGET = replace(SKILLS['approachBall'], pretrain_factor=1)
"""approachBall pre-trained with the common budget, as before it had 3x (the ablation's
``approach_pretraining_1x``)."""
APPROACH_FIVE_BUDGETS = replace(SKILLS['approachBall'], pretrain_factor=5)
"""approachBall pre-trained 5x, past the adopted 3x (the ablation's ``approach_pretraining_5x``:
whether a larger budget buys more)."""
APPROACH_WHILE_STALLED = replace(
    SKILLS['approachBall'], applicable=lambda f: _ball_seen(f) and not f.ball_in_fingers)
"""approachBall applying while stalled, as before it stopped applying in its own failure state
(the ablation's ``approach_while_stalled`` plays it)."""
APPROACH_DRIVES_ON = replace(SKILLS['approachBall'], failure=_lost_or_stalled)
"""approachBall before a ball reached too fast failed it: it drove on with the ball until slow
enough to hand it over (the ablation's ``approach_drives_on_too_fast`` plays it)."""
APPROACH_ANY_SPEED = replace(SKILLS['approachBall'],
                             success=lambda f, p: f.ball_in_fingers)
"""approachBall done once the ball is between the fingers, at any speed: the skills that take
over slow down themselves (with ``TURN_DRIVES_ON``, the ablation's
``approach_any_speed_turn_drives_on``)."""
APPROACH_FINGER_GAP = replace(SKILLS['approachBall'], dims=(
    APPROACH_DIMS[0], _AHEAD, Dimension('v', 0.0, 1.0, 4), APPROACH_DIMS[3],
    Dimension('finger_gap', 0.0, 1.0, 5)))
"""Tried, not adopted (README, "Why approachBall is slower"; the ablation's
``approach_finger_gap``): the last metre to the fingers in 0.2 m tiles (``finger_gap``), and the
speed over the 0-1 m/s the approach commands, where a robot creeping up to the ball sees neither
its reach time (beyond every tile) nor its distance (inside one 0.5 m tile). In its scenario
1.18x the hand-coded cycles against 1.24x (10 seeds, ``tools/skill_scan.py``, paired p = 0.08);
in fig1's game level (+79.1 against +78.3 over the last 100, p = 0.22)."""
APPROACH_ARRIVAL_LEVEL = replace(SKILLS['approachBall'], v_levels=(0.0, 0.3, 0.5, 1.0))
"""Tried in its scenario, not adopted (the ablation's ``approach_arrival_level``): a speed level
of 0.5 m/s, two noise sigmas of the measured speed below the hand-over's 0.6, instead of 0.6,
which arrives at the limit. 1.26x the hand-coded cycles (10 seeds, ``tools/skill_scan.py``)."""
TURN_IN_DOMAIN = replace(SKILLS['turnBall'], scenario='turnBallInDomain')
"""Tried, not adopted (the ablation's ``turn_in_domain``; README, "Tried, not adopted: turnBall
pre-trained across its domain"): pre-trained from 10 to 180 degrees off the goal, the whole of
its domain, instead of from behind (more than 90 degrees off) only. No pre-trained turn then
goes the long way round from a near aim (6 of 20 seeds did), but alone under the hand-coded
choice it returns +4.9 (paired p = 0.14, seeds 0-19) and in fig1's game -2.5 (p = 0.14)."""
TURN_SPEED_FITTED = replace(SKILLS['turnBall'], dims=(_TURN_AIM, _OMEGA, _HELD_SPEED))
"""Tried in its scenario, not adopted (the ablation's ``turn_speed_fitted``): turnBall's speed in
0.2 m/s tiles over the hand-over speeds, instead of 0.5 m/s tiles over +-1 m/s."""
TURN_DRIVES_ON = replace(
    SKILLS['turnBall'], dims=(_TURN_AIM, _OMEGA, _HELD_SPEED),
    v_levels=(0.3, 0.45, 0.6), scenario='turnBallUnderWay', pretrain_factor=3)
"""turnBall that may drive on with the ball: handed it under way (approachBall hands over at a
median 0.45 m/s), it sees its speed in 0.2 m/s tiles and slows down in steps a held ball
follows (from 0.6 m/s a command of 0.45 keeps it, 0.3 loses it in 3 cycles; from rest every
level keeps it at the turn rates offered), pre-trained under way, 3x the budget (seed 0: 2 %
success after 1250 executions, 77 % after 1750, 90 % after 2000). As many actions as before:
with the old levels 0.1 and 0.2 kept beside these it learned nothing in 4000 executions. Tried,
not adopted: in the game it succeeds more often, and the return does not follow (README). The
ablation's ``turn_drives_on`` plays it."""
TURN_SEES_WALL = replace(SKILLS['turnBall'], dims=(
    _TURN_AIM, _OMEGA, _V, Dimension('wall_ahead', 0.0, 1.2, 4)),
    groups=(('aim_angle', 'omega', 'v'), ('aim_angle', 'wall_ahead')))
"""turnBall seeing the wall ahead, in 0.3 m tiles up to 1.2 m (the ablation's
``turn_sees_wall``). Blind to it, the turn learned in the open field pushes a ball held against a
side wall along it without turning: seed 1, under the hand-coded choice, 47 of its 54 game
executions that ran into the 100-cycle limit began within 0.7 m of a wall, repeating
(0.3 m/s, 0.15 of the top turn rate); the hand-coded turn (0.2 m/s, 0.22) gets round."""
SHOOT_AT_REST = replace(SKILLS['shootGoal'], dims=_SHOT_AIM, v_levels=(0.0,),
                        scenario='shootGoal', pretrain_factor=4)
"""shootGoal before it could drive on: blind to its speed, it only stops, pre-trained from rest
(4x the budget). Handed the ball under way it brakes, and a robot braking from 0.4 m/s or more
loses the ball (README, "Why shootGoal's game learning cost"). The ablation's
``shoot_at_rest`` plays it."""
SHOOT_AWAY_FACING_ANYWHERE = replace(
    SKILLS['shootAway'],
    applicable=_in_danger, scenario='shootAwayFacingAnywhere')
"""shootAway before it needed the own goal behind: it applied with the ball held in danger at
any heading, pre-trained from any heading, and kicked facing its own goal (README, "Why the
learned skills missed together"). The ablation's ``clear_facing_anywhere`` plays it."""
FREE_BACKS_OFF = replace(SKILLS['freeFromStall'], dims=FREE_DIMS_NO_BALL, success=_freed,
                         scenario='freeFromStallAtKeeper')
"""freeFromStall before its goal was the way to the ball: done once loose, blind to where the ball
lies, pre-trained with the ball out of the way (the ablation's ``free_backs_off``)."""
FREE_BY_POSE = replace(
    FREE_BACKS_OFF, dims=(_V, Dimension('x', -4.5, 4.5, 6), Dimension('y', -2.5, 2.5, 4),
                          Dimension('theta', -PI, PI, 8, wrap=True)),
    scenario='freeFromStall', table_size=2**14)
"""freeFromStall before it saw what stopped it: its speed and pose on the field, pre-trained
only against the side walls (the ablation's ``free_by_pose``). Its pose tiles in front of the
goal were never visited there, and it freed the robot in 0.67 of its game starts at the keeper
(the hand-coded skill in all)."""
FREE_BY_POSE_AT_KEEPER = replace(FREE_BY_POSE, scenario='freeFromStallAtKeeper')
"""``FREE_BY_POSE`` pre-trained as freeFromStall is, half its executions at the keeper (the
ablation's ``free_by_pose_at_keeper``): what the scenario alone buys."""


def _aimed_to_shoot(f: Features, p: Progress) -> bool:
    """In range and aimed within the hand-coded shot's own tolerance, slow enough to hand over."""
    return _in_shooting_range(f, p) and abs(aim_angle(f)) < AIM_TOLERANCE


DRIBBLE_AIMED_TO_SHOOT = replace(SKILLS['dribbleBall'], success=_aimed_to_shoot)
"""Tried in its scenario and its game alone, not adopted (the ablation's
``dribble_aimed_to_shoot``; README, "Tried, not adopted: dribbleBall aimed for the shot"):
handing over a ball aimed within 4 degrees (the hand-coded shot's tolerance) instead of 10.
The shot after a hand-over 0-2 degrees off succeeds in 0.97-0.99 of its executions, 6-10 off in
0.17-0.32, and the learned dribble hands over anywhere within 10. Alone under the hand-coded
choice +1.0 (paired p = 0.36, seeds 0-9): aiming to 4 costs the cycles the shots save. In
fig1's game -0.9 over the last 100 episodes (two-sided p = 0.36)."""
DRIBBLE_AIM_FINE = replace(DRIBBLE_AIMED_TO_SHOOT, dims=(
    SKILLS['dribbleBall'].dims[0], Dimension('aim_angle', -PI, PI, 36, wrap=True),
    SKILLS['dribbleBall'].dims[2]))
"""``DRIBBLE_AIMED_TO_SHOOT`` seeing its aim in 10 degree tiles instead of 30 (the ablation's
``dribble_aim_fine``), tried the same way, not adopted: +1.1 (p = 0.41), and with the same
budget it succeeds in 0.82 of its scenario's executions against 0.97."""
DRIBBLE_TO_RANGE = replace(SKILLS['dribbleBall'], success=_in_shooting_range,
                           scenario='dribbleBallNear')
"""The dribbleBall before it had to hand over a shot position: done in range, aimed or not,
pre-trained from 3.5-6.5 m (the ablation's ``dribble_to_range`` plays it)."""
SHOT_BLOCKED_RUNS_ON = replace(SKILLS['shootGoal'], failure=_shot_missed_released)
"""shootGoal before a blocked kick decided it: a kick that left the ball pinned between the
fingers ran on to the 150-cycle limit (with ``CLEARANCE_BLOCKED_RUNS_ON``, the ablation's
``kicks_blocked_run_on``)."""
CLEARANCE_BLOCKED_RUNS_ON = replace(SKILLS['shootAway'], failure=_clearance_failed_released)
"""shootAway before a blocked kick decided it."""


def _stalled(f: Features) -> bool:
    return f.stalled


def _free_of_opponent_between(f: Features, p: Progress) -> bool:
    """Loose, and no opponent between the robot and the ball (a ball against one is not seen)."""
    return _freed(f, p) and not _way_to_ball_blocked(f)


PINNED_PLAYS_ON = (
    ('shootGoal', replace(SKILLS['shootGoal'], applicable=_in_shot_domain)),
    ('turnBall', replace(SKILLS['turnBall'], applicable=_in_turn_domain)),
    ('dribbleBall', replace(SKILLS['dribbleBall'], applicable=_in_dribble_domain)),
    ('shootAway', replace(SKILLS['shootAway'], applicable=_in_clearing_domain)),
    ('freeFromStall', replace(SKILLS['freeFromStall'], applicable=_stalled,
                              success=_free_of_opponent_between,
                              scenario='freeFromStallBlocked')))
"""The skills before a pinned ball was freeFromStall's (the ablation's ``pinned_plays_on``): the
ball held against an opponent, the shot, the turn, the dribble and the clearance applied as
anywhere else, freeFromStall only to a stall and done with the ball against the keeper ahead,
pre-trained without pinned balls."""
