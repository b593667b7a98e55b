"""Dam break on a wet bed: the seed paper's case 2 (Fig. 4), compared with Stoker's solution.

The column of the dry-bed case (0.15 m wide, h0 = 0.3 m high, 0.15 m thick in 3D) stands at the
left wall; downstream of the dam (x > 0.15 m) lies a still water layer of depth hr = ratio * h0.
At t = 0 the dam vanishes and a bore runs into the layer. The paper shows two layer depths;
the validation uses hr / h0 = 0.1 (a breaking surge) and 0.45 (an undular bore).

The tank (1.5 m) is longer than the dry-bed basin: Stoker's shallow-water solution (bore at the
constant speed c_m, see tools/_cases.py) holds for an infinitely long channel and reservoir, so the
comparison stops before the bore reaches the far wall (t ~ 0.75 s). A 1D shallow-water solution of
this finite reservoir (0.15 m long) stays within about 1 % of Stoker's bore position until then
(tools/_cases.py: finite_reservoir_front).

    python -m mpmps_warp scenarios/dambreak_wet.py --dim 2
    python tools/validate.py wetbed-2d-0.1 wetbed-2d-0.45
"""

from mpmps_warp import FluidBlock, Numerics, Phase, Scene, Tank

COLUMN_WIDTH = 0.15  # m, the dam sits at x = COLUMN_WIDTH
COLUMN_HEIGHT = 0.30  # m, h0
THICKNESS = 0.15  # m, 3D only
TANK_LENGTH = 1.50  # m
TANK_HEIGHT = 0.45  # m


def scene(dim: int = 2, ratio: float = 0.1, tank_length: float = TANK_LENGTH) -> Scene:
    """``ratio`` = hr / h0, the downstream layer's depth over the column height (0 < ratio < 1)."""
    if not 0.0 < ratio < 1.0:
        raise ValueError(f"ratio = hr/h0 must lie in (0, 1), got {ratio}")
    hr = ratio * COLUMN_HEIGHT
    if dim == 3:
        column = FluidBlock("water", (0.0, 0.0, 0.0), (COLUMN_WIDTH, THICKNESS, COLUMN_HEIGHT))
        layer = FluidBlock("water", (COLUMN_WIDTH, 0.0, 0.0), (tank_length, THICKNESS, hr))
        tank = Tank((0.0, 0.0, 0.0), (tank_length, THICKNESS, TANK_HEIGHT))
    else:
        column = FluidBlock("water", (0.0, 0.0), (COLUMN_WIDTH, COLUMN_HEIGHT))
        layer = FluidBlock("water", (COLUMN_WIDTH, 0.0), (tank_length, hr))
        tank = Tank((0.0, 0.0), (tank_length, TANK_HEIGHT))
    return Scene(
        name=f"dambreak-wet-{dim}d-{ratio:g}",
        dim=dim,
        phases=[Phase("water", "liquid", density=1000.0, kinematic_viscosity=1.0e-6),
                Phase("wall", "solid", density=1000.0)],
        blocks=[column, layer],
        tank=tank,
        t_end=0.8,
        numerics=Numerics(l0=0.01),
        description=f"Dam break on a wet bed, hr/h0 = {ratio:g}, column 0.15 x 0.3 m, "
                    f"tank {tank_length:g} m",
        reference="Fayyaz & Kolahdoozan (seed paper) Fig. 4; Stoker 1957 (wet-bed dam break)",
    )
