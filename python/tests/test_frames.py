"""Frames by byte offset: a FrameIndex finds every frame of a trajectory, reading frame k
through it gives the packing ``read_dump(path, frame=k)`` gives (plain and gzip files), it
travels by pickle, and errors in an indexed frame name the file's own line."""

from __future__ import annotations

import gzip
import pickle
import shutil

import numpy as np
import pytest

import granmod
from conftest import TRAJECTORY


@pytest.fixture(scope="module")
def plain_trajectory(tmp_path_factory):
    out = tmp_path_factory.mktemp("traj") / "trajectory.dump"
    with gzip.open(TRAJECTORY, "rb") as src, open(out, "wb") as dst:
        shutil.copyfileobj(src, dst)
    return out


def test_the_index_finds_every_frame(plain_trajectory):
    text = plain_trajectory.read_bytes()
    starts = [i for i in range(len(text)) if text.startswith(b"ITEM: TIMESTEP", i) and (i == 0 or text[i - 1] == 10)]
    for path in (plain_trajectory, TRAJECTORY):
        idx = granmod.FrameIndex(path)
        assert len(idx) == 11 == len(starts)
        np.testing.assert_array_equal(idx.offsets, starts)
        assert idx.compressed == (path == TRAJECTORY)
        steps = [int(text[s:].split(b"\n")[1]) for s in starts]
        np.testing.assert_array_equal(idx.timesteps, steps)


@pytest.mark.parametrize("k", [0, 5, 10])
def test_indexed_frames_are_the_readers_frames(plain_trajectory, k):
    for path in (plain_trajectory, TRAJECTORY):
        idx = granmod.FrameIndex(path)
        a = idx.read(k)
        b = granmod.read_dump(path, frame=k)
        assert a.timestep == b.timestep
        np.testing.assert_array_equal(a.positions, b.positions)
        np.testing.assert_array_equal(a.radii, b.radii)
        np.testing.assert_array_equal(a.ids, b.ids)
        np.testing.assert_array_equal(a.cell, b.cell)
        assert a.source == (str(path), k)


def test_the_index_pickles(plain_trajectory):
    idx = granmod.FrameIndex(plain_trajectory)
    back = pickle.loads(pickle.dumps(idx))
    assert len(back) == len(idx) and back.path == idx.path
    np.testing.assert_array_equal(back.offsets, idx.offsets)
    np.testing.assert_array_equal(back.read(3).positions, idx.read(3).positions)


def test_a_bad_number_in_an_indexed_frame_names_the_files_line(plain_trajectory, tmp_path):
    lines = plain_trajectory.read_text().splitlines(keepends=True)
    idx = granmod.FrameIndex(plain_trajectory)
    # Corrupt the first particle row of frame 7 (9 header lines after its TIMESTEP line).
    text = plain_trajectory.read_bytes()
    line_of_frame = text[: idx.offsets[7]].count(b"\n") + 1
    bad_line = line_of_frame + 9
    row = lines[bad_line - 1].split()
    row[2] = "x"
    lines[bad_line - 1] = " ".join(row) + "\n"
    bad = tmp_path / "bad.dump"
    bad.write_text("".join(lines))
    with pytest.raises(granmod.DumpError) as e:
        granmod.FrameIndex(bad).read(7)
    with pytest.raises(granmod.DumpError) as f:
        granmod.read_dump(bad, frame=7)
    assert e.value.line == f.value.line == bad_line
    assert str(e.value) == str(f.value)


def test_a_changed_file_is_noticed(plain_trajectory, tmp_path):
    copy = tmp_path / "t.dump"
    shutil.copy(plain_trajectory, copy)
    idx = granmod.FrameIndex(copy)
    copy.write_bytes(b"ITEM: TIMESTEP\n123\n" + copy.read_bytes())
    with pytest.raises(granmod.GranmodError):
        idx.read(4)


def test_series_formats_have_no_index():
    with pytest.raises(granmod.InputError, match="text dumps only"):
        granmod.FrameIndex(granmod_fixture("lmp_formats/packing.bin"))


def granmod_fixture(rel):
    from conftest import FIXTURES

    return FIXTURES / rel
