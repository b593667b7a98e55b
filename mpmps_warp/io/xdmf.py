"""XDMF sidecar for the HDF5 snapshot series, so ParaView opens ``out.xdmf`` directly.

One temporal collection of uniform Polyvertex grids, one grid per snapshot, over the pressure-solved
particles (fluid + wall; the static dummy layers are left out) with point attributes velocity,
pressure, number_density, free_surface, phase and role, in XDMF 2 syntax (read by both of
ParaView's XDMF readers). Positions and velocities are read from the (N, 3) datasets of
``out.h5`` through XDMF HyperSlabs (start / stride / count).

The file is kept valid while the run goes on: each snapshot's grid is written over the closing
tags together with new closing tags, so a reader (or a crash) between two snapshots sees a complete
document.
"""

from __future__ import annotations

import os
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

HEADER = """<?xml version="1.0" ?>
<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>
<Xdmf Version="2.0" xmlns:xi="http://www.w3.org/2001/XInclude">
  <Domain>
    <Information Name="source" Value={source}/>
    <Grid Name="particles" GridType="Collection" CollectionType="Temporal">
"""
TAIL = """    </Grid>
  </Domain>
</Xdmf>
"""

_NUMBER = {"f8": ('Float', 8), "f4": ('Float', 4), "i4": ('Int', 4), "i8": ('Int', 8)}


def sidecar_path(h5_path) -> Path:
    p = Path(h5_path)
    return p.with_suffix(".xdmf") if p.suffix else p.with_name(p.name + ".xdmf")


def _item(ref: str, shape, dtype: str) -> str:
    kind, prec = _NUMBER[dtype]
    dims = " ".join(str(s) for s in shape)
    return (f'<DataItem Dimensions="{dims}" NumberType="{kind}" Precision="{prec}" '
            f'Format="HDF">{escape(ref)}</DataItem>')


def _slab(ref: str, full_shape, rows: int, dtype: str) -> str:
    cols = full_shape[1] if len(full_shape) > 1 else None
    if cols is None:
        sel, dims = f"0 1 {rows}", f"{rows}"
        sel_dims = "3 1"
    else:
        sel, dims = f"0 0 1 1 {rows} {cols}", f"{rows} {cols}"
        sel_dims = "3 2"
    return (f'<DataItem ItemType="HyperSlab" Type="HyperSlab" Dimensions="{dims}">'
            f'<DataItem Dimensions="{sel_dims}" Format="XML">{sel}</DataItem>'
            f'{_item(ref, full_shape, dtype)}</DataItem>')


def grid_xml(h5_name: str, group: str, step: int, time: float, n_total: int, n_pressure: int,
             dtypes: dict) -> str:
    """The grid of one snapshot. ``dtypes`` maps field name to its numpy dtype string (f8, i4)."""
    f = lambda name: f"{h5_name}:{group}/{name}"  # noqa: E731
    n = n_pressure
    attrs = [
        ("velocity", "Vector", _slab(f("velocities"), (n_total, 3), n, dtypes["velocities"])),
        ("pressure", "Scalar", _item(f("pressure"), (n,), dtypes["pressure"])),
        ("number_density", "Scalar", _item(f("number_density"), (n,), dtypes["number_density"])),
        ("free_surface", "Scalar", _item(f("free_surface"), (n,), dtypes["free_surface"])),
        ("phase", "Scalar", _slab(f"{h5_name}:/particles/phase", (n_total,), n, dtypes["phase"])),
        ("role", "Scalar", _slab(f"{h5_name}:/particles/role", (n_total,), n, dtypes["role"])),
    ]
    lines = [f'      <Grid Name="step_{step:08d}" GridType="Uniform">',
             f'        <Time Value="{time!r}"/>',
             f'        <Topology TopologyType="Polyvertex" NumberOfElements="{n}" '
             f'NodesPerElement="1"/>',
             '        <Geometry GeometryType="XYZ">',
             f'          {_slab(f("positions"), (n_total, 3), n, dtypes["positions"])}',
             '        </Geometry>']
    for name, kind, item in attrs:
        lines += [f'        <Attribute Name="{name}" AttributeType="{kind}" Center="Node">',
                  f'          {item}', '        </Attribute>']
    lines.append("      </Grid>")
    return "\n".join(lines) + "\n"


class XdmfSeries:
    """An XDMF file that grows by one grid per snapshot and is complete after every append."""

    def __init__(self, path, h5_path):
        self.path = Path(path)
        self.h5_name = os.path.relpath(Path(h5_path).resolve(), self.path.resolve().parent)
        head = HEADER.format(source=quoteattr(f"mpmps_warp snapshots {self.h5_name}"))
        with open(self.path, "w") as fh:
            fh.write(head + TAIL)
        self.offset = len(head.encode())

    def append(self, **grid) -> None:
        text = grid_xml(self.h5_name, **grid).encode()
        with open(self.path, "r+b") as fh:
            fh.seek(self.offset)
            fh.write(text + TAIL.encode())
            fh.truncate()
            fh.flush()
        self.offset += len(text)
