"""Warp kernels of one semi-implicit MPS step (method.md sections 3-4).

Particles are ordered ``[fluid | wall | dummy]`` (see geometry.py): ``i < n_fluid`` is fluid,
``i < n_pressure = n_fluid + n_wall`` takes part in the pressure Poisson equation (PPE).
Neighbours come from a ``wp.HashGrid`` whose cell is the largest effective radius.

Operators (d = space dimension, w = weight function, n0/lambda of the operator's radius):

- number density      n_i = sum_{j != i} w(r_ij)                                  (method.md 3)
- gradient            <grad p>_i = d/n0 sum_j (p_j - p_min,i) r_ij / |r_ij|^2 w(r_ij)
- Laplacian           <lap u>_i  = 2d/(lambda n0) sum_j (u_j - u_i) w(r_ij)
- explicit step       u* = u + dt (nu lap u + g);  x* = x + dt u*                   (Eq. 12, 13)
- free surface        n*_i < beta n0                                                (Eq. 19)
- PPE                 -lap p_i + rho kappa / dt^2 p_i = rho / dt^2 (n*_i - n0) / n0 (Eq. 11)
                      or the mixed source of Tanaka & Masunaga (2010):
                      ... = gamma rho / dt^2 (n*_i - n0) / n0 - rho / dt <div u*>_i,
                      <div u>_i = d/n0 sum_j (u_j - u_i).r_ij / |r_ij|^2 w(r_ij)
- correction          u' = -dt/rho <grad p>;  u = u* + u';  x = x* + dt u'           (Eq. 16, 17)
- collision           Koshizuka, Tamako & Oka 1998: pairs closer than alpha l0 that approach
                      exchange the normal relative momentum with restitution e.

All kernels are generated per (weight function, precision) and cached; each is its own Warp
module, so a stage that a scene switches off is never compiled or launched.

Every per-particle operator is written once, as a ``wp.func`` of the particle index ``i``, and
launched through two kinds of kernel:

- the plain kernels (``number_density``, ``assemble_ppe``, ``clamp_negative``, ``diagnostics``):
  thread ``tid`` handles particle ``i = tid``, scalars such as ``dt`` are launch arguments; used
  by the synchronous PPE assembly, tests and callers that launch one operator on its own.
- the stepper's kernels (``*_cells``): launched over all points of the hash grid, thread ``tid``
  handles the ``tid``-th point in cell order (``wp.hash_grid_point_id``) and returns at once if
  that particle is not one of the first ``count``. Neighbouring threads then walk the same cells,
  which keeps a GPU warp's memory reads together (Warp's SPH example does the same). ``dt`` and
  ``1/dt^2`` are read from a device array ``params`` that the ``controller`` kernel fills, so a
  whole step can be captured in a CUDA graph and replayed with a new time step.

Both kinds call the same ``wp.func`` per particle, so they give bitwise the same numbers.
"""


import functools
from types import SimpleNamespace

import warp as wp

from .weights import make_weight

# layout of the float64 step report (one read-back per step, see stepper.py)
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
REPORT_SIZE = 10


@functools.lru_cache(maxsize=None)
def make_kernels(kernel_name: str, scalar) -> SimpleNamespace:
    vec = wp.types.vector(3, scalar)
    weight = make_weight(kernel_name, scalar)
    zero = scalar(0.0)
    one = scalar(1.0)

    @wp.func
    def grid_point(p: vec) -> wp.vec3:
        return wp.vec3(wp.float32(p[0]), wp.float32(p[1]), wp.float32(p[2]))

    @wp.func
    def cell_ordered(grid: wp.uint64, tid: int, count: int) -> int:
        """The particle the tid-th thread handles (cell order), or -1 if it is not one of the first count."""
        i = wp.hash_grid_point_id(grid, tid)
        if i >= count:
            i = -1
        return i

    @wp.func
    def row_base(i: int, row_capacity: int, sliced: int) -> int:
        """Slot of row i's first entry: padded CSR (row-major, stride 1) or, if sliced, SELL-32
        (32 consecutive rows interleaved column by column, stride 32; see solvers/ppe.py)."""
        if sliced != 0:
            return (i >> 5) * (row_capacity * 32) + (i & 31)
        return i * row_capacity

    @wp.kernel(module="unique")
    def to_grid_points(x: wp.array(dtype=vec), out: wp.array(dtype=wp.vec3)):
        i = wp.tid()
        out[i] = grid_point(x[i])

    # ---- per-particle operators ------------------------------------------------------------------
    @wp.func
    def number_density_row(grid: wp.uint64, x: wp.array(dtype=vec), re: scalar, threshold: scalar,
                           i: int, n: wp.array(dtype=scalar),
                           free_surface: wp.array(dtype=wp.int32)) -> wp.int32:
        xi = x[i]
        s = zero
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j != i:
                s += weight(wp.length(x[j] - xi), re)
        n[i] = s
        flag = wp.int32(0)
        if s < threshold:
            flag = wp.int32(1)
        free_surface[i] = flag
        return flag

    @wp.func
    def explicit_viscosity_gravity_row(grid: wp.uint64, x: wp.array(dtype=vec), v: wp.array(dtype=vec),
                                       phase: wp.array(dtype=wp.int32),
                                       phase_viscosity: wp.array(dtype=scalar), re: scalar,
                                       lap_coef: scalar, gravity: vec, dt: scalar, i: int,
                                       x_out: wp.array(dtype=vec), v_out: wp.array(dtype=vec)):
        xi = x[i]
        vi = v[i]
        lap = vec()
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j != i:
                lap += (v[j] - vi) * weight(wp.length(x[j] - xi), re)
        nu = phase_viscosity[phase[i]]
        vs = vi + dt * (nu * lap_coef * lap + gravity)
        v_out[i] = vs
        x_out[i] = xi + dt * vs

    @wp.func
    def collision_row(grid: wp.uint64, x: wp.array(dtype=vec), v: wp.array(dtype=vec),
                      phase: wp.array(dtype=wp.int32), phase_density: wp.array(dtype=scalar),
                      distance: scalar, restitution: scalar, dt: scalar, i: int,
                      x_out: wp.array(dtype=vec), v_out: wp.array(dtype=vec)):
        xi = x[i]
        vi = v[i]
        mi = phase_density[phase[i]]
        dv = vec()
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(distance))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j != i:
                rij = x[j] - xi
                r = wp.length(rij)
                if r < distance and r > zero:
                    e = rij / r
                    approach = wp.dot(vi - v[j], e)
                    if approach > zero:
                        mj = phase_density[phase[j]]
                        dv -= e * (approach * mj / (mi + mj) * (one + restitution))
        v_out[i] = vi + dv
        x_out[i] = xi + dt * dv

    @wp.func
    def assemble_row(grid: wp.uint64, x: wp.array(dtype=vec), v: wp.array(dtype=vec),
                     n: wp.array(dtype=scalar), free_surface: wp.array(dtype=wp.int32),
                     rho: wp.array(dtype=scalar), n_pressure: int, re: scalar, lap_coef: scalar,
                     n0: scalar, inv_dt2: scalar, compressibility: scalar, density_weight: scalar,
                     divergence_weight: scalar, re_div: scalar, div_coef: scalar, row_capacity: int,
                     i: int, base: int, stride: int, columns: wp.array(dtype=int),
                     values: wp.array(dtype=scalar), row_counts: wp.array(dtype=int),
                     rhs: wp.array(dtype=scalar)) -> int:
        """Row i of A p = b, its k-th entry at ``base + k stride``; returns the row's length before
        truncation to the capacity (see assemble_ppe)."""
        if free_surface[i] != 0:
            columns[base] = i
            values[base] = one
            row_counts[i] = 1
            rhs[i] = zero
            return 1
        xi = x[i]
        vi = v[i]
        diag = rho[i] * compressibility * inv_dt2
        count = int(1)
        div = zero
        # the divergence may use a larger radius than the Laplacian: search the larger one
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(wp.max(re, re_div)))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j == i:
                continue
            rij = x[j] - xi
            r = wp.length(rij)
            if divergence_weight != zero:
                wd = weight(r, re_div)
                if wd > zero and r > zero:
                    div += wp.dot(v[j] - vi, rij) * wd / (r * r)
            if j < n_pressure:
                w = weight(r, re)
                if w > zero:
                    a = lap_coef * w
                    diag += a
                    if free_surface[j] == 0:
                        if count < row_capacity:
                            columns[base + count * stride] = j
                            values[base + count * stride] = -a
                        count += 1
        columns[base] = i
        values[base] = diag
        row_counts[i] = wp.min(count, row_capacity)
        dt_inv = wp.sqrt(inv_dt2)
        rhs[i] = rho[i] * (density_weight * inv_dt2 * (n[i] - n0) / n0
                           - divergence_weight * dt_inv * div_coef * div)
        return count

    @wp.func
    def pressure_correction_row(grid: wp.uint64, x: wp.array(dtype=vec), v: wp.array(dtype=vec),
                                p: wp.array(dtype=scalar), phase: wp.array(dtype=wp.int32),
                                phase_density: wp.array(dtype=scalar), n_pressure: int, re: scalar,
                                grad_coef: scalar, dt: scalar, i: int, x_out: wp.array(dtype=vec),
                                v_out: wp.array(dtype=vec)):
        xi = x[i]
        pmin = p[i]
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j < n_pressure:
                if wp.length(x[j] - xi) < re:
                    pmin = wp.min(pmin, p[j])
        grad = vec()
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        while wp.hash_grid_query_next(query, j):
            if j != i and j < n_pressure:
                rij = x[j] - xi
                r2 = wp.dot(rij, rij)
                w = weight(wp.sqrt(r2), re)
                if w > zero and r2 > zero:
                    grad += rij * ((p[j] - pmin) * w / r2)
        du = grad * (-dt * grad_coef / phase_density[phase[i]])
        v_out[i] = v[i] + du
        x_out[i] = xi + dt * du

    # ---- plain kernels: thread tid handles particle tid --------------------------------------------
    @wp.kernel(module="unique")
    def number_density(
        grid: wp.uint64,
        x: wp.array(dtype=vec),
        re: scalar,
        threshold: scalar,  # beta n0
        n: wp.array(dtype=scalar),
        free_surface: wp.array(dtype=wp.int32),
    ):
        """n_i and the free-surface flag n_i < beta n0, for the first len(n) particles."""
        i = wp.tid()
        number_density_row(grid, x, re, threshold, i, n, free_surface)

    @wp.kernel(module="unique")
    def assemble_ppe(
        grid: wp.uint64,
        x: wp.array(dtype=vec),
        v: wp.array(dtype=vec),
        n: wp.array(dtype=scalar),
        free_surface: wp.array(dtype=wp.int32),
        rho: wp.array(dtype=scalar),  # PPE density of each pressure particle
        n_pressure: int,
        re: scalar,
        lap_coef: scalar,
        n0: scalar,
        inv_dt2: scalar,
        compressibility: scalar,
        density_weight: scalar,  # gamma: 1 for the paper's source, ~0.01 in the mixed source
        divergence_weight: scalar,  # 0 for the paper's source, 1 in the mixed source
        re_div: scalar,
        div_coef: scalar,  # d / n0 of the divergence (gradient radius)
        row_capacity: int,
        columns: wp.array(dtype=int),
        values: wp.array(dtype=scalar),
        row_counts: wp.array(dtype=int),
        rhs: wp.array(dtype=scalar),
        max_row_count: wp.array(dtype=int),
        sliced: int,  # 0: padded CSR, 1: SELL-32 layout
    ):
        """One row of A p = b per pressure particle, in a padded CSR of fixed row capacity.

        The source is density_weight * rho/dt^2 (n* - n0)/n0 - divergence_weight * rho/dt div u*.

        Free-surface rows are Dirichlet (p = 0): A_ii = 1, b_i = 0. Other rows hold the negated
        MPS Laplacian; columns of free-surface neighbours are dropped (their p is 0).
        Rows whose entries exceed the capacity report it through ``max_row_count``.
        """
        i = wp.tid()
        stride = int(1)
        if sliced != 0:
            stride = 32
        count = assemble_row(grid, x, v, n, free_surface, rho, n_pressure, re, lap_coef, n0, inv_dt2,
                             compressibility, density_weight, divergence_weight, re_div, div_coef,
                             row_capacity, i, row_base(i, row_capacity, sliced), stride, columns,
                             values, row_counts, rhs)
        if free_surface[i] == 0:
            wp.atomic_max(max_row_count, 0, count)

    @wp.kernel(module="unique")
    def clamp_negative(p: wp.array(dtype=scalar)):
        i = wp.tid()
        p[i] = wp.max(p[i], zero)

    @wp.kernel(module="unique")
    def diagnostics(
        x: wp.array(dtype=vec),
        v: wp.array(dtype=vec),
        lower: vec,
        upper: vec,
        out_speed2: wp.array(dtype=scalar),
        out_counts: wp.array(dtype=int),  # [non-finite, escaped]
    ):
        """Max |u|^2, count of non-finite and of escaped fluid particles."""
        i = wp.tid()
        xi = x[i]
        vi = v[i]
        s2 = wp.dot(vi, vi)
        finite = wp.isfinite(s2) and wp.isfinite(wp.dot(xi, xi))
        if not finite:
            wp.atomic_add(out_counts, 0, 1)
            return
        wp.atomic_max(out_speed2, 0, s2)
        outside = False
        for a in range(3):
            if xi[a] < lower[a] or xi[a] > upper[a]:
                outside = True
        if outside:
            wp.atomic_add(out_counts, 1, 1)

    # ---- the stepper's kernels: cell-ordered threads, dt from the device --------------------------
    @wp.kernel(module="unique")
    def controller(
        last_speed: wp.array(dtype=wp.float64),  # m/s, |u|max after the previous step
        dt_fixed: wp.float64,  # s, > 0: fixed time step
        dt_cap: wp.float64,  # s, min(dt_max, viscous limit)
        courant_l0: wp.float64,  # m, C l0
        params: wp.array(dtype=wp.float64),  # out: [dt, 1/dt^2]
    ):
        """Courant time-step control on the device: dt = min(dt_cap, C l0 / |u|max), in float64
        with the same operations as Simulation.choose_dt, so host and device agree bitwise."""
        dt = dt_fixed
        if dt_fixed <= wp.float64(0.0):
            dt = dt_cap
            s = last_speed[0]
            if s > wp.float64(0.0):
                dt = wp.min(dt, courant_l0 / s)
        params[0] = dt
        params[1] = wp.float64(1.0) / (dt * dt)

    @wp.kernel(module="unique")
    def explicit_viscosity_gravity_cells(
        grid: wp.uint64, count: int, x: wp.array(dtype=vec), v: wp.array(dtype=vec),
        phase: wp.array(dtype=wp.int32), phase_viscosity: wp.array(dtype=scalar), re: scalar,
        lap_coef: scalar, gravity: vec, params: wp.array(dtype=wp.float64),
        x_out: wp.array(dtype=vec), v_out: wp.array(dtype=vec),
    ):
        i = cell_ordered(grid, wp.tid(), count)
        if i < 0:
            return
        explicit_viscosity_gravity_row(grid, x, v, phase, phase_viscosity, re, lap_coef, gravity,
                                       scalar(params[0]), i, x_out, v_out)

    @wp.kernel(module="unique")
    def explicit_gravity_params(
        x: wp.array(dtype=vec), v: wp.array(dtype=vec), gravity: vec,
        params: wp.array(dtype=wp.float64), x_out: wp.array(dtype=vec), v_out: wp.array(dtype=vec),
    ):
        i = wp.tid()
        dt = scalar(params[0])
        vs = v[i] + dt * gravity
        v_out[i] = vs
        x_out[i] = x[i] + dt * vs

    @wp.kernel(module="unique")
    def collision_cells(
        grid: wp.uint64, count: int, x: wp.array(dtype=vec), v: wp.array(dtype=vec),
        phase: wp.array(dtype=wp.int32), phase_density: wp.array(dtype=scalar), distance: scalar,
        restitution: scalar, params: wp.array(dtype=wp.float64), x_out: wp.array(dtype=vec),
        v_out: wp.array(dtype=vec),
    ):
        i = cell_ordered(grid, wp.tid(), count)
        if i < 0:
            return
        collision_row(grid, x, v, phase, phase_density, distance, restitution, scalar(params[0]), i,
                      x_out, v_out)

    @wp.kernel(module="unique")
    def number_density_cells(
        grid: wp.uint64, count: int, x: wp.array(dtype=vec), re: scalar, threshold: scalar,
        n: wp.array(dtype=scalar), free_surface: wp.array(dtype=wp.int32),
        free_surface_count: wp.array(dtype=int),
    ):
        i = cell_ordered(grid, wp.tid(), count)
        if i < 0:
            return
        if number_density_row(grid, x, re, threshold, i, n, free_surface) != 0:
            wp.atomic_add(free_surface_count, 0, 1)

    @wp.kernel(module="unique")
    def assemble_ppe_cells(
        grid: wp.uint64, x: wp.array(dtype=vec), v: wp.array(dtype=vec), n: wp.array(dtype=scalar),
        free_surface: wp.array(dtype=wp.int32), rho: wp.array(dtype=scalar), n_pressure: int,
        re: scalar, lap_coef: scalar, n0: scalar, params: wp.array(dtype=wp.float64),
        compressibility: scalar, density_weight: scalar, divergence_weight: scalar, re_div: scalar,
        div_coef: scalar, row_capacity: int, sliced: int, cell_order: int,
        columns: wp.array(dtype=int), values: wp.array(dtype=scalar),
        row_counts: wp.array(dtype=int), rhs: wp.array(dtype=scalar),
        inv_diag: wp.array(dtype=scalar), overflow: wp.array(dtype=int),
    ):
        """assemble_ppe, plus the Jacobi preconditioner 1/A_ii; only an overflowing row touches
        the ``overflow`` counter (no atomic per row). With ``cell_order`` the threads take the
        grid's points in cell order (launch over all points), else thread i builds row i (launch
        over the rows: a warp then writes one SELL slice, 32 consecutive addresses per slot)."""
        i = wp.tid()
        if cell_order != 0:
            i = cell_ordered(grid, i, n_pressure)
            if i < 0:
                return
        base = row_base(i, row_capacity, sliced)
        stride = int(1)
        if sliced != 0:
            stride = 32
        count = assemble_row(grid, x, v, n, free_surface, rho, n_pressure, re, lap_coef, n0,
                             scalar(params[1]), compressibility, density_weight, divergence_weight,
                             re_div, div_coef, row_capacity, i, base, stride, columns, values,
                             row_counts, rhs)
        inv_diag[i] = one / values[base]
        if count > row_capacity:
            wp.atomic_max(overflow, 0, count)

    @wp.kernel(module="unique")
    def pressure_correction_cells(
        grid: wp.uint64, count: int, x: wp.array(dtype=vec), v: wp.array(dtype=vec),
        p: wp.array(dtype=scalar), phase: wp.array(dtype=wp.int32),
        phase_density: wp.array(dtype=scalar), n_pressure: int, re: scalar, grad_coef: scalar,
        params: wp.array(dtype=wp.float64), x_out: wp.array(dtype=vec), v_out: wp.array(dtype=vec),
    ):
        i = cell_ordered(grid, wp.tid(), count)
        if i < 0:
            return
        pressure_correction_row(grid, x, v, p, phase, phase_density, n_pressure, re, grad_coef,
                                scalar(params[0]), i, x_out, v_out)

    @wp.kernel(module="unique")
    def report(
        speed2: wp.array(dtype=scalar), counts: wp.array(dtype=int),
        params: wp.array(dtype=wp.float64), free_surface_count: wp.array(dtype=int),
        overflow: wp.array(dtype=int), cg_iterations: wp.array(dtype=int),
        cg_rnorm2: wp.array(dtype=scalar), cg_atol2: wp.array(dtype=scalar),
        contained: wp.array(dtype=int),
        last_speed: wp.array(dtype=wp.float64), out: wp.array(dtype=wp.float64),
    ):
        """Pack the step's diagnostics into one float64 array (one read-back) and keep |u|max on
        the device for the next step's controller."""
        s2 = wp.float64(speed2[0])
        out[0] = s2
        out[1] = wp.float64(counts[0])
        out[2] = wp.float64(counts[1])
        out[3] = params[0]
        out[4] = wp.float64(free_surface_count[0])
        out[5] = wp.float64(overflow[0])
        out[6] = wp.float64(cg_iterations[0])
        out[7] = wp.float64(cg_rnorm2[0])
        out[8] = wp.float64(cg_atol2[0])
        out[9] = wp.float64(contained[0])
        last_speed[0] = wp.sqrt(wp.max(s2, wp.float64(0.0)))

    @wp.kernel(module="unique")
    def inverse_diagonal(row_capacity: int, sliced: int, values: wp.array(dtype=scalar),
                         inv_diag: wp.array(dtype=scalar)):
        """1 / A_ii of a padded matrix whose rows start with their diagonal entry."""
        i = wp.tid()
        inv_diag[i] = one / values[row_base(i, row_capacity, sliced)]

    @wp.kernel(module="unique")
    def sell_mv(row_capacity: int, columns: wp.array(dtype=int), values: wp.array(dtype=scalar),
                row_counts: wp.array(dtype=int), x: wp.array(dtype=scalar),
                y: wp.array(dtype=scalar), alpha: scalar, beta: scalar,
                z: wp.array(dtype=scalar)):
        """z = alpha A x + beta y for A in SELL-32: one thread per row; the 32 threads of a warp
        read slot k of 32 consecutive rows from 32 consecutive addresses (coalesced)."""
        i = wp.tid()
        base = row_base(i, row_capacity, 1)
        acc = zero
        for k in range(row_counts[i]):
            slot = base + k * 32
            acc += values[slot] * x[columns[slot]]
        out = alpha * acc
        if beta != zero:
            out += beta * y[i]
        z[i] = out

    # ---- generic operators on arbitrary fields (tests, probes) ---------------------------------
    @wp.kernel(module="unique")
    def field_gradient(
        grid: wp.uint64,
        x: wp.array(dtype=vec),
        phi: wp.array(dtype=scalar),
        re: scalar,
        grad_coef: scalar,
        out: wp.array(dtype=vec),
    ):
        """<grad phi>_i = d/n0 sum_j (phi_j - phi_i) r_ij/|r_ij|^2 w(r_ij) over all particles."""
        i = wp.tid()
        xi = x[i]
        g = vec()
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j != i:
                rij = x[j] - xi
                r2 = wp.dot(rij, rij)
                if r2 > zero:
                    g += rij * ((phi[j] - phi[i]) * weight(wp.sqrt(r2), re) / r2)
        out[i] = g * grad_coef

    @wp.kernel(module="unique")
    def field_laplacian(
        grid: wp.uint64,
        x: wp.array(dtype=vec),
        phi: wp.array(dtype=scalar),
        re: scalar,
        lap_coef: scalar,
        out: wp.array(dtype=scalar),
    ):
        """<lap phi>_i = 2d/(lambda n0) sum_j (phi_j - phi_i) w(r_ij) over all particles."""
        i = wp.tid()
        xi = x[i]
        s = zero
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j != i:
                s += (phi[j] - phi[i]) * weight(wp.length(x[j] - xi), re)
        out[i] = s * lap_coef

    return SimpleNamespace(**{k: v for k, v in locals().items() if isinstance(v, wp.Kernel)},
                           vec=vec, scalar=scalar, row_base_func=row_base)
