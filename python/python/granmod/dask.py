"""Trajectories on a Dask cluster: one task per frame, each reading its own frame by byte
offset from a shared :class:`granmod.FrameIndex` and returning one small row; the rows gather
into the table ``granmod analyze FILE --frame all --series`` writes, row for row.

What travels through the scheduler: the index (a few numbers per frame, scattered once to
every worker), the configuration (the tables of a scene file) and one row per frame back.
Packings never do: each worker reads its frame from the file, so the file must be visible to
every worker at the same path (a shared file system on a real cluster; see docs/scaling.md).

>>> from distributed import Client, LocalCluster
>>> client = Client(LocalCluster(n_workers=2, processes=True, host="127.0.0.1"))
>>> table = analyze_frames("trajectory.dump", "all", client, kn=1e5, ks_ratio=2/7)  # doctest: +SKIP
"""

from __future__ import annotations

from typing import Iterable, Sequence

from . import _granmod

#: The leading columns of the series table, in the order of the command line's CSV.
LEADING = (
    "frame",
    "timestep",
    "particles",
    "contacts",
    "coordination",
    "coordination_without_rattlers",
    "rattlers",
    "void_ratio",
    "fabric_anisotropy",
)


def select(n: int, frames) -> list[int]:
    """The frame indices a selection names among ``n`` frames: ``"all"``, ``"every:K"``,
    ``"first"``, ``"last"``, an index, or a sequence of indices."""
    if isinstance(frames, str):
        if frames == "all":
            return list(range(n))
        if frames == "first":
            return [0] if n else []
        if frames == "last":
            return [n - 1] if n else []
        if frames.startswith("every:"):
            k = int(frames[len("every:"):])
            if k <= 0:
                raise _granmod_config_error(f"frame selection `{frames}`: expected every:K with K > 0")
            return list(range(0, n, k))
        return [int(frames)]
    if isinstance(frames, int):
        return [frames]
    return [int(k) for k in frames]


def _granmod_config_error(message: str):
    from ._errors import ConfigError

    return ConfigError(message)


def _row(index: _granmod.FrameIndex, k: int, config: _granmod.Config, shape, reader: dict) -> dict:
    """The task: frame ``k``'s series row (runs on a worker, the GIL released inside)."""
    return index.series_row(k, config, shape, **reader)


def table(rows: Sequence[dict]):
    """Rows as a pandas DataFrame with the command line's columns (estimates in order of first
    appearance, cells of an estimate a frame lacks left empty)."""
    import pandas

    columns = list(LEADING)
    for r in rows:
        for c in r:
            if c not in columns:
                columns.append(c)
    return pandas.DataFrame(list(rows), columns=columns)


def analyze_frames(
    path,
    frames="all",
    client=None,
    *,
    index: _granmod.FrameIndex | None = None,
    config: _granmod.Config | None = None,
    dim: int | None = None,
    radius: float | None = None,
    **keywords,
):
    """Analyse the frames ``frames`` of the text dump ``path`` on a Dask ``client`` (the default
    client when None) under the configuration the keywords describe (those of
    :func:`granmod.analyze`), and return the series table as a pandas DataFrame.

    The run is planned once, from the first selected frame, as the command line plans a
    series. ``index`` reuses a :class:`granmod.FrameIndex` already made.
    """
    from distributed import default_client

    client = client or default_client()
    if config is None:
        config = _granmod.Config(**keywords)
    elif keywords:
        raise _granmod_config_error("give either config= or the configuration's keywords, not both")
    idx = index if index is not None else _granmod.FrameIndex(str(path))
    chosen = select(len(idx), frames)
    if not chosen:
        return table([])
    reader = {"dim": dim, "radius": radius}
    shape = idx.shape(chosen[0], **reader)
    shared = client.scatter(idx, broadcast=True)
    futures = [
        client.submit(_row, shared, k, config, shape, reader, key=f"granmod-frame-{k}-{id(idx)}")
        for k in chosen
    ]
    return table(client.gather(futures))


def analyze_frames_local(path, frames: Iterable[int] | str = "all", **keywords):
    """The same table without a cluster, frame after frame in this process (for checks and
    small files)."""
    idx = _granmod.FrameIndex(str(path))
    config = _granmod.Config(**keywords)
    chosen = select(len(idx), frames)
    if not chosen:
        return table([])
    shape = idx.shape(chosen[0])
    return table([idx.series_row(k, config, shape) for k in chosen])


__all__ = ["analyze_frames", "analyze_frames_local", "select", "table", "LEADING"]
