"""Still water under air in a closed tank: the two-layer hydrostatic column (method.md section 5).

Water h_w = 0.2 m deep under h_a = 0.2 m of air in a closed tank 0.3 m long (0.1 m thick in 3D).
The pressure level of the closed domain is pinned (p = 0) at the highest air particle, so the
floor pressure to compare with is rho_w g h_w + rho_a g (h_a - l0/2).

    python -m mpmps_warp scenarios/still_water_air.py --dim 2
"""

from mpmps_warp import AIR_COMPRESSIBILITY, FluidBlock, Numerics, Phase, PressureSensor, Scene, Tank

WATER, AIR = 0.2, 0.2  # m, layer depths
LENGTH, THICKNESS = 0.3, 0.1  # m


def scene(dim: int = 2) -> Scene:
    side = (THICKNESS,) if dim == 3 else ()
    zero = (0.0,) * (dim - 1)
    middle = (LENGTH / 2,) + ((THICKNESS / 2,) if dim == 3 else ())
    return Scene(
        name=f"still-water-air-{dim}d",
        dim=dim,
        phases=[Phase("water", "liquid", density=1000.0, kinematic_viscosity=1.0e-6),
                Phase("air", "gas", density=1.2, kinematic_viscosity=1.5e-5,
                      compressibility=AIR_COMPRESSIBILITY),
                Phase("wall", "solid", density=1000.0)],
        blocks=[FluidBlock("water", zero + (0.0,), (LENGTH,) + side + (WATER,)),
                FluidBlock("air", zero + (WATER,), (LENGTH,) + side + (WATER + AIR,))],
        tank=Tank(zero + (0.0,), (LENGTH,) + side + (WATER + AIR,), open_top=False),
        t_end=1.0,
        # 3D: the walls' collision distance 0.9 l0 takes the containment corrections of the
        # interface at the side walls from 1,526 to 16 in 1 s, floor and currents unchanged
        # (docs/validation.md, "Still water under air"); 2D has none with 0.5 l0
        # the fluids fill the closed tank: no particle is a free surface but the pressure pin
        # (the density test flagged 30-50 (2D) and 60-100 (3D) particles per step as Dirichlet
        # holes, air sagging from the lid and later water: floor std 7 % -> 0.85 % in 2D, 1.7 % ->
        # 0.2 % in 3D at l0 = 0.02 m;
        # docs/validation.md, "Still water under air")
        numerics=Numerics(l0=0.01, wall_collision_distance=0.9 if dim == 3 else None,
                          free_surface="none"),
        probes=[PressureSensor("floor", middle + (0.0,))],
        description="Still water under air in a closed tank",
        reference="two-layer hydrostatic pressure rho_w g h_w + rho_a g h_a",
    )
