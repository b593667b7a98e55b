"""Tank containment: a counted last line of defence against wall penetration (docs/method.md
section 6).

Walls hold the liquid through the pressure of their wall-layer particles. That fails when a wall
particle next to a thin, fast film is flagged free surface (p = 0) while the fluid particle
beside it is pushed towards it: the fluid particle then enters the dummy layers, which carry no
pressure, and falls through the wall (seen in the 3D dam break at t = 0.53 s).

This stage keeps every fluid particle centre inside the tank's inner faces (the open top
excepted): a centre found beyond a face is put back on it and its normal velocity reflected with
the collision model's restitution coefficient e,

    x_a <- clamp(x_a, lower_a, upper_a),   u_a <- -e u_a if it points outwards,

and every correction is counted (``corrections[0]``) and reported by the run summary, so a run
that leans on it says so. Above the rim of an open tank there is no wall: the faces continue
upwards as the sides of the domain's headroom, and a spray particle that crosses one there is put
back as well, but counted apart too (``corrections[1]``), since it says that the flow would
overtop the tank (which the model does not follow), not that a wall let the liquid through.
"""

import functools

import warp as wp

from .common import vec_type


@functools.lru_cache(maxsize=None)
def make_containment_kernel(scalar):
    vec = vec_type(scalar)

    @wp.kernel(module="unique")
    def contain_in_tank(
        x: wp.array(dtype=vec),
        v: wp.array(dtype=vec),
        lower: vec,  # inner faces of the walls, m
        upper: vec,
        closed_axes: int,  # axes 0 .. closed_axes-1 have walls on both sides; the last has a floor
        open_axis: int,  # the open top's axis (upper[open_axis] is the rim), -1 in a closed tank
        restitution: scalar,
        corrections: wp.array(dtype=int),
    ):
        i = wp.tid()
        xi = x[i]
        vi = v[i]
        over_rim = False
        if open_axis >= 0:
            over_rim = xi[open_axis] > upper[open_axis]
        hit = False
        for a in range(3):
            if a <= closed_axes:
                if xi[a] < lower[a]:
                    xi[a] = lower[a]
                    if vi[a] < scalar(0.0):
                        vi[a] = -restitution * vi[a]
                    hit = True
            if a < closed_axes:
                if xi[a] > upper[a]:
                    xi[a] = upper[a]
                    if vi[a] > scalar(0.0):
                        vi[a] = -restitution * vi[a]
                    hit = True
        if hit:
            x[i] = xi
            v[i] = vi
            wp.atomic_add(corrections, 0, 1)
            if over_rim:
                wp.atomic_add(corrections, 1, 1)

    return contain_in_tank
