"""The Python module svx: build, open, read levels, render, errors, and the new volume readers
cross-checked against the files tifffile and zarr write. Run by CTest (label python) with
PYTHONPATH=<build>/python."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest
import tifffile
import zarr
import numcodecs

import svx

BIN = pathlib.Path(os.environ.get("PYTHONPATH", "build/python").split(os.pathsep)[0]).parent / "app"


def write_raw(path, volume):
    """volume indexed [z, y, x]; writes path and its TOML sidecar."""
    volume = np.ascontiguousarray(volume)
    volume.tofile(path)
    kind = {np.dtype("uint8"): "u8", np.dtype("uint16"): "u16", np.dtype("int16"): "i16",
            np.dtype("float32"): "f32"}[volume.dtype]
    z, y, x = volume.shape
    pathlib.Path(str(path) + ".toml").write_text(f'dims = [{x}, {y}, {z}]\ntype = "{kind}"\n')


def half_space(shape, at, low, high, dtype):
    z, y, x = np.indices(shape)
    return np.where(x < at, low, high).astype(dtype)


@pytest.fixture(scope="module")
def halves(tmp_path_factory):
    d = tmp_path_factory.mktemp("halves")
    vol = half_space((28, 36, 40), 13, 1, 2, np.uint8)
    write_raw(d / "halves.raw", vol)
    summary = svx.build(str(d / "halves.raw"), str(d / "halves.svxdb"), kind="label",
                        brick_size=8)
    return vol, svx.open(str(d / "halves.svxdb")), summary


def test_build_returns_a_summary(halves):
    vol, db, summary = halves
    assert summary["voxels"] == vol.size
    assert summary["depth_count"] == db.header["depth_count"]


def test_header_levels_metadata_histogram(halves):
    vol, db, _ = halves
    h = db.header
    assert h["dims"] == (40, 36, 28)
    assert h["value_kind"] == "label"
    assert h["reconstruction"] == "split"
    levels = db.levels
    assert len(levels) == h["depth_count"]
    assert levels[0]["level"] == 0 and levels[0]["dims"] == (40, 36, 28)
    assert levels[1]["dims"] == (20, 18, 14)
    assert levels[-1]["nodes"] == 1  # the root
    assert db.metadata["generator"] == "svx-build"
    hist = db.histogram
    counts = np.array(hist["counts"])
    assert counts.sum() == vol.size
    assert counts[1] == np.count_nonzero(vol == 1) and counts[2] == np.count_nonzero(vol == 2)


def test_level0_of_a_half_space_is_exact(halves):
    vol, db, _ = halves
    got = db.read(0)
    assert got.dtype == np.uint8 and got.shape == vol.shape
    np.testing.assert_array_equal(got, vol)


def test_box_equals_the_slice_of_the_whole_level(halves):
    vol, db, _ = halves
    whole = db.read(0)
    box = db.read(0, ((3, 5, 7), (31, 20, 27)))
    np.testing.assert_array_equal(box, whole[7:27, 5:20, 3:31])
    coarse = db.read(1)
    np.testing.assert_array_equal(db.read(1, ((2, 1, 0), (19, 18, 9))), coarse[0:9, 1:18, 2:19])
    assert db.read(0, ((4, 4, 4), (4, 9, 9))).shape == (5, 5, 0)


def test_coarser_levels_keep_the_plane(halves):
    _, db, _ = halves
    for level in range(1, 3):
        got = db.read(level)
        w = 1 << level
        x_centre = (np.arange(got.shape[2]) + 0.5) * w
        # Voxels whose centre is clearly on one side take that side's label.
        assert np.all(got[:, :, x_centre < 13 - w] == 1), level
        assert np.all(got[:, :, x_centre > 13 + w] == 2), level


def test_constant_volume_reads_constant_everywhere(tmp_path):
    vol = np.full((20, 24, 30), 77, np.uint8)
    write_raw(tmp_path / "c.raw", vol)
    svx.build(str(tmp_path / "c.raw"), str(tmp_path / "c.svxdb"), kind="intensity")
    db = svx.open(str(tmp_path / "c.svxdb"))
    for level in range(db.header["depth_count"]):
        got = db.read(level)
        assert np.all(got == 77), level


def test_sixteen_bit_intensities(tmp_path):
    vol = half_space((18, 20, 34), 19, 100, 3000, np.uint16)
    write_raw(tmp_path / "u16.raw", vol)
    svx.build(str(tmp_path / "u16.raw"), str(tmp_path / "u16.svxdb"), kind="intensity")
    db = svx.open(str(tmp_path / "u16.svxdb"))
    assert db.header["value_bits"] == 16
    got = db.read(0)
    assert got.dtype == np.uint16
    np.testing.assert_array_equal(got, vol)


def test_sphere_is_mostly_reproduced(tmp_path):
    z, y, x = np.indices((40, 40, 40))
    vol = (((x - 19.3) ** 2 + (y - 20.1) ** 2 + (z - 18.7) ** 2) < 12.5 ** 2).astype(np.uint8) * 5
    write_raw(tmp_path / "s.raw", vol)
    svx.build(str(tmp_path / "s.raw"), str(tmp_path / "s.svxdb"), kind="label")
    got = svx.open(str(tmp_path / "s.svxdb")).read(0)
    assert set(np.unique(got)) <= {0, 5}
    assert np.mean(got == vol) > 0.99


def test_render_gives_rgba(halves):
    _, db, _ = halves
    img = svx.render(db, camera={"azimuth": 30, "elevation": 20, "distance": 1.5}, width=64,
                     height=48)
    assert img.shape == (48, 64, 4) and img.dtype == np.float32
    assert img[..., 3].max() > 0.5  # the volume is in view and opaque
    tf = {"type": "label", "labels": [{"value": 1, "color": [1, 0, 0], "opacity": 1.0},
                                      {"value": 2, "color": [0, 0, 1], "opacity": 0.0}]}
    red = svx.render(db, transfer_function=tf, width=32, height=32)
    assert red[..., 0].max() > 0.1 and red[..., 2].max() < 1e-6


def cli_error(args):
    r = subprocess.run([str(BIN / args[0])] + args[1:], capture_output=True, text=True)
    assert r.returncode != 0
    return r.stderr.strip().split("error: ", 1)[1]


def test_errors_are_exceptions_with_the_cli_messages(tmp_path, halves):
    _, db, _ = halves
    with pytest.raises(svx.IoError) as e:
        svx.open(str(tmp_path / "missing.svxdb"))
    assert "missing.svxdb" in str(e.value)
    with pytest.raises(svx.InputError, match="level 9 does not exist"):
        db.read(9)
    with pytest.raises(svx.InputError, match="outside level 0"):
        db.read(0, ((0, 0, 0), (41, 1, 1)))
    vol = np.zeros((8, 8, 8), np.uint8)
    write_raw(tmp_path / "v.raw", vol)
    with pytest.raises(svx.InputError) as e:
        svx.build(str(tmp_path / "v.raw"), str(tmp_path / "o.svxdb"), block_width=3)
    assert str(e.value) == cli_error(["svx-build", str(tmp_path / "v.raw"), "-o",
                                      str(tmp_path / "o.svxdb"), "--block-width", "3"])
    with pytest.raises(svx.InputError) as e:
        svx.open_volume(str(tmp_path / "v.vtk"))
    assert str(e.value) == cli_error(["svx", "info", str(tmp_path / "v.vtk")])
    with pytest.raises(TypeError, match="block_widht"):
        svx.build(str(tmp_path / "v.raw"), str(tmp_path / "o.svxdb"), block_widht=2)
    assert issubclass(svx.InputError, svx.Error) and issubclass(svx.Error, RuntimeError)


# --- The readers against files written by tifffile and zarr ---------------------------------

def reference(shape, dtype):
    z, y, x = np.indices(shape)
    v = x * 7 + y * 131 + z * 1031 - 300
    if np.dtype(dtype).kind == "f":
        return (x * 0.5 - y * 1.25 + z * 100.0).astype(dtype)
    return v.astype(dtype)


@pytest.mark.parametrize("dtype", ["uint8", "uint16", "int16", "float32"])
@pytest.mark.parametrize("layout", [
    dict(),
    dict(compression="zlib", predictor=True),
    dict(compression="zlib", tile=(16, 32)),  # (tifffile writes LZW only with imagecodecs)
    dict(bigtiff=True, rowsperstrip=3),
    dict(byteorder=">", compression="zlib"),
])
def test_tiff_written_by_tifffile(tmp_path, dtype, layout):
    vol = reference((9, 37, 45), dtype)
    kw = dict(layout)
    if np.dtype(dtype).kind == "f":
        kw.pop("predictor", None)  # the float predictor needs imagecodecs too
    multi = tmp_path / "multi.tif"
    tifffile.imwrite(multi, vol, photometric="minisblack", **kw)
    for z in range(vol.shape[0]):
        tifffile.imwrite(tmp_path / f"s{z}.tif", vol[z], photometric="minisblack", **kw)
    for spec in [multi, tmp_path / "s*.tif"]:
        v = svx.open_volume(str(spec))
        assert v.info["format"] == "tiff" and v.info["dims"] == (45, 37, 9)
        np.testing.assert_array_equal(v.read(), vol)
        np.testing.assert_array_equal(v.read(((3, 4, 2), (40, 30, 7))), vol[2:7, 4:30, 3:40])


@pytest.mark.parametrize("dtype", ["uint8", "<u2", ">i2", "<f4"])
@pytest.mark.parametrize("compressor", [None, numcodecs.Zlib(level=3), numcodecs.GZip(),
                                        numcodecs.Blosc("zstd", 3, numcodecs.Blosc.BITSHUFFLE),
                                        numcodecs.Blosc("lz4", 5, numcodecs.Blosc.SHUFFLE)])
@pytest.mark.parametrize("order,separator", [("C", "."), ("F", "/")])
def test_zarr_written_by_zarr(tmp_path, dtype, compressor, order, separator):
    vol = reference((13, 29, 31), np.dtype(dtype).newbyteorder("="))
    store = zarr.DirectoryStore(str(tmp_path / "a.zarr"), dimension_separator=separator)
    a = zarr.create(shape=vol.shape, chunks=(4, 8, 16), dtype=dtype, compressor=compressor,
                    order=order, store=store, fill_value=9)
    a[...] = vol
    # A missing chunk reads as the fill value.
    (tmp_path / "a.zarr" / separator.join(["1", "2", "0"])).unlink()
    vol[4:8, 16:24, 0:16] = 9
    v = svx.open_volume(str(tmp_path / "a.zarr"))
    assert v.info["format"] == "zarr" and v.info["dims"] == (31, 29, 13)
    assert v.info["warnings"] == []
    np.testing.assert_array_equal(v.read(), vol)
    np.testing.assert_array_equal(v.read(((5, 7, 3), (30, 28, 12))), vol[3:12, 7:28, 5:30])
