#!/usr/bin/env python3
"""Writes the tiff/, zarr/ and dicom/ seed corpora (fuzz/corpus/README.md) into this folder."""
import json
import os
import struct
import zlib

import numpy as np
import tifffile

here = os.path.dirname(os.path.abspath(__file__))


def out(*parts):
    path = os.path.join(here, *parts)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    return path


a = np.arange(4 * 6 * 5, dtype=np.uint8).reshape(4, 6, 5)
tifffile.imwrite(out("tiff", "u8_pages.tif"), a)
tifffile.imwrite(out("tiff", "u8_bigtiff.tif"), a, bigtiff=True)
tifffile.imwrite(out("tiff", "i16_pages.tif"), (np.arange(2 * 8 * 8, dtype=np.int16) - 60).reshape(2, 8, 8))
tifffile.imwrite(out("tiff", "f32_pages.tif"), np.linspace(-1, 1, 3 * 4 * 4, dtype=np.float32).reshape(3, 4, 4))
tifffile.imwrite(out("tiff", "u16_tiled_deflate.tif"),
                 (np.arange(2 * 32 * 32, dtype=np.uint16) * 7).reshape(2, 32, 32), tile=(16, 16),
                 compression="zlib")


def zarr_seed(name, zarray, chunk):  # fuzz/fuzz_zarr.cpp: .zarray, NUL, chunk 0.0.0
    with open(out("zarr", name), "wb") as f:
        f.write(json.dumps(zarray).encode() + b"\0" + chunk)


base = {"zarr_format": 2, "compressor": None, "fill_value": 0, "order": "C", "filters": None}
zarr_seed("raw_u8", dict(base, shape=[4, 4, 4], chunks=[4, 4, 4], dtype="|u1"), bytes(range(64)))
zarr_seed("zlib_u16", dict(base, shape=[2, 4, 4], chunks=[2, 4, 4], dtype="<u2",
                           compressor={"id": "zlib", "level": 1}),
          zlib.compress(np.arange(32, dtype="<u2").tobytes()))
zarr_seed("raw_f_order_i16", dict(base, shape=[3, 2, 2], chunks=[3, 2, 2], dtype=">i2", fill_value=-1,
                                  order="F", dimension_separator="/"),
          np.arange(12, dtype=">i2").tobytes())
zarr_seed("partial_chunks_u8", dict(base, shape=[5, 3, 3], chunks=[4, 2, 2], dtype="|u1", fill_value=7),
          bytes(range(16)))


def element(group, elem, vr, value):  # explicit VR little endian
    data = value.encode() if isinstance(value, str) else value
    if len(data) % 2:
        data += b"\0" if vr == "UI" else b" "
    if vr in ("OB", "OW", "UN", "SQ", "UT"):
        return struct.pack("<HH", group, elem) + vr.encode() + b"\0\0" + struct.pack("<I", len(data)) + data
    return struct.pack("<HH", group, elem) + vr.encode() + struct.pack("<H", len(data)) + data


def us(v):
    return struct.pack("<H", v)


def ct_slice(z, instance, k, rows=4, cols=4):
    sop, root = "1.2.840.10008.5.1.4.1.1.2", "1.2.826.0.1.3680043.9.7777"
    uid = f"{root}.{instance}"
    meta = (element(2, 1, "OB", b"\0\1") + element(2, 2, "UI", sop) + element(2, 3, "UI", uid)
            + element(2, 0x10, "UI", "1.2.840.10008.1.2.1") + element(2, 0x12, "UI", root))
    meta = element(2, 0, "UL", struct.pack("<I", len(meta))) + meta
    pixels = b"".join(struct.pack("<h", k * 16 + i) for i in range(rows * cols))
    data = (element(8, 0x16, "UI", sop) + element(8, 0x18, "UI", uid) + element(8, 0x60, "CS", "CT")
            + element(0x20, 0xD, "UI", root + ".1") + element(0x20, 0xE, "UI", root + ".2")
            + element(0x20, 0x13, "IS", str(instance)) + element(0x20, 0x32, "DS", f"0\\0\\{z:g}")
            + element(0x20, 0x37, "DS", "1\\0\\0\\0\\1\\0") + element(0x28, 2, "US", us(1))
            + element(0x28, 4, "CS", "MONOCHROME2") + element(0x28, 0x10, "US", us(rows))
            + element(0x28, 0x11, "US", us(cols)) + element(0x28, 0x30, "DS", "1\\1")
            + element(0x28, 0x100, "US", us(16)) + element(0x28, 0x101, "US", us(16))
            + element(0x28, 0x102, "US", us(15)) + element(0x28, 0x103, "US", us(1))
            + element(0x28, 0x1052, "DS", "-1024") + element(0x28, 0x1053, "DS", "1")
            + element(0x7FE0, 0x10, "OW", pixels))
    return b"\0" * 128 + b"DICM" + meta + data


series = {"one_slice": [ct_slice(0.0, 1, 0)],
          "two_slices": [ct_slice(0.0, 1, 0), ct_slice(2.0, 2, 1)],
          "two_slices_reversed": [ct_slice(2.0, 2, 1), ct_slice(0.0, 1, 0)]}
for name, slices in series.items():  # fuzz/fuzz_dicom.cpp: slices separated by "SVX|"
    with open(out("dicom", name), "wb") as f:
        f.write(b"SVX|".join(slices))
