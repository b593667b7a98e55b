"""Still water in a tank: hydrostatic pressure p = rho g (H - z) (method.md section 6).

Water of depth H = 0.3 m in a tank 0.3 m long (and 0.1 m thick in 3D) is left to settle. The
floor's wall particles sit one half spacing below the floor, and the effective free surface one
half spacing below the top particle layer's edge, so the floor pressure to compare with is
rho g H.

    python -m mpmps_warp scenarios/hydrostatic.py --dim 2
"""

from mpmps_warp import FluidBlock, Numerics, Phase, Scene, Tank

DEPTH = 0.3  # m
LENGTH = 0.3  # m
THICKNESS = 0.1  # m, 3D only


def scene(dim: int = 2) -> Scene:
    if dim == 3:
        block = FluidBlock("water", (0.0, 0.0, 0.0), (LENGTH, THICKNESS, DEPTH))
        tank = Tank((0.0, 0.0, 0.0), (LENGTH, THICKNESS, DEPTH + 0.1))
    else:
        block = FluidBlock("water", (0.0, 0.0), (LENGTH, DEPTH))
        tank = Tank((0.0, 0.0), (LENGTH, DEPTH + 0.1))
    return Scene(
        name=f"hydrostatic-{dim}d",
        dim=dim,
        phases=[Phase("water", "liquid", density=1000.0, kinematic_viscosity=1.0e-6),
                Phase("wall", "solid", density=1000.0)],
        blocks=[block],
        tank=tank,
        t_end=1.0,
        numerics=Numerics(l0=0.01),
        description="Still water settling in a tank",
        reference="hydrostatic pressure rho g (H - z)",
    )
