"""Diagnostics of a step, packed into one float64 array: the step's only read-back.

``diagnostics`` (thread i = fluid particle i): max |u|^2, the count of particles with a
non-finite position or velocity, the count of those outside the domain box, and the total energy

    E = sum_i m_i (|u_i|^2 / 2 - g . (x_i - x_ref)),   m_i = rho_i l0^d,

kinetic plus potential, with x_ref the tank's lower corner (so E > 0 for liquid above the floor
under the default gravity; in 2D per unit thickness). The energy guard (guards.py) compares it
with its value at the start of the run.
``report`` packs these with the step's dt, the free-surface count, the PPE's row overflow,
iteration count and residual, and the containment corrections (layout: the REPORT_* indices), and
keeps |u|max on the device for the next step's time-step controller (time_step.py).

On CUDA ``block_reduced=True`` gives the same sums reduced per block of ``BLOCK`` threads first
(``wp.tile_sum`` / ``wp.tile_max``) and then added atomically, one add per block instead of one
per particle: a million float64 atomic adds on one address serialise (3.6 ms of a 63 ms step at
1e6 particles on an H100, docs/performance.md). The CPU keeps the per-particle kernel (its
sequential sum, so CPU results stay bitwise as before); either way the float sums are the same
up to their summation order.
"""

import functools

import warp as wp

from .common import vec_type

# layout of the float64 step report
REPORT_SPEED2 = 0  # max |u|^2 over fluid particles
REPORT_NONFINITE = 1  # fluid particles with a non-finite position or velocity
REPORT_ESCAPED = 2  # fluid particles outside the domain box
REPORT_DT = 3  # s, the step's dt (from the controller)
REPORT_FREE_SURFACE = 4  # pressure particles flagged free surface
REPORT_OVERFLOW = 5  # longest PPE row if some row exceeded the capacity, else 0
REPORT_ITERATIONS = 6  # PPE iterations (device-side CG)
REPORT_RNORM2 = 7  # ||r||^2 of the device-side CG
REPORT_ATOL2 = 8  # (tol ||b||)^2 of the device-side CG
REPORT_CONTAINED = 9  # fluid particles put back inside the tank by the containment stage
REPORT_ENERGY = 10  # J (J/m in 2D), total kinetic + potential energy of the fluid
REPORT_KINETIC = 11  # J (J/m in 2D), kinetic energy of the fluid
REPORT_OVER_RIM = 12  # of REPORT_CONTAINED, those above an open tank's rim (spray, no wall there)
REPORT_SIZE = 13  # the scene's device probes follow (kernels/probes.py)
BLOCK = 256  # threads per block of the block-reduced kernel


@functools.lru_cache(maxsize=None)
def make_diagnostics_kernels(scalar, block_reduced: bool = False):
    vec = vec_type(scalar)
    block = BLOCK

    @wp.func
    def energies(xi: vec, s2: scalar, mass: wp.float64, gravity: wp.vec3d,
                 x_ref: wp.vec3d) -> wp.vec2d:
        """(total, kinetic) energy of one particle of ``mass`` at xi with |u|^2 = s2."""
        xd = wp.vec3d(wp.float64(xi[0]), wp.float64(xi[1]), wp.float64(xi[2]))
        kinetic = mass * wp.float64(0.5) * wp.float64(s2)
        return wp.vec2d(kinetic - mass * wp.dot(gravity, xd - x_ref), kinetic)

    @wp.func
    def outside_box(xi: vec, lower: vec, upper: vec) -> bool:
        outside = False
        for a in range(3):
            if xi[a] < lower[a] or xi[a] > upper[a]:
                outside = True
        return outside

    @wp.kernel(module="unique")
    def diagnostics(x: wp.array(dtype=vec), v: wp.array(dtype=vec), lower: vec, upper: vec,
                    phase: wp.array(dtype=wp.int32), phase_density: wp.array(dtype=scalar),
                    volume: wp.float64, gravity: wp.vec3d, x_ref: wp.vec3d,
                    out_speed2: wp.array(dtype=scalar),
                    out_counts: wp.array(dtype=int),  # [non-finite, escaped]
                    out_energy: wp.array(dtype=wp.float64)):  # [total, kinetic]
        i = wp.tid()
        xi = x[i]
        vi = v[i]
        s2 = wp.dot(vi, vi)
        finite = wp.isfinite(s2) and wp.isfinite(wp.dot(xi, xi))
        if not finite:
            wp.atomic_add(out_counts, 0, 1)
            return
        wp.atomic_max(out_speed2, 0, s2)
        e = energies(xi, s2, wp.float64(phase_density[phase[i]]) * volume, gravity, x_ref)
        wp.atomic_add(out_energy, 0, e[0])
        wp.atomic_add(out_energy, 1, e[1])
        if outside_box(xi, lower, upper):
            wp.atomic_add(out_counts, 1, 1)

    @wp.kernel(module="unique")
    def diagnostics_blocks(x: wp.array(dtype=vec), v: wp.array(dtype=vec), lower: vec,
                           upper: vec, phase: wp.array(dtype=wp.int32),
                           phase_density: wp.array(dtype=scalar), volume: wp.float64,
                           gravity: wp.vec3d, x_ref: wp.vec3d, n: int,
                           out_speed2: wp.array(dtype=scalar),
                           out_counts: wp.array(dtype=int),  # [non-finite, escaped]
                           out_energy: wp.array(dtype=wp.float64)):  # [total, kinetic]
        # launched over n rounded up to BLOCK: every thread reaches the tile operations
        i = wp.tid()
        s2 = scalar(0.0)
        total = wp.float64(0.0)
        kinetic = wp.float64(0.0)
        if i < n:
            xi = x[i]
            vi = v[i]
            si = wp.dot(vi, vi)
            if wp.isfinite(si) and wp.isfinite(wp.dot(xi, xi)):
                s2 = si
                e = energies(xi, si, wp.float64(phase_density[phase[i]]) * volume, gravity,
                             x_ref)
                total = e[0]
                kinetic = e[1]
                if outside_box(xi, lower, upper):
                    wp.atomic_add(out_counts, 1, 1)
            else:
                wp.atomic_add(out_counts, 0, 1)
        block_s2 = wp.tile_max(wp.tile(s2))
        block_total = wp.tile_sum(wp.tile(total))
        block_kinetic = wp.tile_sum(wp.tile(kinetic))
        if i % block == 0:  # thread 0 reads the reductions (shared-memory tiles in Warp 1.19)
            wp.atomic_max(out_speed2, 0, block_s2[0])
            wp.atomic_add(out_energy, 0, block_total[0])
            wp.atomic_add(out_energy, 1, block_kinetic[0])

    @wp.kernel(module="unique")
    def report(speed2: wp.array(dtype=scalar), counts: wp.array(dtype=int),
               step: wp.array(dtype=wp.float64), free_surface_count: wp.array(dtype=int),
               overflow: wp.array(dtype=int), cg_iterations: wp.array(dtype=int),
               cg_rnorm2: wp.array(dtype=scalar), cg_atol2: wp.array(dtype=scalar),
               contained: wp.array(dtype=int), energy: wp.array(dtype=wp.float64),
               last_speed: wp.array(dtype=wp.float64), out: wp.array(dtype=wp.float64)):
        s2 = wp.float64(speed2[0])
        out[REPORT_SPEED2] = s2
        out[REPORT_NONFINITE] = wp.float64(counts[0])
        out[REPORT_ESCAPED] = wp.float64(counts[1])
        out[REPORT_DT] = step[0]
        out[REPORT_FREE_SURFACE] = wp.float64(free_surface_count[0])
        out[REPORT_OVERFLOW] = wp.float64(overflow[0])
        out[REPORT_ITERATIONS] = wp.float64(cg_iterations[0])
        out[REPORT_RNORM2] = wp.float64(cg_rnorm2[0])
        out[REPORT_ATOL2] = wp.float64(cg_atol2[0])
        out[REPORT_CONTAINED] = wp.float64(contained[0])
        out[REPORT_OVER_RIM] = wp.float64(contained[1])
        out[REPORT_ENERGY] = energy[0]
        out[REPORT_KINETIC] = energy[1]
        last_speed[0] = wp.sqrt(wp.max(s2, wp.float64(0.0)))

    return (diagnostics_blocks if block_reduced else diagnostics), report
