#!/usr/bin/env python3
"""Reference checksums for tests/io/real_volumes_test.cpp, computed without svx.

Decompresses each shipped volume with Python's own gzip/zlib, locates the voxel data by the
format's header (NIfTI: vox_offset at byte 108; MetaImage: the whole .zraw is one zlib stream),
cuts boxes out with plain index arithmetic (x fastest, then y, then z) and prints zlib.crc32 of
the box bytes together with the byte sum. Run from the repository root:

    python3 tests/io/reference_checksums.py

and paste the numbers into the test when the boxes change.
"""
import gzip
import os
import struct
import zlib

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "data")


def nifti_u8(name):
    d = gzip.open(os.path.join(DATA, name)).read()
    dims = struct.unpack("<8h", d[40:56])[1:4]
    vox_offset = int(struct.unpack("<f", d[108:112])[0])
    return dims, d[vox_offset:]


def metaimage_zraw(name, dims):
    return dims, zlib.decompress(open(os.path.join(DATA, name), "rb").read())


def box_bytes(dims, data, lo, hi):
    nx, ny, _ = dims
    out = bytearray()
    for z in range(lo[2], hi[2]):
        for y in range(lo[1], hi[1]):
            start = (z * ny + y) * nx
            out += data[start + lo[0]:start + hi[0]]
    return bytes(out)


def report(label, dims, data, boxes):
    for lo, hi in boxes:
        b = box_bytes(dims, data, lo, hi)
        print(f"{label} lo={lo} hi={hi}: crc32=0x{zlib.crc32(b):08x} sum={sum(b)} n={len(b)}")


# Per volume: a full z-slice, a small interior box, a box touching the far corner, a late slab
# and an early slab (the test reads them in that order, so the compressed readers must seek
# backwards), and the whole volume. Boxes are [lo, hi) in voxels, chosen to hold non-zero data.
BOXES = {
    "bonsai.nii.gz": [
        ((0, 0, 128), (256, 256, 129)),
        ((100, 90, 110), (137, 119, 121)),
        ((160, 150, 200), (256, 256, 256)),
        ((0, 0, 226), (256, 256, 236)),
        ((0, 0, 3), (256, 256, 9)),
        ((0, 0, 0), (256, 256, 256)),
    ],
    "torsoLabel.nii.gz": [
        ((0, 0, 60), (384, 320, 61)),
        ((150, 120, 50), (230, 200, 70)),
        ((250, 200, 70), (384, 320, 89)),
        ((0, 0, 80), (384, 320, 89)),
        ((0, 0, 14), (384, 320, 20)),
        ((0, 0, 0), (384, 320, 89)),
    ],
    "frogtissue.mhd": [
        ((0, 0, 68), (500, 470, 69)),
        ((166, 156, 45), (203, 185, 56)),
        ((300, 250, 90), (500, 470, 136)),
        ((0, 0, 130), (500, 470, 136)),
        ((0, 0, 1), (500, 470, 5)),
        ((0, 0, 0), (500, 470, 136)),
    ],
}


if __name__ == "__main__":
    for name in ("bonsai.nii.gz", "torsoLabel.nii.gz"):
        dims, data = nifti_u8(name)
        report(name, dims, data, BOXES[name])
    dims, data = metaimage_zraw("frogtissue.zraw", (500, 470, 136))
    report("frogtissue.mhd", dims, data, BOXES["frogtissue.mhd"])
    # The torso label tiled twice along z (the re-tiling test writes exactly this raw file):
    # a box straddling the seam between z = 88 and z = 89.
    dims, data = nifti_u8("torsoLabel.nii.gz")
    tiled_dims = (dims[0], dims[1], 2 * dims[2])
    tiled = data[: dims[0] * dims[1] * dims[2]] * 2
    report("torso x2 raw", tiled_dims, tiled,
           [((50, 60, 80), (300, 250, 100)), ((0, 0, 88), (tiled_dims[0], tiled_dims[1], 90))])
