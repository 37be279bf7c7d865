"""freud's data in granmod: a packing from a freud ``Box`` and points (freud's boxes are
centred on the origin, with tilt factors ``xy, xz, yz`` that multiply ``Ly`` and ``Lz``), and
contacts from freud's own neighbour query.
"""

from __future__ import annotations

import numpy as np

from . import _granmod


def from_freud(box, points, radii, *, ids=None, types=None, timestep: int = 0) -> _granmod.Packing:
    """The packing of ``points`` (N, 3) with ``radii`` in a freud ``Box`` (anything
    ``freud.box.Box.from_box`` takes: a Box, ``(Lx, Ly, Lz, xy, xz, yz)``, a matrix)."""
    import freud

    box = freud.box.Box.from_box(box)
    matrix = np.asarray(box.to_matrix(), dtype=np.float64)  # columns: the edge vectors
    edges = matrix.T
    dim = 2 if box.is2D else 3
    origin = -0.5 * edges[:dim].sum(axis=0)
    if dim == 2:
        edges = edges.copy()
        edges[2] = (0.0, 0.0, 1.0)
    return _granmod.Packing(
        np.asarray(points, dtype=np.float64),
        np.asarray(radii, dtype=np.float64),
        edges,
        origin=origin,
        periodic=tuple(bool(p) for p in box.periodic),
        ids=ids,
        types=types,
        dim=dim,
        timestep=timestep,
    )


def to_freud(packing: _granmod.Packing):
    """A granmod packing as freud's ``(Box, points)``: the points shifted so that the box is
    centred on the origin, and wrapped into it."""
    import freud

    edges = np.asarray(packing.cell)
    box = freud.box.Box.from_matrix(edges.T.copy())
    box.periodic = packing.periodic
    centre = np.asarray(packing.origin) + 0.5 * edges[: packing.dim].sum(axis=0)
    points = box.wrap(np.asarray(packing.positions) - centre)
    return box, points


def neighbour_contacts(box, points, radii) -> np.ndarray:
    """Touching pairs by freud's ``AABBQuery``: index pairs ``(i, j)``, ``i < j``, with
    ``|l| <= r_i + r_j``, sorted. An independent reference for granmod's search."""
    import freud

    radii = np.asarray(radii, dtype=np.float64)
    query = freud.locality.AABBQuery(box, points)
    nlist = query.query(points, {"r_max": 2.0 * float(radii.max()), "exclude_ii": True}).toNeighborList()
    i = np.asarray(nlist.query_point_indices)
    j = np.asarray(nlist.point_indices)
    d = np.asarray(nlist.distances)
    keep = (i < j) & (d <= radii[i] + radii[j])
    out = np.stack([i[keep], j[keep]], axis=1)
    return out[np.lexsort((out[:, 1], out[:, 0]))]


__all__ = ["from_freud", "to_freud", "neighbour_contacts"]
