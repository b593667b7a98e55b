"""Absorbing end: a damping zone (sponge layer) on the liquid's velocity after the pressure
correction (motion.DampingZone).

    u_i <- u_i / (1 + c dt s_i^2),   s_i = clamp((x_i - x_start) / (x_end - x_start), 0, 1)

the implicit (never sign-reversing) form of du/dt = -c s^2 u, i.e. of u *= 1 - c dt s^2 (the
relaxation zones of Mayer et al. 1998 and the sponge layers of Israeli & Orszag 1981 use the same
smooth growth from 0 at the zone's start, so the incident wave meets no sudden change of
medium and is damped before it reaches the end wall and after it comes back from it).
Thread i = fluid particle i; particles outside the zone are left bit for bit as they were.

Only the liquid is damped. The zone is there to absorb the liquid's waves (their orbital
velocities) before they reflect; a gas above them carries no wave to absorb, and a sponge on it
would hold the air in the zone still against the moving surface below it, an interfacial drag
the scene did not ask for (and, in a closed tank, a momentum sink the pressure equation has to
fight). So in a scene that paints a gas (``liquid_only``) gas particles are skipped, left bit
for bit; a scene without a gas keeps the kernel without the phase test.
"""

import functools

import warp as wp

from .common import vec_type
from .multiphase import LIQUID


@functools.lru_cache(maxsize=None)
def make_damping_kernel(scalar, liquid_only: bool = False):
    vec = vec_type(scalar)

    @wp.func
    def damped(x: vec, v: vec, x_start: scalar, inv_length: scalar, coefficient: scalar,
               dt: scalar) -> vec:
        """v after one step in the zone (unchanged before its start)."""
        s = (x[0] - x_start) * inv_length
        if s > scalar(0.0):
            s = wp.min(s, scalar(1.0))
            return v / (scalar(1.0) + coefficient * dt * s * s)
        return v

    if liquid_only:
        @wp.kernel(module="unique")
        def damp_liquid_velocity(x: wp.array(dtype=vec), phase: wp.array(dtype=wp.int32),
                                 kind: wp.array(dtype=wp.int32), x_start: scalar,
                                 inv_length: scalar, coefficient: scalar,
                                 step: wp.array(dtype=wp.float64), v: wp.array(dtype=vec)):
            i = wp.tid()
            if kind[phase[i]] != LIQUID:
                return
            v[i] = damped(x[i], v[i], x_start, inv_length, coefficient, scalar(step[0]))

        return damp_liquid_velocity

    @wp.kernel(module="unique")
    def damp_velocity(x: wp.array(dtype=vec), x_start: scalar, inv_length: scalar,
                      coefficient: scalar, step: wp.array(dtype=wp.float64),
                      v: wp.array(dtype=vec)):
        i = wp.tid()
        v[i] = damped(x[i], v[i], x_start, inv_length, coefficient, scalar(step[0]))

    return damp_velocity
