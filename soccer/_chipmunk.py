"""Chipmunk from native code, and the generator and arithmetic the compiled soccer loop needs.

The binding and helpers of :mod:`soccer._compiled`: Chipmunk's C functions as Numba
intrinsics (``_space_step``, ``_reindex``, the position, velocity and force getters and
setters), the bit generator of a ``numpy.random.Generator`` read from native code
(:func:`bitgen_handles`, :func:`standard_normal`), CPython's ``math.hypot``
(:func:`hypot`), the ball's velocity function and the physics substeps (:func:`substeps`).

Chipmunk is called by symbol: its functions' addresses (from pymunk's cffi library) are
registered with LLVM under ``soccer_cp...`` names, so cached machine code resolves them in every
process. Functions taking or returning a ``cpVect`` are declared with two ``double`` s instead:
the two are passed and returned in the same registers under the System V x86-64 and AArch64
calling conventions, the only ones :data:`AVAILABLE` accepts (elsewhere the Python reference
runs).

The ball's deceleration is a compiled Chipmunk velocity function (:data:`BALL_VELOCITY_FUNC`).
Chipmunk passes it no user pointer, so the ball's two constants travel in the ball's force, which
nothing else reads: a custom velocity function replaces the only Chipmunk code that applies it.

Examples
--------
>>> hypot(3.0, 4.0)
5.0
"""

from __future__ import annotations

import ctypes
import math
import platform
import sys
from typing import Any

import llvmlite.binding as llb
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic as _numba_intrinsic
from numba.np.random._constants import (  # numpy's ziggurat tables, as numba ships them
    fi_double,
    ki_double,
    wi_double,
    ziggurat_nor_inv_r,
    ziggurat_nor_r,
)
from pymunk._chipmunk_cffi import ffi as _ffi
from pymunk._chipmunk_cffi import lib as _lib

from gametheory._jit import cfunc, njit

__all__ = [
    "AVAILABLE", "BALL_VELOCITY_FUNC", "bitgen_handles", "hypot", "standard_normal",
    "substeps",
]

#: The compiled loop runs where a ``cpVect`` travels like two doubles (see the module docstring).
AVAILABLE = sys.platform != "win32" and platform.machine().lower() in (
    "x86_64", "amd64", "aarch64", "arm64"
)

_jit = njit

_CHIPMUNK = (
    "cpSpaceStep", "cpSpaceReindexShapesForBody", "cpBodyGetPosition", "cpBodySetPosition",
    "cpBodyGetVelocity", "cpBodySetVelocity", "cpBodyGetForce",
)
for _name in _CHIPMUNK:
    llb.add_symbol(
        "soccer_" + _name, int(_ffi.cast("uintptr_t", _ffi.addressof(_lib, _name)))
    )

# Typed as Any: an intrinsic's Python signature includes the typing context it never receives.
intrinsic: Any = _numba_intrinsic

_DOUBLE = ir.DoubleType()
_VOIDPTR = cgutils.voidptr_t
_VEC = ir.LiteralStructType([_DOUBLE, _DOUBLE])


def _extern(builder: Any, name: str, ret: Any, args: list[Any]) -> Any:
    return cgutils.get_or_insert_function(builder.module, ir.FunctionType(ret, args), name)


@intrinsic
def _space_step(typingctx: Any, space: Any, dt: Any) -> Any:
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        fn = _extern(builder, "soccer_cpSpaceStep", ir.VoidType(), [_VOIDPTR, _DOUBLE])
        builder.call(fn, [builder.inttoptr(args[0], _VOIDPTR), args[1]])
        return context.get_dummy_value()

    return types.void(types.intp, types.float64), codegen


@intrinsic
def _reindex(typingctx: Any, space: Any, body: Any) -> Any:
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        fn = _extern(builder, "soccer_cpSpaceReindexShapesForBody", ir.VoidType(),
                     [_VOIDPTR, _VOIDPTR])
        builder.call(fn, [builder.inttoptr(a, _VOIDPTR) for a in args])
        return context.get_dummy_value()

    return types.void(types.intp, types.intp), codegen


def _getter(name: str) -> Any:
    @intrinsic
    def get(typingctx: Any, body: Any) -> Any:
        def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
            fn = _extern(builder, "soccer_" + name, _VEC, [_VOIDPTR])
            vec = builder.call(fn, [builder.inttoptr(args[0], _VOIDPTR)])
            return context.make_tuple(
                builder, sig.return_type,
                [builder.extract_value(vec, 0), builder.extract_value(vec, 1)],
            )

        return types.UniTuple(types.float64, 2)(types.intp), codegen

    return get


def _setter(name: str) -> Any:
    @intrinsic
    def put(typingctx: Any, body: Any, x: Any, y: Any) -> Any:
        def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
            fn = _extern(builder, "soccer_" + name, ir.VoidType(), [_VOIDPTR, _DOUBLE, _DOUBLE])
            builder.call(fn, [builder.inttoptr(args[0], _VOIDPTR), args[1], args[2]])
            return context.get_dummy_value()

        return types.void(types.intp, types.float64, types.float64), codegen

    return put


_get_position = _getter("cpBodyGetPosition")
_get_velocity = _getter("cpBodyGetVelocity")
_get_force = _getter("cpBodyGetForce")
_set_position = _setter("cpBodySetPosition")
_set_velocity = _setter("cpBodySetVelocity")


@intrinsic
def _next_uint64(typingctx: Any, fn: Any, state: Any) -> Any:
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        fnty = ir.FunctionType(ir.IntType(64), [_VOIDPTR])
        ptr = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(ptr, [builder.inttoptr(args[1], _VOIDPTR)])

    return types.uint64(types.intp, types.intp), codegen


@intrinsic
def _next_double(typingctx: Any, fn: Any, state: Any) -> Any:
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        fnty = ir.FunctionType(_DOUBLE, [_VOIDPTR])
        ptr = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(ptr, [builder.inttoptr(args[1], _VOIDPTR)])

    return types.float64(types.intp, types.intp), codegen


def bitgen_handles(rng: np.random.Generator) -> np.ndarray:
    """``[state, next_uint64, next_double]`` addresses of ``rng``'s bit generator.

    The caller keeps ``rng`` alive while the addresses are in use.
    """
    iface = rng.bit_generator.ctypes
    return np.array([
        iface.state_address,
        ctypes.cast(iface.next_uint64, ctypes.c_void_p).value,
        ctypes.cast(iface.next_double, ctypes.c_void_p).value,
    ], dtype=np.intp)


@_jit
def _standard_normal(rng: np.ndarray) -> float:
    # numpy's random_standard_normal (the ziggurat of Generator.normal), draw for draw.
    state = rng[0]
    while True:
        r = _next_uint64(rng[1], state)
        idx = r & 0xff
        r >>= 8
        sign = r & 0x1
        rabs = (r >> 1) & 0x000fffffffffffff
        x = rabs * wi_double[idx]
        if sign & 0x1:
            x = -x
        if rabs < ki_double[idx]:
            return x
        if idx == 0:
            while True:
                xx = -ziggurat_nor_inv_r * np.log1p(-_next_double(rng[2], state))
                yy = -np.log1p(-_next_double(rng[2], state))
                if yy + yy > xx * xx:
                    if (rabs >> 8) & 0x1:
                        return -(ziggurat_nor_r + xx)
                    return ziggurat_nor_r + xx
        elif ((fi_double[idx - 1] - fi_double[idx]) * _next_double(rng[2], state)
              + fi_double[idx]) < np.exp(-0.5 * x * x):
            return x


@_jit
def standard_normal(rng: np.ndarray) -> float:
    """One draw of ``numpy.random.Generator.standard_normal`` from :func:`bitgen_handles`."""
    return _standard_normal(rng)


@_jit
def _two_product(a: float, b: float) -> tuple[float, float]:
    # Dekker's exact product: the same (hi, lo) pair as an fma, since hi = fl(a * b).
    p = a * b
    c = 134217729.0 * a
    ah = c - (c - a)
    al = a - ah
    c = 134217729.0 * b
    bh = c - (c - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@_jit
def hypot(x: float, y: float) -> float:
    """``math.hypot(x, y)`` with CPython's algorithm (libm's may differ in the last bit).

    CPython scales by a power of two, squares exactly, sums with compensation and corrects the
    square root once (``Modules/mathmodule.c``, ``vector_norm``).
    """
    ax = abs(x)
    ay = abs(y)
    if math.isnan(ax) or math.isnan(ay):
        if math.isinf(ax) or math.isinf(ay):
            return math.inf
        return math.nan
    big = ax if ax > ay else ay
    if math.isinf(big):
        return big
    if big == 0.0:
        return big
    _, e = math.frexp(big)
    if e < -1023:
        return 2.2250738585072014e-308 * hypot(ax / 2.2250738585072014e-308,
                                               ay / 2.2250738585072014e-308)
    scale = math.ldexp(1.0, -e)
    csum = 1.0
    frac1 = 0.0
    frac2 = 0.0
    for v in (ax, ay):
        v *= scale
        hi, lo = _two_product(v, v)
        s = csum + hi
        frac2 += (csum - s) + hi
        csum = s
        frac1 += lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    hi, lo = _two_product(-h, h)
    s = csum + hi
    frac2 += (csum - s) + hi
    csum = s
    frac1 += lo
    v = csum - 1.0 + (frac1 + frac2)
    h += v / (2.0 * h)
    return h / scale


@cfunc(types.void(types.intp, types.float64, types.float64, types.float64, types.float64))
def _ball_velocity(body: int, gx: float, gy: float, damping: float, dt: float) -> None:
    # The Python reference's deceleration: constant deceleration, capped speed; the constants
    # (deceleration, cap) are the ball's force (see the module docstring).
    decel, cap = _get_force(body)
    vx, vy = _get_velocity(body)
    speed = hypot(vx, vy)
    if speed > 0.0:
        new = min(max(speed - decel * dt, 0.0), cap)
        scale = new / speed
        _set_velocity(body, vx * scale, vy * scale)


#: Address of the compiled ball velocity function (a ``cpBodyVelocityFunc``).
BALL_VELOCITY_FUNC = int(_ball_velocity.address)

# Layout of the handle array of a world: the space, robots 0-5, the ball.
_SPACE = 0
_BALL = 7
_N = 6


@_jit
def _read_flat(handles: np.ndarray, flat: np.ndarray) -> None:
    for k in range(_N + 1):
        body = handles[1 + k]
        x, y = _get_position(body)
        vx, vy = _get_velocity(body)
        flat[4 * k] = x
        flat[4 * k + 1] = y
        flat[4 * k + 2] = vx
        flat[4 * k + 3] = vy


@_jit
def _run_substeps(
    handles: np.ndarray, velocities: np.ndarray, n_substeps: int, dt: float, gx: float,
    gy: float, ticks: np.ndarray, last_touch: np.ndarray, in_contact: np.ndarray,
    goal_out: np.ndarray,
) -> int:
    space = handles[_SPACE]
    ball = handles[_BALL]
    goal = 0
    for _ in range(n_substeps):
        for i in range(_N):
            _set_velocity(handles[1 + i], velocities[2 * i], velocities[2 * i + 1])
        _space_step(space, dt)
        count = ticks[0] + 1
        ticks[0] = count
        x, y = _get_position(ball)
        if goal == 0 and -gy < y < gy and (x > gx or x < -gx):
            goal = 1 if x > 0 else -1
            time = count * dt
            for i in range(_N):
                px, py = _get_position(handles[1 + i])
                goal_out[2 * i] = px
                goal_out[2 * i + 1] = py
                goal_out[14 + i] = 0.0 if in_contact[i] else time - last_touch[i]
            goal_out[12] = x
            goal_out[13] = y
            _set_position(ball, 0.0, 0.0)
            _reindex(space, ball)
            _set_velocity(ball, 0.0, 0.0)
    return goal


@_jit
def substeps(
    handles: np.ndarray, velocities: np.ndarray, n_substeps: int, dt: float, gx: float,
    gy: float, ticks: np.ndarray, last_touch: np.ndarray, in_contact: np.ndarray,
    goal_out: np.ndarray,
) -> int:
    """One control step of the physics: robot velocities written before every substep.

    Returns the goal (``+1``, ``-1`` or 0); on a goal ``goal_out`` holds the robot positions
    (12), the ball position (2) and the touch times (6) when the ball crossed the line.
    """
    return _run_substeps(handles, velocities, n_substeps, dt, gx, gy, ticks, last_touch,
                         in_contact, goal_out)
