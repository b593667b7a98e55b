"""Dam break on a dry bed: the seed paper's case 1 (Fig. 3, Fig. 6, Fig. 9).

A water column 0.15 m wide (x), 0.3 m high and 0.15 m thick (y, 3D only) stands at the left wall
of a basin 0.6 m long; at t = 0 it collapses. l0 = 0.01 m gives 450 liquid particles in the 2D
section and 6,750 in 3D, as in the paper. Same aspect ratio (n^2 = 2) as Koshizuka & Oka (1996)
and Martin & Moyce (1952), whose surge-front data (in ../shared/validation) it is compared with.

    python -m mpmps_warp scenarios/dambreak.py            # 3D
    python -m mpmps_warp scenarios/dambreak.py --dim 2    # 2D section (also scenarios/dambreak_2d.py)

In 3D the walls are wet walls (numerics.wall_boundary = "wet_layer": a wall particle beside
submerged liquid is never Dirichlet) with their own collision distance of 0.9 l0 (numerics.wall_collision_distance),
since 2026-12-22 (issue 9): a film particle over the hollow between four wall particles is 0.87 l0
from the nearest of them when it reaches the tank's face, beyond the fluid pairs' 0.5 l0, so with
the library's defaults the thin films on the floor and the side walls slid past the face and the
containment stage put them back 711 times at l0 = 0.01 m (191 at 0.015 m); with these settings
none does below the walls' top from l0 = 0.015 to 0.005 m, the front is a little closer to Martin &
Moyce (RMS 8.3 % against 8.8 %), the residual height a little further (4.1 against 3.9 %), at the
same cost (docs/validation.md, "The 3D dam break on wet walls"). The 2D section keeps the
library defaults (its film is over a two-particle hollow 0.71 l0 from the wall particles, and its
validated figures are those of docs/validation.md).
"""

from mpmps_warp import FluidBlock, Numerics, Phase, Scene, Tank

COLUMN_WIDTH = 0.15  # m, "a" of Martin & Moyce
COLUMN_HEIGHT = 0.30  # m
THICKNESS = 0.15  # m, 3D only
TANK_LENGTH = 0.60  # m
TANK_HEIGHT = 0.70  # m: the 3D run-up jet on the far wall reaches 0.68 m at l0 = 0.01 m


def scene(dim: int = 3) -> Scene:
    if dim == 3:
        block = FluidBlock("water", (0.0, 0.0, 0.0), (COLUMN_WIDTH, THICKNESS, COLUMN_HEIGHT))
        tank = Tank((0.0, 0.0, 0.0), (TANK_LENGTH, THICKNESS, TANK_HEIGHT))
    else:
        block = FluidBlock("water", (0.0, 0.0), (COLUMN_WIDTH, COLUMN_HEIGHT))
        tank = Tank((0.0, 0.0), (TANK_LENGTH, TANK_HEIGHT))
    return Scene(
        name=f"dambreak-{dim}d",
        dim=dim,
        phases=[Phase("water", "liquid", density=1000.0, kinematic_viscosity=1.0e-6),
                Phase("wall", "solid", density=1000.0)],
        blocks=[block],
        tank=tank,
        t_end=1.0,
        numerics=(Numerics(l0=0.01, wall_boundary="wet_layer", wall_collision_distance=0.9)
                  if dim == 3 else Numerics(l0=0.01)),
        description="Dam break on a dry bed, column 0.15 x 0.3 m in a 0.6 m basin",
        reference="Fayyaz & Kolahdoozan (seed paper) Fig. 3; Koshizuka & Oka 1996; "
                  "Martin & Moyce 1952 (n^2 = 2)",
    )
