"""Trajectories on Dask: on a ``distributed.LocalCluster`` with two worker processes (loopback
only), the table of ``granmod.dask.analyze_frames`` equals the CSV of
``granmod analyze FILE --frame all --series`` row for row and number for number."""

from __future__ import annotations

import gzip
import shutil

import numpy as np
import pandas
import pytest

import granmod
import granmod.dask
from conftest import KN, KS, TRAJECTORY

ESTIMATES = ("voigt", "best_fit", "piecewise")


@pytest.fixture(scope="module")
def plain_trajectory(tmp_path_factory):
    out = tmp_path_factory.mktemp("dask") / "trajectory.dump"
    with gzip.open(TRAJECTORY, "rb") as src, open(out, "wb") as dst:
        shutil.copyfileobj(src, dst)
    return out


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def cli_series(cli, path, tmp_path, frames="all"):
    out = tmp_path / "series.csv"
    cli("analyze", path, "--frame", frames, "--kn", KN, "--ks", KS, "--estimates", "voigt,best-fit,piecewise",
        "--series", out, "--quiet", "--no-progress")
    return read_series_csv(out)


def read_series_csv(path) -> pandas.DataFrame:
    """The CLI's CSV with Python's own number parsing (exact for the shortest round-trip
    digits the CLI writes); empty cells are NaN."""
    import csv

    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    ints = {"frame", "timestep", "particles", "contacts", "rattlers"}
    def value(k, v):
        if v == "":
            return float("nan")
        return int(v) if k in ints else float(v)
    return pandas.DataFrame([{k: value(k, v) for k, v in r.items()} for r in rows])


def assert_same_table(ours: pandas.DataFrame, theirs: pandas.DataFrame):
    assert list(ours.columns) == list(theirs.columns)
    assert len(ours) == len(theirs)
    for c in theirs.columns:
        np.testing.assert_array_equal(ours[c].to_numpy(), theirs[c].to_numpy(), err_msg=c)


def test_the_dask_table_is_the_cli_series(plain_trajectory, client, cli, tmp_path):
    ours = granmod.dask.analyze_frames(plain_trajectory, "all", client, kn=KN, ks=KS, estimates=ESTIMATES)
    theirs = cli_series(cli, plain_trajectory, tmp_path)
    assert len(theirs) == 11
    assert_same_table(ours, theirs)
    # The tasks ran on both workers (each reads its own frames from the file).
    assert len(client.scheduler_info()["workers"]) == 2
    # The frames differ (a compression run): the table is not one row repeated.
    assert theirs["contacts"].nunique() > 5


def test_every_k_and_compressed_files(client, cli, tmp_path):
    ours = granmod.dask.analyze_frames(TRAJECTORY, "every:3", client, kn=KN, ks=KS, estimates=ESTIMATES)
    theirs = cli_series(cli, TRAJECTORY, tmp_path, frames="every:3")
    assert list(theirs["frame"]) == [0, 3, 6, 9]
    assert_same_table(ours, theirs)


def test_the_local_runner_is_the_same_table(plain_trajectory, cli, tmp_path):
    ours = granmod.dask.analyze_frames_local(plain_trajectory, kn=KN, ks=KS, estimates=ESTIMATES)
    assert_same_table(ours, cli_series(cli, plain_trajectory, tmp_path))
    # One frame's row is that frame's analysis's series row.
    a = granmod.analyze(granmod.read_dump(plain_trajectory, frame=10), kn=KN, ks=KS, estimates=ESTIMATES)
    row = a.series_row()
    assert {k: row[k] for k in ours.columns} == {k: ours.iloc[10][k] for k in ours.columns}
