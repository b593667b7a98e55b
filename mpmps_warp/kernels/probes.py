"""Device probes of a step: pressure sensors and wave gauges (sensors.py gives their meaning).

``sensor_accumulate`` / ``sensor_finish``: the kernel average of the pressure-carrying particles
(j < n_pressure: liquid and the wall layer) around each sensor's point,

    p_s = sum_j p_j w(|x_j - x_s|; R_s) / sum_j w(|x_j - x_s|; R_s),
    w(r; R) = (1 - r/R)^3 (1 + r/R)^3 for r < R (Shakibaeinia & Jin 2010),

0 where no particle is within R_s. Every pressure particle is tested against every sensor (no
neighbour search: a scene has a few sensors).

``gauge_elevation`` (thread i = fluid particle i, liquid only): for every gauge k whose vertical line passes
within l0 of x_i (horizontal distance, |dx| in 2D, the disc of radius l0 in 3D), an atomic max of
x_i's vertical coordinate + l0/2 into the gauge's slot, which starts at the floor's level.

``binned`` (a scene with ``spray_gap`` gauges): the same pass also puts each particle's top edge
into the gauge's height bins of l0 (an atomic max per bin, from the domain's bottom); then
``gauge_columns``, one thread per such gauge, walks its bins up from the lowest occupied one and
keeps the last occupied bin before an empty stretch longer than the gap (sensors.py).

Both write into the step's report array at ``offset + k``, so the values come back with the
step's one read-back.
"""

import functools

import warp as wp

from .common import vec_type


@functools.lru_cache(maxsize=None)
def make_sensor_kernels(scalar):
    """(accumulate, finish): thread j = pressure particle j adds w p_j and w to each sensor's
    sums (``sums[2k]``, ``sums[2k+1]``); thread k = sensor k divides them into the report."""
    vec = vec_type(scalar)

    @wp.kernel(module="unique")
    def sensor_accumulate(x: wp.array(dtype=vec), p: wp.array(dtype=scalar),
                          points: wp.array(dtype=wp.vec3d), radii: wp.array(dtype=wp.float64),
                          count: int, sums: wp.array(dtype=wp.float64)):
        j = wp.tid()
        xj = x[j]
        xd = wp.vec3d(wp.float64(xj[0]), wp.float64(xj[1]), wp.float64(xj[2]))
        for k in range(count):
            q = wp.length(xd - points[k]) / radii[k]
            if q < wp.float64(1.0):
                a = wp.float64(1.0) - q
                b = wp.float64(1.0) + q
                w = a * a * a * b * b * b
                wp.atomic_add(sums, 2 * k, w * wp.float64(p[j]))
                wp.atomic_add(sums, 2 * k + 1, w)

    @wp.kernel(module="unique")
    def sensor_finish(sums: wp.array(dtype=wp.float64), offset: int,
                      out: wp.array(dtype=wp.float64)):
        k = wp.tid()
        value = wp.float64(0.0)
        if sums[2 * k + 1] > wp.float64(0.0):
            value = sums[2 * k] / sums[2 * k + 1]
        out[offset + k] = value

    return sensor_accumulate, sensor_finish


@functools.lru_cache(maxsize=None)
def make_gauge_kernels(scalar, binned: bool = False):
    """(reset, elevation, columns); with ``binned`` the elevation pass also fills the height
    bins of the spray-gap gauges (one pass over the particles for both readings)."""
    vec = vec_type(scalar)

    @wp.kernel(module="unique")
    def gauge_reset(floor: wp.float64, offset: int, out: wp.array(dtype=wp.float64)):
        out[offset + wp.tid()] = floor

    @wp.kernel(module="unique")
    def gauge_elevation(x: wp.array(dtype=vec), gauges: wp.array(dtype=wp.vec3d), count: int,
                        vertical: int, l0: wp.float64, offset: int,
                        phase: wp.array(dtype=wp.int32), kind: wp.array(dtype=wp.int32),
                        bottom: wp.float64, n_bins: int, bins: wp.array(dtype=wp.float64),
                        out: wp.array(dtype=wp.float64)):
        i = wp.tid()
        if kind[phase[i]] != 0:
            return  # gauges follow the liquid (kind 0), not the gas
        xi = x[i]
        xd = wp.vec3d(wp.float64(xi[0]), wp.float64(xi[1]), wp.float64(xi[2]))
        for k in range(count):
            d = xd - gauges[k]
            d[vertical] = wp.float64(0.0)
            if wp.length(d) <= l0:
                top = xd[vertical] + wp.float64(0.5) * l0
                wp.atomic_max(out, offset + k, top)
                if wp.static(binned):
                    b = wp.clamp(int(wp.floor((xd[vertical] - bottom) / l0)), 0, n_bins - 1)
                    wp.atomic_max(bins, k * n_bins + b, top)

    @wp.kernel(module="unique")
    def gauge_columns(bins: wp.array(dtype=wp.float64), n_bins: int,
                      gaps: wp.array(dtype=wp.float64), empty: wp.float64, offset: int,
                      out: wp.array(dtype=wp.float64)):
        k = wp.tid()
        if gaps[k] <= wp.float64(0.0):
            return  # this gauge reads the highest particle (gauge_elevation)
        top = empty
        run = int(0)
        started = int(0)
        for b in range(n_bins):
            v = bins[k * n_bins + b]
            if v > empty:
                top = v
                started = 1
                run = 0
            elif started != 0:
                run += 1
                if wp.float64(run) > gaps[k]:
                    break
        if started != 0:
            out[offset + k] = top

    return gauge_reset, gauge_elevation, gauge_columns
