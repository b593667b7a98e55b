"""Probes as scene objects: pressure sensors and wave gauges on lattices with known answers, the
probe registry, and the refusals of bad probes."""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp

from mpmps_warp import PressureSensor, ScenarioError, SurgeFront, WaterGauge
from mpmps_warp.stepper import Simulation

from helpers import scenario

RHO, G, H, L0 = 1000.0, 9.81, 0.3, 0.01


def still_water(probes, dim=2):
    sc = scenario("hydrostatic", dim=dim)
    sc.probes = probes
    return sc.validate()


def impose_hydrostatic(sim):
    """p = rho g (H - z) on every pressure particle (liquid and wall layer), exactly."""
    m = sim.model
    x = sim.state.positions.numpy()[: m.n_pressure]
    p = RHO * G * (H - x[:, m.dim - 1])
    sim.state.pressure.assign(p.astype(sim.state.pressure.numpy().dtype))


@pytest.mark.parametrize("dim", [2, 3])
def test_sensor_reads_the_hydrostatic_pressure_at_a_wall_point_and_in_the_liquid(dim):
    # Given still water on the initial lattice with the exact hydrostatic field imposed,
    side = (0.05,) if dim == 3 else ()
    wall_point = (0.3,) + side + (0.1,)  # on the downstream wall's inner face
    inner_point = (0.15,) + side + (0.15,)
    sim = Simulation(still_water([PressureSensor("wall", wall_point),
                                  PressureSensor("inner", inner_point, radius=0.025)], dim), "cpu")
    impose_hydrostatic(sim)
    # when the probes are evaluated (the step-0 view, no step taken),
    info = sim._state_info()
    # then the kernel average of a field that is linear in z over a footprint symmetric in z is
    # exactly the field at the sensor's height: rho g (H - z)
    assert info.probes["wall"] == pytest.approx(RHO * G * (H - 0.1), rel=1e-12)
    assert info.probes["inner"] == pytest.approx(RHO * G * (H - 0.15), rel=1e-12)


def test_a_dry_sensor_reads_zero_and_a_wetted_one_never_does():
    sim = Simulation(still_water([PressureSensor("dry", (0.15, 0.39)),
                                  PressureSensor("wet", (0.0, 0.05))]), "cpu")
    infos = [sim.step() for _ in range(20)]
    assert all(i.probes["dry"] == 0.0 for i in infos)
    assert all(i.probes["wet"] > 0.5 * RHO * G * (H - 0.05) for i in infos[5:])


@pytest.mark.parametrize("dim", [2, 3])
def test_gauge_gives_the_still_water_elevation(dim):
    x = (0.15, 0.05) if dim == 3 else 0.15
    sim = Simulation(still_water([WaterGauge("g", x), WaterGauge("edge", 0.0 if dim == 2
                                                                  else (0.0, 0.0))], dim), "cpu")
    # the top layer's centre is at H - l0/2; the gauge reports its top edge, H
    assert sim.last_info.probes["g"] == pytest.approx(H, abs=1e-12)
    assert sim.last_info.probes["edge"] == pytest.approx(H, abs=1e-12)
    info = sim.step()
    assert abs(info.probes["g"] - H) < 0.1 * L0  # settling under its first step


@pytest.mark.parametrize("dim", [2, 3])
def test_a_spray_gap_gauge_reads_the_connected_column_not_a_droplet_above_it(dim):
    # Given still water (H = 0.3 m) with a detached blob of liquid 6 l0 above it (0.36-0.38 m)
    # over one gauge line and a blob one empty row above it (0.31-0.33 m) over another
    from mpmps_warp import FluidBlock

    sc = scenario("hydrostatic", dim=dim)
    side = ((0.02,), (0.08,)) if dim == 3 else ((), ())
    sc.blocks.append(FluidBlock("water", (0.12,) + side[0] + (0.36,),
                                (0.18,) + side[1] + (0.38,)))
    sc.blocks.append(FluidBlock("water", (0.22,) + side[0] + (0.31,),
                                (0.26,) + side[1] + (0.33,)))
    at = (lambda x: (x, 0.05)) if dim == 3 else (lambda x: x)
    sc.probes = [WaterGauge("highest", at(0.15)), WaterGauge("column", at(0.15), spray_gap=2.0),
                 WaterGauge("near", at(0.24), spray_gap=2.0), WaterGauge("plain", at(0.05),
                                                                        spray_gap=2.0)]
    sim = Simulation(sc.validate(), "cpu")
    p = sim.last_info.probes
    # Then the plain gauge reads the droplet's top edge, the spray-gap gauge the column's
    assert p["highest"] == pytest.approx(0.38, abs=1e-12)
    assert p["column"] == pytest.approx(H, abs=1e-12)
    # a blob separated by one empty l0 bin (the gap allows 2) is part of the column
    assert p["near"] == pytest.approx(0.33, abs=1e-12)
    assert p["plain"] == pytest.approx(H, abs=1e-12)
    # and after a step both kinds still agree where there is no spray
    info = sim.step()
    assert info.probes["plain"] == pytest.approx(H, abs=0.1 * L0)


@pytest.mark.parametrize("gap, text", [(-1.0, "positive"), (0.5, "less than one bin")])
def test_a_bad_spray_gap_is_refused(gap, text):
    with pytest.raises(ScenarioError, match=rf"probes\[0\]\.spray_gap.*{text}"):
        still_water([WaterGauge("g", 0.1, spray_gap=gap)])


def test_a_gauge_over_a_dry_floor_reads_the_floor_level():
    sc = scenario("dambreak", dim=2)
    sc.probes = [WaterGauge("far", 0.55), WaterGauge("far_gap", 0.55, spray_gap=2.0),
                 SurgeFront("front")]
    sim = Simulation(sc.validate(), "cpu")
    assert sim.last_info.probes["far"] == 0.0
    assert sim.last_info.probes["far_gap"] == 0.0  # no liquid over the line: the floor too
    vals = sim.probes.values(sim, sim.last_info)
    assert vals["front"] == pytest.approx(0.15, abs=1e-12)  # the column's face


def test_the_registry_lists_every_series_once_with_units():
    sim = Simulation(still_water([PressureSensor("P1", (0.3, 0.1)), WaterGauge("g", 0.1)]), "cpu")
    specs = sim.probes.specs
    names = [s[0] for s in specs]
    assert len(names) == len(set(names))
    units = dict((s[0], s[1]) for s in specs)
    assert units["P1"] == "Pa" and units["g"] == "m" and units["total_energy"] == "J/m"
    info = sim.step()
    values = sim.probes.values(sim, info)
    assert set(values) == set(names)
    assert values["dt"] == info.dt and values["P1"] == info.probes["P1"]
    assert "probes" in sim.stage_names


def test_a_scene_without_device_probes_has_no_probe_stage():
    assert "probes" not in Simulation(still_water([SurgeFront()]), "cpu").stage_names


@pytest.mark.parametrize("probe, field, text", [
    (PressureSensor("P 1", (0.1, 0.1)), "probes[0].name", "letters, digits"),
    (PressureSensor("dt", (0.1, 0.1)), "probes[0].name", "taken"),
    (PressureSensor("p", (0.5, 0.1)), "probes[0].position", "outside the tank"),
    (PressureSensor("p", (0.1, 0.1), radius=-1.0), "probes[0].radius", "> 0"),
    (WaterGauge("g", (0.1, 0.1)), "probes[0].x", "1-component"),
])
def test_bad_probes_are_refused_with_one_line(probe, field, text):
    with pytest.raises(ScenarioError) as err:
        still_water([probe])
    assert str(err.value).startswith(field) and text in str(err.value)
    assert "\n" not in str(err.value)


def test_two_probes_may_not_share_a_name():
    with pytest.raises(ScenarioError, match="taken"):
        still_water([WaterGauge("g", 0.1), WaterGauge("g", 0.2)])
