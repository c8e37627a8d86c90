"""Compiled control loop of the soccer world: one native call per decision.

:func:`decision` runs the control steps of one decision (motor schemas, headings, kicks, the
physics substeps through Chipmunk's C API, goals, the referee rules) and the perception at its
end; :func:`substeps` is the physics part alone (:meth:`soccer.physics.SoccerPhysics.advance`).
Both compute exactly the numbers of the Python reference (``SoccerSimulation(...,
compiled=False)``, :mod:`soccer.behaviours`, :mod:`soccer.perception`): the same operations in
the same order, no fast-math, CPython's own ``math.hypot`` algorithm, and numpy's ziggurat for the
normal draws, read from the generator's own bit stream. ``tests/soccer/test_speed_equivalence.py``
checks states and trajectories bit for bit.

The Chipmunk binding, the generator and the arithmetic helpers are :mod:`soccer._chipmunk`;
:func:`substeps`, :func:`hypot`, :func:`standard_normal`, :func:`bitgen_handles`,
:data:`AVAILABLE` and :data:`BALL_VELOCITY_FUNC` are imported from there and importable here.
Numba checks a cached kernel against its own source file only: after editing
``soccer/_chipmunk.py``, delete the cached kernels of this module (``soccer/__pycache__/_compiled*``
or ``NUMBA_CACHE_DIR``) so that they are compiled again.

Examples
--------
>>> hypot(3.0, 4.0)
5.0
"""

from __future__ import annotations

import math

import numpy as np

from gametheory._jit import njit
from soccer._chipmunk import (
    _BALL,
    _N,
    _SPACE,
    AVAILABLE,
    BALL_VELOCITY_FUNC,
    _read_flat,
    _reindex,
    _run_substeps,
    _set_position,
    _set_velocity,
    _standard_normal,
    bitgen_handles,
    hypot,
    standard_normal,
    substeps,
)

__all__ = [
    "AVAILABLE", "BALL_VELOCITY_FUNC", "bitgen_handles", "decision", "hypot", "motor_vectors",
    "read_state",
    "standard_normal", "substeps", "team_states",
]

_jit = njit


_TINY = 1e-12
_TWO_PI = 2.0 * math.pi


@_jit
def _motor_vectors(flat: np.ndarray, acts: np.ndarray, c: np.ndarray, out: np.ndarray) -> None:
    # BehaviourController.motor_vectors, operation for operation.
    L = c[0]
    kd = c[1]
    R = c[2]
    a_s = c[3]
    a_inv = c[4]
    r_b = c[5]
    s_s = c[6]
    s_inv = c[7]
    dz = c[8]
    g_av = c[9]
    g_k = c[10]
    g_sw = c[11]
    g_h = c[12]
    g_kg = c[13]
    g_kk = c[14]
    px = np.empty(3)
    py = np.empty(3)
    ax_ = np.empty(3)
    ay_ = np.empty(3)
    for team in range(2):
        base = 3 * team
        if team == 1:
            for k in range(3):
                px[k] = -flat[4 * (base + k)]
                py[k] = -flat[4 * (base + k) + 1]
            qx = -flat[24]
            qy = -flat[25]
        else:
            for k in range(3):
                px[k] = flat[4 * k]
                py[k] = flat[4 * k + 1]
            qx = flat[24]
            qy = flat[25]
        ux = L - qx
        uy = -qy
        n = math.sqrt(ux * ux + uy * uy)
        if n > _TINY:
            ksx = qx - kd * ux / n
            ksy = qy - kd * uy / n
        else:
            ksx = qx
            ksy = qy
        for k in range(3):
            ax_[k] = 0.0
            ay_[k] = 0.0
        for a, b in ((0, 1), (0, 2), (1, 2)):
            dx = px[a] - px[b]
            dy = py[a] - py[b]
            d = math.sqrt(dx * dx + dy * dy)
            if d > _TINY:
                m = (a_s - (d - R)) * a_inv
                if m > 0.0:
                    w = (m if m < 1.0 else 1.0) / d
                    ax_[a] += w * dx
                    ay_[a] += w * dy
                    ax_[b] -= w * dx
                    ay_[b] -= w * dy
        for k in range(3):
            act = acts[base + k]
            x = px[k]
            y = py[k]
            avx = ax_[k]
            avy = ay_[k]
            if act == 0 or act == 2:
                dx = ksx - x
                dy = ksy - y
                d = math.sqrt(dx * dx + dy * dy)
                if d > _TINY:
                    kx = dx / d
                    ky = dy / d
                else:
                    kx = 0.0
                    ky = 0.0
                if act == 0:
                    vx = g_av * avx + g_k * kx
                    vy = g_av * avy + g_k * ky
                else:
                    dx = -L - x
                    dy = -y
                    d = math.sqrt(dx * dx + dy * dy)
                    if d > dz and d > _TINY:
                        vx = g_kg * dx / d + g_kk * kx
                        vy = g_kg * dy / d + g_kk * ky
                    else:
                        vx = g_kk * kx
                        vy = g_kk * ky
            else:
                hx = 0.5 * (qx - L)
                hy = 0.5 * qy
                dx = hx - x
                dy = hy - y
                d = math.sqrt(dx * dx + dy * dy)
                if d > _TINY:
                    vx = g_h * dx / d
                    vy = g_h * dy / d
                else:
                    vx = 0.0
                    vy = 0.0
                bx = x - qx
                by = y - qy
                d = math.sqrt(bx * bx + by * by)
                if d > _TINY:
                    m = (s_s - (d - r_b)) * s_inv
                    if m > 0.0:
                        tx = -by / d
                        ty = bx / d
                        if tx * (hx - x) + ty * (hy - y) < 0.0:
                            tx = -tx
                            ty = -ty
                        m = g_sw * (m if m < 1.0 else 1.0)
                        vx += m * tx
                        vy += m * ty
                vx += g_av * avx
                vy += g_av * avy
            if team == 1:
                out[2 * (base + k)] = -vx
                out[2 * (base + k) + 1] = -vy
            else:
                out[2 * k] = vx
                out[2 * k + 1] = vy


@_jit
def motor_vectors(flat: np.ndarray, acts: np.ndarray, consts: np.ndarray, out: np.ndarray) -> None:
    """World-frame motor vectors ``vx0, vy0, vx1, ...`` into ``out``
    (``BehaviourController.motor_vectors``; ``consts`` is the controller's constants)."""
    _motor_vectors(flat, acts, consts, out)


@_jit
def _area(dx: float, dy: float, n_areas: int) -> int:
    # soccer.perception._area1, _area2, _area4.
    if n_areas == 1:
        return 0
    if n_areas == 2:
        return 0 if dx >= 0.0 else 1
    ady = -dy if dy < 0.0 else dy
    if dx >= ady:
        return 0
    if -dx >= ady:
        return 2
    adx = -dx if dx < 0.0 else dx
    return 1 if dy > adx else 3


@_jit
def _team_states(flat: np.ndarray, areas: np.ndarray, out: np.ndarray) -> None:
    # Perception.team_states_fast.
    n_ball = areas[0]
    n_opp = areas[1]
    n_mate = areas[2]
    w_ball = n_opp * n_mate
    w_opp = n_mate
    f = n_ball * n_opp * n_mate
    bx = flat[24]
    by = flat[25]
    for team in range(2):
        base = 3 * team
        o = 3 - base
        s = 1.0 if team == 0 else -1.0
        state = 0
        for i in range(base, base + 3):
            x = flat[4 * i]
            y = flat[4 * i + 1]
            ox = flat[4 * o] - x
            oy = flat[4 * o + 1] - y
            best = ox * ox + oy * oy
            for j in (o + 1, o + 2):
                dx = flat[4 * j] - x
                dy = flat[4 * j + 1] - y
                d2 = dx * dx + dy * dy
                if d2 < best:
                    best = d2
                    ox = dx
                    oy = dy
            m1 = base if i != base else base + 1
            m2 = base + 2 if i != base + 2 else base + 1
            mx = flat[4 * m1] - x
            my = flat[4 * m1 + 1] - y
            dx = flat[4 * m2] - x
            dy = flat[4 * m2 + 1] - y
            if dx * dx + dy * dy < mx * mx + my * my:
                mx = dx
                my = dy
            code = (
                _area(s * (bx - x), s * (by - y), n_ball) * w_ball
                + _area(s * ox, s * oy, n_opp) * w_opp
                + _area(s * mx, s * my, n_mate)
            )
            state = state * f + code
        out[team] = state


@_jit
def team_states(flat: np.ndarray, areas: np.ndarray, out: np.ndarray) -> None:
    """Both team states of a flat state into ``out`` (``Perception.team_states_fast``)."""
    _team_states(flat, areas, out)


# Constants of a decision, in the order of SoccerSimulation._compiled_consts.
_C_NOISE, _C_TURN, _C_VMAX, _C_GAP2, _C_KD, _C_CDT, _C_XLIM, _C_YLIM, _C_AIM = range(9)
_C_KNOISE, _C_KSPEED, _C_DECAY, _C_STALL, _C_CLOCK, _C_SUBDT, _C_GX, _C_GY, _C_ATTACK = range(
    9, 18
)


@_jit
def decision(
    handles: np.ndarray, consts: np.ndarray, schema_consts: np.ndarray, areas: np.ndarray,
    n_control: int, n_substeps: int, acts: np.ndarray, headings: np.ndarray,
    referee: np.ndarray, counters: np.ndarray, rng: np.ndarray, flat: np.ndarray,
    ticks: np.ndarray, last_touch: np.ndarray, in_contact: np.ndarray, goal_out: np.ndarray,
    states_out: np.ndarray,
) -> tuple[int, int]:
    """Run one decision: up to ``n_control`` control steps, or to the one with a goal.

    Mutates ``headings``, ``referee`` (stall distance, shot clock), ``counters`` (restarts),
    ``flat`` (the state after the decision), ``ticks`` and the world; writes the two team states
    into ``states_out``. Returns ``(goal, control steps run)``.
    """
    heading_noise = consts[_C_NOISE]
    max_turn = consts[_C_TURN]
    vmax = consts[_C_VMAX]
    kd = consts[_C_KD]
    cdt = consts[_C_CDT]
    x_lim = consts[_C_XLIM]
    y_lim = consts[_C_YLIM]
    aim_tol = consts[_C_AIM]
    kick_noise = consts[_C_KNOISE]
    kick_speed = consts[_C_KSPEED]
    stall_decay = consts[_C_DECAY]
    stall_distance = consts[_C_STALL]
    shot_clock = consts[_C_CLOCK]
    sub_dt = consts[_C_SUBDT]
    goal_x = consts[_C_GX]
    goal_y = consts[_C_GY]
    attack = consts[_C_ATTACK]
    pi = math.pi
    ball = handles[_BALL]
    space = handles[_SPACE]
    motor = np.empty(2 * _N)
    velocities = np.empty(2 * _N)
    noise = np.zeros(_N)
    goal = 0
    steps = 0
    for _ in range(n_control):
        steps += 1
        kick_gap2 = consts[_C_GAP2]
        bx = flat[24]
        by = flat[25]
        _motor_vectors(flat, acts, schema_consts, motor)
        if heading_noise > 0.0:
            for i in range(_N):
                noise[i] = 0.0 + heading_noise * _standard_normal(rng)
        kick_robot = -1
        for i in range(_N):
            vx = motor[2 * i]
            vy = motor[2 * i + 1]
            norm = math.sqrt(vx * vx + vy * vy)
            h = headings[i]
            if norm > 1e-9:
                turn = (math.atan2(vy, vx) + noise[i] - h + pi) % _TWO_PI - pi
                if turn > max_turn:
                    turn = max_turn
                elif turn < -max_turn:
                    turn = -max_turn
                h = (h + turn) % _TWO_PI
                headings[i] = h
                speed = vmax * (norm if norm < 1.0 else 1.0)
            else:
                speed = 0.0
            c = math.cos(h)
            s = math.sin(h)
            vx = speed * c
            vy = speed * s
            xi = flat[4 * i]
            yi = flat[4 * i + 1]
            nx = xi + vx * cdt
            if nx > x_lim or nx < -x_lim:
                vx = 0.0
            ny = yi + vy * cdt
            if ny > y_lim or ny < -y_lim:
                vy = 0.0
            velocities[2 * i] = vx
            velocities[2 * i + 1] = vy
            if acts[i] != 1:
                gx = bx - (xi + kd * c)
                gy = by - (yi + kd * s)
                gap2 = gx * gx + gy * gy
                if gap2 <= kick_gap2:
                    kick_robot = i
                    kick_gap2 = gap2
        if kick_robot >= 0:
            i = kick_robot
            h = headings[i]
            attack_x = attack if i < 3 else -attack
            aim = math.atan2(-by, attack_x - bx)
            if abs((h - aim + pi) % _TWO_PI - pi) <= aim_tol:
                if kick_noise > 0.0:
                    h += 0.0 + kick_noise * _standard_normal(rng)
                _set_velocity(ball, kick_speed * math.cos(h), kick_speed * math.sin(h))
                last_touch[i] = ticks[0] * sub_dt
        goal = _run_substeps(handles, velocities, n_substeps, sub_dt, goal_x, goal_y, ticks,
                             last_touch, in_contact, goal_out)
        _read_flat(handles, flat)
        if goal != 0:
            referee[0] = 0.0
            referee[1] = 0.0
            break
        x = flat[24]
        y = flat[25]
        stall = stall_decay * referee[0] + hypot(x - bx, y - by)
        clock = referee[1] + cdt
        referee[0] = stall
        referee[1] = clock
        if stall < stall_distance or clock >= shot_clock:
            referee[0] = 0.0
            referee[1] = 0.0
            if x != 0.0 or y != 0.0 or flat[26] != 0.0 or flat[27] != 0.0:
                _set_position(ball, 0.0, 0.0)
                _reindex(space, ball)
                _set_velocity(ball, 0.0, 0.0)
                counters[0] += 1
                _read_flat(handles, flat)
    _team_states(flat, areas, states_out)
    return goal, steps


@_jit
def read_state(handles: np.ndarray, flat: np.ndarray) -> None:
    """``[x, y, vx, vy]`` of robots 0-5 and the ball into ``flat`` (28 numbers)."""
    _read_flat(handles, flat)
