"""OVITO's data in granmod: a packing from an OVITO ``DataCollection``
(``ovito.io.import_file(path).compute()``), and contacts from OVITO's own neighbour search.

OVITO's cell is a 3x4 matrix whose first three columns are the edge vectors and whose last is
the origin; its ``pbc`` flags are the periodic axes; a LAMMPS dump's ``radius`` column becomes
the ``Radius`` property (``diameter``, when that is what the dump has, is halved here).
"""

from __future__ import annotations

import numpy as np

from . import _granmod
from ._errors import InputError


def _property(particles, name):
    return np.asarray(particles[name]) if name in particles else None


def from_ovito(data, *, radius: float | None = None) -> _granmod.Packing:
    """The packing of an OVITO ``DataCollection``: positions, ``Radius`` (or ``radius``,
    ``Diameter``/``diameter`` halved, or the constant ``radius`` given), the cell and its
    periodic flags, ``Particle Identifier`` and ``Particle Type`` where present, and the
    ``Timestep`` attribute."""
    particles = data.particles
    positions = np.asarray(particles.positions, dtype=np.float64)
    r = _property(particles, "Radius")
    if r is None:
        r = _property(particles, "radius")
    if r is None:
        d = _property(particles, "Diameter")
        d = d if d is not None else _property(particles, "diameter")
        r = None if d is None else d / 2.0
    if radius is not None:
        r = np.full(len(positions), float(radius))
    elif r is None:
        raise InputError("the DataCollection has no Radius or Diameter property: give radius=")
    cell = np.asarray(data.cell[...], dtype=np.float64)
    ids = _property(particles, "Particle Identifier")
    types = _property(particles, "Particle Type")
    timestep = int(data.attributes.get("Timestep", 0))
    dim = 2 if data.cell.is2D else 3
    return _granmod.Packing(
        positions,
        np.asarray(r, dtype=np.float64),
        cell[:, :3].T,
        origin=cell[:, 3],
        periodic=tuple(bool(p) for p in data.cell.pbc),
        ids=ids,
        types=types,
        dim=dim,
        timestep=timestep,
    )


def neighbour_contacts(data, radii=None) -> np.ndarray:
    """Touching pairs by OVITO's own ``CutoffNeighborFinder`` (periodic images included):
    index pairs ``(i, j)``, ``i < j``, with ``|l| <= r_i + r_j``, one row per pair and image,
    sorted. An independent reference for granmod's search."""
    from ovito.data import CutoffNeighborFinder

    if radii is None:
        radii = np.asarray(from_ovito(data).radii)
    cutoff = 2.0 * float(np.max(radii))
    finder = CutoffNeighborFinder(cutoff, data)
    pairs, vectors = finder.find_all()
    pairs = np.asarray(pairs)
    dist = np.linalg.norm(np.asarray(vectors), axis=1)
    keep = (pairs[:, 0] < pairs[:, 1]) & (dist <= radii[pairs[:, 0]] + radii[pairs[:, 1]])
    out = pairs[keep]
    return out[np.lexsort((out[:, 1], out[:, 0]))]


__all__ = ["from_ovito", "neighbour_contacts"]
