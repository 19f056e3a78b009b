#!/usr/bin/python3
"""Writes the OpenVDB test fixtures in assets/vdb/ and checks them.

Run:  apt-get install python3-openvdb python3-numpy
      /usr/bin/python3 assets/vdb/make_fixtures.py

The fixtures are written by OpenVDB itself (Debian's pyopenvdb, OpenVDB 10.0,
file format 224) so that a from-scratch reader can be tested against the real
library's output.  The outputs are committed; CI never needs pyopenvdb.  The
script is deterministic: it uses no randomness, and it overwrites the random
UUID OpenVDB puts in every file header with a fixed one (uuid5 of the file
name), so rerunning it reproduces every file byte for byte.

All grids are float grids of grid class "fog volume", background 0, tree
configuration 5-4-3 (Tree_float_5_4_3), unless stated.

Files
-----
blob_float.vdb      grid "density": a smooth blob on the 24^3 index block
                    i, j, k in 0..23.  v = 2 * max(0, 1 - r^2) * (1 + 0.5 i/23),
                    r = |(i, j, k) - 11.5| / 12 (Euclidean).  The (1 + 0.5 i/23)
                    factor makes +x denser so that axis mix-ups show.
                    Voxel (i, j, k) has its centre at world -1 + (i + 0.5) / 12
                    (per axis): scale s = 2/24, translation -1 + s/2.
blob_twin.vol       the same 24^3 values (zeros included) as a Mitsuba .vol
                    (x = i fastest, box [-1, 1]^3): the two must render alike.
blob_half.vdb       the same values written as 16-bit halves (saveFloatAsHalf)
                    at a shifted, partly negative index origin: blob voxel
                    (i, j, k) is stored at (i - 37, j + 5, k - 100); the
                    translation is changed so every voxel keeps its world
                    position (to rounding, about 1e-16).
two_grids.vdb       grids "density" (the blob) and "temperature"
                    (300 + 1700 v / vmax kelvin where v > 0, 0 elsewhere), same
                    index layout and transform.
nonuniform_scale.vdb  the blob with world = index * (2/24, 1/24, 3/24)
                    + (0.25, -0.5, 0.1): OpenVDB writes a ScaleTranslateMap.
tiles.vdb           grid "density" made mostly of tiles: an active 128^3 tile
                    (upper internal node level), active 8^3 tiles (lower
                    internal node level, one at negative indices), one INACTIVE
                    8^3 tile holding 0.5 (OpenVDB's getValue returns 0.5 there;
                    it is not part of the active set), a 5^3 cube of leaf
                    voxels and 4 inactive leaf voxels holding 0.5.
                    Grid "density_dense" holds the very same values, as leaf
                    voxels only (no tiles), inside two boxes (see DENSE_BOXES);
                    outside them it is background.  (The whole 128^3 tile as
                    leaves would be about 1 MB, over the budget.)
plume.vdb           grids "density" (0..2) and "temperature" (kelvin, ~330 to
                    ~2000, 0 where the density is 0; both grids have the same
                    active voxels): a rising column that opens into a mushroom
                    cap, with hash-based value noise.  Block of 41 x 61 x 41
                    voxels from index (-20, 0, -20), so x and z straddle 0 (four
                    root children); world = index / 30 + (0, -1, 0), i.e. the
                    block's voxel centres span x, z in [-2/3, 2/3], y in [-1, 1].
blob_zip.vdb        blob_float.vdb re-encoded with zlib + active-mask compression
                    (flags 3), blob_mask.vdb with active-mask compression only
                    (flags 2: what an OpenVDB built without Blosc writes for a
                    fog volume, as it never zips fog volumes), blob_raw.vdb with
                    no compression at all (flags 0: every node buffer written in
                    full, mask code 6).
                    pyopenvdb cannot choose the codec (it always writes Blosc +
                    active mask, flags 6), so this script re-encodes the file
                    itself, with the same layout OpenVDB uses, and checks that
                    OpenVDB reads the result back identically.
rotated.vdb         error fixture: grid "density" (float, a 2^3 block of 1.0 at
                    index (0,0,0)..(1,1,1)) whose transform is an AffineMap
                    with a real rotation (30 degrees about z, voxel size 0.1,
                    translation (0.25, -0.5, 0.1)).  A reader limited to
                    scale + translation must refuse it, naming the map.
vector.vdb          error fixture: a Vec3SGrid "velocity" (one active voxel
                    (1, 2, 3) at index (0,0,0), tree Tree_vec3s_5_4_3) followed
                    by a float grid "density" (one active voxel 1.0 at (0,0,0)).
                    Reading "velocity" as a scalar grid must fail naming its
                    type; "density" reads normally.
                    (rotated.vdb and vector.vdb are listed under
                    "error_fixtures" in manifest.json, not under "files": this
                    script's byte parser handles only float trees and the
                    scale-translate maps, so they get no "file_layout".)
velocity.vdb        two Vec3SGrids (background (0,0,0)) with the same values:
                    "vel_centred" (Tree_vec3s_5_4_3, class unknown, vector
                    type contravariant relative, as volscope writes a
                    velocity) and "vel_staggered_half" (saved as half,
                    Tree_vec3s_5_4_3_HalfFloat, class staggered, vector type
                    left unset, i.e. invariant).  Every voxel
                    of the block VEC_ORIGIN + (a, b, c), (a, b, c) < VEC_DIMS,
                    is active with vec_value(a, b, c) (halves are exact for
                    these values), the one at (a, b, c) = VEC_ZERO_AT active
                    with (0, 0, 0); voxel VEC_INACTIVE_AT is inactive holding
                    VEC_INACTIVE_VALUE.  The block straddles leaf boundaries
                    in x and z but stays in one upper internal node (each
                    upper node costs 8 KB of masks: the file stays ~20 KB).  Listed under "vector_fixtures" in
                    manifest.json (the byte parser handles float trees only).
manifest.json       for every file and grid, what OpenVDB reports after reading
                    the file back (counts, bounds, transform, min/max, tiles per
                    depth, probe values) and what this script's own parser found
                    in the bytes (compression flags, map type and members, node
                    counts, per-node mask-compression codes, codec chunk kinds).
README.md           a table of the files; generated by this script.

Self-checks run on every invocation: every grid is read back by OpenVDB and
compared with the values it was made from; this script's byte-level parser
decodes every file and its values are compared against OpenVDB's accessor; the
Blosc files are re-encoded by the parser's writer and must equal OpenVDB's
bytes exactly.
"""

import ctypes
import ctypes.util
import hashlib
import json
import os
import re
import struct
import sys
import uuid
import zlib
from collections import Counter

import numpy as np
import pyopenvdb as vdb

HERE = os.path.dirname(os.path.abspath(__file__))

# OpenVDB's per-grid compression flags (io/Compression.h).
COMPRESS_NONE, COMPRESS_ZIP, COMPRESS_ACTIVE_MASK, COMPRESS_BLOSC = 0, 1, 2, 4
HALF_SUFFIX = "_HalfFloat"
FILE_META = {"generator": "volscope assets/vdb/make_fixtures.py"}


def compression_name(flags):
    """The text OpenVDB writes into the "file_compression" grid metadata."""
    if flags == COMPRESS_NONE:
        return "none"
    words = []
    if flags & COMPRESS_ZIP:
        words.append("zip")
    if flags & COMPRESS_BLOSC:
        words.append("blosc")
    if flags & COMPRESS_ACTIVE_MASK:
        words.append("active values")
    return " + ".join(words)


# ---------------------------------------------------------------------------
# Fields
# ---------------------------------------------------------------------------

N = 24
S = 2.0 / 24.0
T0 = -1.0 + S / 2.0
HALF_SHIFT = (-37, 5, -100)


def blob_values():
    """The 24^3 blob, array indexed [i, j, k] (x, y, z), float32."""
    c = np.arange(N, dtype=np.float64)
    i, j, k = np.meshgrid(c, c, c, indexing="ij")
    r2 = ((i - 11.5) ** 2 + (j - 11.5) ** 2 + (k - 11.5) ** 2) / 144.0
    v = np.maximum(0.0, 1.0 - r2) * 2.0 * (1.0 + 0.5 * i / 23.0)
    return v.astype(np.float32)


def hash01(ix, iy, iz, seed):
    """Integer lattice hash to [0, 1): int64 arrays in, float64 out."""
    m = 0xFFFFFFFF
    x = (ix & m).astype(np.uint32)
    y = (iy & m).astype(np.uint32)
    z = (iz & m).astype(np.uint32)
    h = (x * np.uint32(0x8DA6B343)) ^ (y * np.uint32(0xD8163841)) ^ (z * np.uint32(0xCB1AB31F))
    h ^= np.uint32(seed)
    h ^= h >> np.uint32(16)
    h *= np.uint32(0x7FEB352D)
    h ^= h >> np.uint32(15)
    h *= np.uint32(0x846CA68B)
    h ^= h >> np.uint32(16)
    return h.astype(np.float64) / 4294967296.0


def value_noise(x, y, z, seed):
    """Trilinear value noise with smoothstep weights, values in [0, 1)."""
    fx, fy, fz = np.floor(x), np.floor(y), np.floor(z)
    ix, iy, iz = fx.astype(np.int64), fy.astype(np.int64), fz.astype(np.int64)
    ux, uy, uz = x - fx, y - fy, z - fz
    ux, uy, uz = ux * ux * (3 - 2 * ux), uy * uy * (3 - 2 * uy), uz * uz * (3 - 2 * uz)
    out = np.zeros_like(x)
    for dx in (0, 1):
        wx = ux if dx else 1 - ux
        for dy in (0, 1):
            wy = uy if dy else 1 - uy
            for dz in (0, 1):
                wz = uz if dz else 1 - uz
                out += wx * wy * wz * hash01(ix + dx, iy + dy, iz + dz, seed)
    return out


def fbm(x, y, z):
    """Three octaves of value noise, roughly in [0, 1]."""
    total, amp, freq, norm = 0.0, 1.0, 1.0, 0.0
    for octave in range(3):
        total = total + amp * value_noise(x * freq, y * freq, z * freq, 0x9E3779B9 + octave)
        norm += amp
        amp *= 0.5
        freq *= 2.03
    return total / norm


PLUME_RES = (41, 61, 41)  # voxels along x, y, z
PLUME_ORIGIN = (-20, 0, -20)  # index of the first voxel: x and z straddle 0, y starts at 0
PLUME_S = 1.0 / 30.0
PLUME_T = (0.0, -1.0, 0.0)  # world = index / 30 + (0, -1, 0): x, z in [-2/3, 2/3], y in [-1, 1]


def plume_values():
    """Density and temperature of the plume, arrays [i, j, k] from PLUME_ORIGIN."""
    axes = [(np.arange(n, dtype=np.float64) + o) * PLUME_S + t
            for n, o, t in zip(PLUME_RES, PLUME_ORIGIN, PLUME_T)]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    h = np.clip((y + 1.0) / 2.0, 0.0, 1.0)  # 0 at the ground, 1 at the top
    rxz = np.sqrt(x * x + z * z)

    def bump(q):
        return np.clip(1.0 - q * q, 0.0, 1.0)

    # Stem: a column that widens slowly with height and fades in at the ground.
    stem = bump(rxz / (0.09 + 0.12 * h)) * np.clip(h / 0.04, 0, 1) * np.clip((0.84 - h) / 0.1, 0, 1)
    # Cap: a rolling torus plus a flattened dome above it.
    yc = 0.52
    torus = bump(np.sqrt((rxz - 0.36) ** 2 + ((y - yc) * 1.2) ** 2) / 0.19)
    dome = bump(np.sqrt((rxz / 0.45) ** 2 + ((y - yc - 0.12) / 0.22) ** 2))
    # A low dust skirt around the foot of the column.
    skirt = 0.7 * bump(np.sqrt((rxz - 0.24) ** 2 + ((y + 0.92) * 1.5) ** 2) / 0.1)
    shape = np.maximum.reduce([stem, torus, dome, skirt])

    # Noise advected upward a little so the detail looks like rising puffs;
    # it both modulates the density and eats into the edges (wisps).
    n = fbm(x * 6.0 + 11.3, y * 6.0 - 2.0 * h + 3.1, z * 6.0 + 7.7)
    density = 2.0 * np.clip(shape * (2.2 * n - 0.35) - 0.45 * (1.0 - shape), 0.0, 1.0)
    density[density < 0.01] = 0.0

    heat = np.exp(-2.6 * h) * np.exp(-((rxz / (0.14 + 0.4 * h)) ** 2)) * (0.9 + 0.2 * n)
    temperature = np.where(density > 0.0, 300.0 + 1850.0 * heat, 0.0)
    return density.astype(np.float32), temperature.astype(np.float32)


# tiles.vdb: index boxes (inclusive min, inclusive max) and values.
TILE_128 = ((0, 0, 0), (127, 127, 127), 0.25)
TILES_8_ACTIVE = [
    ((128, 0, 0), (135, 7, 7), 0.75),
    ((136, 8, 8), (143, 15, 15), 1.5),
    ((-8, -16, 0), (-1, -9, 7), 1.25),
]
TILE_8_INACTIVE = ((144, 0, 0), (151, 7, 7), 0.5)
CUBE_MIN = (130, 20, 3)  # 5^3 leaf voxels, value 0.1 + 0.01 * (a + 5 b + 25 c)
INACTIVE_VOXELS = [((135, 20 + b, 3), 0.5) for b in range(4)]
DENSE_BOXES = [((112, 0, 0), (151, 31, 15)), ((-8, -16, 0), (-1, -9, 7))]


def cube_value(a, b, c):
    return 0.1 + 0.01 * (a + 5 * b + 25 * c)


# ---------------------------------------------------------------------------
# Building grids with pyopenvdb
# ---------------------------------------------------------------------------


def uniform_transform(s, t=None):
    """UniformScaleMap, or UniformScaleTranslateMap when t is given (exact members)."""
    xf = vdb.createLinearTransform(s)
    if t is not None:
        xf.translate(t)
    return xf


def scale_translate_transform(s3, t):
    xf = vdb.createLinearTransform(1.0)
    xf.scale(s3)
    xf.translate(t)
    return xf


def new_grid(name, xf):
    g = vdb.FloatGrid(0.0)
    g.name = name
    g.gridClass = vdb.GridClass.FOG_VOLUME
    g.transform = xf
    return g


def grid_from_array(name, values, origin, xf):
    g = new_grid(name, xf)
    # Voxels equal to the background (0) stay inactive.  (Constant 8^3 blocks
    # would become tiles; the fields here have none that are non-zero.)
    g.copyFromArray(values, ijk=origin, tolerance=0)
    return g


def build_tiles_grids(xf):
    g = new_grid("density", xf)
    lo, hi, v = TILE_128
    g.fill(lo, hi, v, True)
    for lo, hi, v in TILES_8_ACTIVE:
        g.fill(lo, hi, v, True)
    lo, hi, v = TILE_8_INACTIVE
    g.fill(lo, hi, v, False)
    acc = g.getAccessor()
    for c in range(5):
        for b in range(5):
            for a in range(5):
                ijk = (CUBE_MIN[0] + a, CUBE_MIN[1] + b, CUBE_MIN[2] + c)
                acc.setValueOn(ijk, cube_value(a, b, c))
    for ijk, v in INACTIVE_VOXELS:
        acc.setValueOff(ijk, v)

    # Voxel-by-voxel copy with an accessor: setValue never prunes, so every
    # voxel stays in a leaf (copyFromArray would fold constant leaves into tiles).
    d = new_grid("density_dense", xf)
    dacc = d.getAccessor()
    for lo, hi in DENSE_BOXES:
        for x in range(lo[0], hi[0] + 1):
            for y in range(lo[1], hi[1] + 1):
                for z in range(lo[2], hi[2] + 1):
                    val, on = acc.probeValue((x, y, z))
                    if on:
                        dacc.setValueOn((x, y, z), val)
                    elif val != 0.0:
                        dacc.setValueOff((x, y, z), val)
    return g, d


# ---------------------------------------------------------------------------
# Blosc through ctypes (the same libblosc OpenVDB links against)
# ---------------------------------------------------------------------------

_blosc = ctypes.CDLL(ctypes.util.find_library("blosc") or "libblosc.so.1")
_blosc.blosc_compress_ctx.restype = ctypes.c_int
_blosc.blosc_compress_ctx.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_size_t, ctypes.c_size_t,
                                      ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t,
                                      ctypes.c_char_p, ctypes.c_size_t, ctypes.c_int]
_blosc.blosc_decompress_ctx.restype = ctypes.c_int
_blosc.blosc_decompress_ctx.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
BLOSC_MAX_OVERHEAD = 16


def blosc_compress(raw):
    """As io::bloscToStream: clevel 9, byte shuffle, typesize 4, LZ4, one block."""
    n = len(raw)
    dst = ctypes.create_string_buffer(n + BLOSC_MAX_OVERHEAD)
    src = ctypes.create_string_buffer(bytes(raw), max(n, 1))
    out = _blosc.blosc_compress_ctx(9, 1, 4, n, src, dst, n + BLOSC_MAX_OVERHEAD, b"lz4", n, 1)
    return dst.raw[:out] if out > 0 else None


def blosc_decompress(frame, nbytes):
    nbytes_in_header = struct.unpack_from("<I", frame, 4)[0]
    dst = ctypes.create_string_buffer(max(nbytes_in_header, nbytes, 1))
    src = ctypes.create_string_buffer(bytes(frame), len(frame))
    got = _blosc.blosc_decompress_ctx(src, dst, max(nbytes_in_header, nbytes, 1), 1)
    if got < 0:
        raise ValueError("blosc_decompress failed")
    return dst.raw[:got]


def blosc_header(frame):
    """Fields of a Blosc 1 frame header (16 bytes)."""
    version, versionlz, flags, typesize, nbytes, blocksize, cbytes = struct.unpack_from("<BBBBIII", frame)
    codec = {0: "blosclz", 1: "lz4", 2: "snappy", 3: "zlib", 4: "zstd"}.get(flags >> 5, "?")
    return {"version": version, "versionlz": versionlz, "flags": flags, "typesize": typesize,
            "nbytes": nbytes, "blocksize": blocksize, "cbytes": cbytes, "codec": codec,
            "shuffle": bool(flags & 1), "bitshuffle": bool(flags & 4), "memcpyed": bool(flags & 2),
            "dont_split": bool(flags & 0x10)}


# ---------------------------------------------------------------------------
# A byte-level reader and writer of the .vdb layout (float 5-4-3 trees only)
# ---------------------------------------------------------------------------


class Cursor:
    def __init__(self, data, pos=0):
        self.data, self.pos = data, pos

    def take(self, n):
        if n < 0 or self.pos + n > len(self.data):
            raise ValueError("read of %d bytes at %d runs past the end" % (n, self.pos))
        b = self.data[self.pos:self.pos + n]
        self.pos += n
        return b

    def unpack(self, fmt):
        vals = struct.unpack("<" + fmt, self.take(struct.calcsize("<" + fmt)))
        return vals if len(vals) > 1 else vals[0]

    def string(self):
        return self.take(self.unpack("I")).decode("utf-8")


def pack_string(s):
    b = s.encode("utf-8")
    return struct.pack("<I", len(b)) + b


def parse_metamap(c):
    entries = []
    for _ in range(c.unpack("i")):
        name, type_name = c.string(), c.string()
        entries.append([name, type_name, c.take(c.unpack("I"))])
    return entries


def pack_metamap(entries):
    out = struct.pack("<i", len(entries))
    for name, type_name, raw in entries:
        out += pack_string(name) + pack_string(type_name) + struct.pack("<I", len(raw)) + raw
    return out


def decode_meta_value(type_name, raw):
    fmt = {"bool": "?", "int32": "i", "int64": "q", "float": "f", "double": "d",
           "vec3i": "3i", "vec3s": "3f", "vec3d": "3d"}.get(type_name)
    if type_name == "string":
        return raw.decode("utf-8")
    if fmt:
        v = struct.unpack("<" + fmt, raw)
        return list(v) if len(v) > 1 else v[0]
    if type_name == "__delayedload":
        return decode_delayed_load(raw)
    return {"raw_bytes": len(raw)}


def decode_delayed_load(raw):
    """io::DelayedLoadMetadata: per-leaf mask-compression codes and chunk sizes."""
    if not raw:
        return {"count": 0}
    c = Cursor(raw)
    count = c.unpack("I")
    out = {"count": count}
    nb = c.unpack("I")
    if nb > 0:
        out["mask_codes_stored_as"] = "blosc"
        codes = blosc_decompress(c.take(nb), count)[:count]
    else:
        out["mask_codes_stored_as"] = "raw"
        codes = c.take(count)
    out["mask_codes"] = list(struct.unpack("<%db" % count, codes))
    nb = c.unpack("I")
    if nb == 0xFFFFFFFF:
        out["sizes_stored_as"] = "absent"
    else:
        if nb > 0:
            out["sizes_stored_as"] = "blosc"
            sizes = blosc_decompress(c.take(nb), 8 * count)[:8 * count]
        else:
            out["sizes_stored_as"] = "raw"
            sizes = c.take(8 * count)
        out["sizes"] = list(struct.unpack("<%dq" % count, sizes))
    return out


def pack_delayed_load(codes, sizes):
    """Uncompressed form (what an OpenVDB built without Blosc writes)."""
    out = struct.pack("<II", len(codes), 0) + struct.pack("<%db" % len(codes), *codes)
    if sizes is None:
        out += struct.pack("<I", 0xFFFFFFFF)
    else:
        out += struct.pack("<I", 0) + struct.pack("<%dq" % len(sizes), *sizes)
    return out


MAP_FIELDS = {
    "UniformScaleMap": ["scale", "voxel_size", "scale_inverse", "inv_scale_sqr", "inv_twice_scale"],
    "ScaleMap": ["scale", "voxel_size", "scale_inverse", "inv_scale_sqr", "inv_twice_scale"],
    "UniformScaleTranslateMap": ["translation", "scale", "voxel_size", "scale_inverse",
                                 "inv_scale_sqr", "inv_twice_scale"],
    "ScaleTranslateMap": ["translation", "scale", "voxel_size", "scale_inverse",
                          "inv_scale_sqr", "inv_twice_scale"],
    "TranslationMap": ["translation"],
}


def parse_map(c):
    type_name = c.string()
    if type_name not in MAP_FIELDS:
        raise ValueError("map type %r not handled by this script" % type_name)
    start = c.pos
    fields = {f: list(c.unpack("3d")) for f in MAP_FIELDS[type_name]}
    return {"type": type_name, "fields": fields, "raw": c.data[start:c.pos]}


def bits(raw):
    return np.unpackbits(np.frombuffer(raw, dtype=np.uint8), bitorder="little").astype(bool)


def pack_bits(mask):
    return np.packbits(mask.astype(np.uint8), bitorder="little").tobytes()


def mask_compress(values, value_mask, child_mask, background):
    """Port of io::MaskCompress: (code, [inactive0, inactive1])."""
    bg = np.float32(background)
    pick = ~value_mask if child_mask is None else (~value_mask & ~child_mask)
    rest = values[pick]
    uniq = []
    while rest.size and len(uniq) < 3:
        uniq.append(rest[0])
        rest = rest[rest != rest[0]]
    iv = [bg, bg]
    for t in range(min(len(uniq), 2)):
        iv[t] = uniq[t]
    code = 0
    if len(uniq) == 1:
        if iv[0] != bg:
            code = 1 if iv[0] == -bg else 2
    elif len(uniq) == 2:
        if iv[0] != bg and iv[1] != bg:
            code = 5
        elif iv[1] == bg:
            code = 3 if iv[0] == -bg else 4
        elif iv[0] == bg:
            iv = [iv[1], iv[0]]
            code = 3 if iv[0] == -bg else 4
    elif len(uniq) > 2:
        code = 6
    return code, iv


class Stats:
    """Counts of what the parser met: chunk kinds, mask codes per node level."""

    def __init__(self):
        self.chunks = Counter()
        self.blosc_headers = Counter()
        self.codes = {"upper_internal": Counter(), "lower_internal": Counter(), "leaf": Counter()}

    def as_json(self):
        return {"chunks": dict(sorted(self.chunks.items())),
                "blosc_frame_headers": [dict(json.loads(k), frames=v) for k, v in sorted(self.blosc_headers.items())],
                "mask_codes": {k: {str(c): n for c, n in sorted(v.items())} for k, v in self.codes.items()}}


def read_chunk(c, nbytes, flags, stats):
    if flags & (COMPRESS_BLOSC | COMPRESS_ZIP):
        codec = "blosc" if flags & COMPRESS_BLOSC else "zip"
        n = c.unpack("q")
        if n <= 0:
            if -n != nbytes:
                raise ValueError("stored chunk of %d bytes, expected %d" % (-n, nbytes))
            stats.chunks[codec + ": stored uncompressed (negative size)"] += 1
            return c.take(-n)
        frame = c.take(n)
        if codec == "zip":
            stats.chunks["zip: deflated"] += 1
            raw = zlib.decompress(frame)
        else:
            h = blosc_header(frame)
            stats.chunks["blosc: frame" + (" (memcpyed inside)" if h["memcpyed"] else "")] += 1
            key = {k: h[k] for k in ("version", "versionlz", "flags", "typesize", "codec", "shuffle",
                                     "memcpyed", "dont_split")}
            key["nbytes_zero"] = h["nbytes"] == 0
            stats.blosc_headers[json.dumps(key, sort_keys=True)] += 1
            raw = blosc_decompress(frame, nbytes)
        if len(raw) != nbytes:
            raise ValueError("chunk decoded to %d bytes, expected %d" % (len(raw), nbytes))
        return raw
    stats.chunks["none: raw bytes"] += 1
    return c.take(nbytes)


def read_values(c, n, value_mask, flags, half, background, stats, level):
    """Port of io::readCompressedValues for format >= 222: float32[n]."""
    code = c.unpack("b")
    stats.codes[level][code] += 1
    bg = np.float32(background)
    inactive0 = bg if code == 0 else -bg
    inactive1 = bg
    if code in (2, 4, 5):
        inactive0 = np.float32(c.unpack("f"))  # always 4 bytes, even for half grids
        if code == 5:
            inactive1 = np.float32(c.unpack("f"))
    selection = bits(c.take(n // 8)) if code in (3, 4, 5) else np.zeros(n, bool)
    count = int(value_mask.sum()) if (flags & COMPRESS_ACTIVE_MASK and code != 6) else n
    esize = 2 if half else 4
    # io::HalfReader/HalfWriter skip an empty buffer entirely (no size prefix,
    # no frame); a float buffer of 0 values is still written as a chunk.
    raw = b"" if (half and count == 0) else read_chunk(c, count * esize, flags, stats)
    stored = np.frombuffer(raw, dtype="<f2" if half else "<f4").astype(np.float32)
    if count == n:
        return stored.copy(), code
    values = np.where(selection, inactive1, inactive0).astype(np.float32)
    values[value_mask] = stored
    return values, code


def encode_chunk(raw, flags):
    """Returns (bytes written, chunk size counted in DelayedLoadMetadata)."""
    if flags & COMPRESS_BLOSC:
        frame = blosc_compress(raw)
        if frame is None:
            return struct.pack("<q", -len(raw)) + raw, len(raw) + 8
        return struct.pack("<q", len(frame)) + frame, len(frame) + 8
    if flags & COMPRESS_ZIP:
        z = zlib.compress(raw, -1)
        if len(z) < len(raw):
            return struct.pack("<q", len(z)) + z, len(z) + 8
        return struct.pack("<q", -len(raw)) + raw, len(raw) + 8
    return raw, len(raw)


def encode_values(values, value_mask, child_mask, flags, half, background):
    """Port of io::writeCompressedValues: (bytes, mask code, delayed-load size)."""
    if child_mask is not None:
        values = np.where(child_mask, np.float32(0), values).astype(np.float32)
    out = b""
    if not flags & COMPRESS_ACTIVE_MASK:
        code, data = 6, values
        out += struct.pack("<b", 6)
    else:
        code, iv = mask_compress(values, value_mask, child_mask, background)
        out += struct.pack("<b", code)
        if code in (2, 4, 5):
            trunc = (lambda v: np.float32(np.float16(v))) if half else np.float32
            out += struct.pack("<f", trunc(iv[0]))
            if code == 5:
                out += struct.pack("<f", trunc(iv[1]))
        if code == 6:
            data = values
        else:
            data = values[value_mask]
            if code in (3, 4, 5):
                out += pack_bits(~value_mask & (values == iv[1]))
    if half and data.size == 0:
        return out, code, 8  # HalfWriter writes nothing; DelayedLoadMetadata still counts 0 + 8
    raw = data.astype("<f2" if half else "<f4").tobytes()
    chunk, size = encode_chunk(raw, flags)
    return out + chunk, code, size


def child_origin(origin, log2, child_total, offset):
    m = (1 << log2) - 1
    return (origin[0] + (((offset >> (2 * log2)) & m) << child_total),
            origin[1] + (((offset >> log2) & m) << child_total),
            origin[2] + ((offset & m) << child_total))


NODE_LEVELS = [(5, 7, "upper_internal"), (4, 3, "lower_internal")]


def parse_internal(c, level, origin, flags, half, background, stats, leaves):
    log2, child_total, name = NODE_LEVELS[level]
    n = 1 << (3 * log2)
    child_mask = bits(c.take(n // 8))
    value_mask = bits(c.take(n // 8))
    values, code = read_values(c, n, value_mask, flags, half, background, stats, name)
    node = {"level": name, "origin": origin, "child_mask": child_mask, "value_mask": value_mask,
            "values": values, "children": []}
    for off in np.nonzero(child_mask)[0]:
        o = child_origin(origin, log2, child_total, int(off))
        if level == 0:
            node["children"].append(parse_internal(c, 1, o, flags, half, background, stats, leaves))
        else:
            leaf = {"level": "leaf", "origin": o, "value_mask": bits(c.take(64))}
            node["children"].append(leaf)
            leaves.append(leaf)
    return node


def parse_grid(c, file_version):
    g = {"unique_name": c.string(), "type": c.string(), "instance_parent": c.string()}
    g["grid_pos"], g["block_pos"], g["end_pos"] = c.unpack("3q")
    if g["instance_parent"]:
        raise ValueError("instanced grids are not handled by this script")
    if c.pos != g["grid_pos"]:
        raise ValueError("grid_pos %d, cursor at %d" % (g["grid_pos"], c.pos))
    half = g["type"].endswith(HALF_SUFFIX)
    if g["type"].replace(HALF_SUFFIX, "") != "Tree_float_5_4_3":
        raise ValueError("grid type %r not handled by this script" % g["type"])
    g["half"] = half
    g["compression"] = flags = c.unpack("I")
    g["meta"] = parse_metamap(c)
    g["map"] = parse_map(c)
    g["topology_pos"] = c.pos
    stats = Stats()
    g["buffer_count"] = c.unpack("i")
    g["background"] = bg = c.unpack("f")
    ntiles, nchildren = c.unpack("II")
    g["root_tiles"] = []
    for _ in range(ntiles):
        x, y, z, v, on = c.unpack("3if?")
        g["root_tiles"].append(((x, y, z), v, on))
    g["root_children"], leaves = [], []
    for _ in range(nchildren):
        o = c.unpack("3i")
        g["root_children"].append(parse_internal(c, 0, o, flags, half, bg, stats, leaves))
    if c.pos != g["block_pos"]:
        raise ValueError("block_pos %d, cursor at %d" % (g["block_pos"], c.pos))
    for leaf in leaves:
        mask = bits(c.take(64))
        if not np.array_equal(mask, leaf["value_mask"]):
            raise ValueError("leaf %s: buffer mask differs from topology mask" % (leaf["origin"],))
        leaf["values"], _ = read_values(c, 512, mask, flags, half, bg, stats, "leaf")
    if c.pos != g["end_pos"]:
        raise ValueError("end_pos %d, cursor at %d" % (g["end_pos"], c.pos))
    g["leaves"], g["stats"] = leaves, stats
    return g


def parse_vdb(data):
    c = Cursor(data)
    f = {}
    f["magic"] = c.unpack("q")
    if f["magic"] != 0x56444220:
        raise ValueError("not a .vdb file")
    f["file_version"] = c.unpack("I")
    f["library_version"] = list(c.unpack("II"))
    f["has_grid_offsets"] = c.unpack("B")
    if f["file_version"] < 222 or not f["has_grid_offsets"]:
        raise ValueError("this script handles format >= 222 with grid offsets only")
    f["uuid"] = c.take(36).decode("ascii")
    f["meta"] = parse_metamap(c)
    f["grids"] = [parse_grid(c, f["file_version"]) for _ in range(c.unpack("i"))]
    if c.pos != len(data):
        raise ValueError("%d trailing bytes" % (len(data) - c.pos))
    return f


def encode_internal(node, level, flags, half, bg):
    out = pack_bits(node["child_mask"]) + pack_bits(node["value_mask"])
    vals, _, _ = encode_values(node["values"], node["value_mask"], node["child_mask"], flags, half, bg)
    out += vals
    for child in node["children"]:
        if level == 0:
            out += encode_internal(child, 1, flags, half, bg)
        else:
            out += pack_bits(child["value_mask"])
    return out


def encode_vdb(f, flags=None):
    """Serialise a parsed file, optionally with other compression flags.

    With flags=None every grid keeps its own flags and metadata; the result must
    then equal OpenVDB's bytes.  Otherwise "file_compression" and
    "file_delayed_load" are rewritten to match the new encoding."""
    out = struct.pack("<qI", f["magic"], f["file_version"]) + struct.pack("<II", *f["library_version"])
    out += struct.pack("<B", f["has_grid_offsets"]) + f["uuid"].encode("ascii")
    out += pack_metamap(f["meta"]) + struct.pack("<i", len(f["grids"]))
    for g in f["grids"]:
        gflags = g["compression"] if flags is None else flags
        half, bg = g["half"], g["background"]
        out += pack_string(g["unique_name"]) + pack_string(g["type"]) + pack_string(g["instance_parent"])
        grid_pos = len(out) + 24
        topo = struct.pack("<ifII", g["buffer_count"], bg, len(g["root_tiles"]), len(g["root_children"]))
        for (x, y, z), v, on in g["root_tiles"]:
            topo += struct.pack("<3if?", x, y, z, v, on)
        for node in g["root_children"]:
            topo += struct.pack("<3i", *node["origin"]) + encode_internal(node, 0, gflags, half, bg)
        buffers, codes, sizes = b"", [], []
        for leaf in g["leaves"]:
            vals, code, size = encode_values(leaf["values"], leaf["value_mask"], None, gflags, half, bg)
            buffers += pack_bits(leaf["value_mask"]) + vals
            codes.append(mask_compress(leaf["values"], leaf["value_mask"], None, bg)[0])
            sizes.append(size)
        meta = [list(e) for e in g["meta"]]
        if flags is not None:
            for e in meta:
                if e[0] == "file_compression":
                    e[2] = compression_name(gflags).encode("utf-8")
                if e[0] == "file_delayed_load":
                    has_sizes = gflags & (COMPRESS_BLOSC | COMPRESS_ZIP)
                    e[2] = pack_delayed_load(codes, sizes if has_sizes else None)
        else:
            # The stored per-leaf codes and sizes must be what this encoder computes.
            for name, type_name, raw in meta:
                if type_name == "__delayedload":
                    d = decode_delayed_load(raw)
                    if d.get("count", 0) and (d["mask_codes"] != codes or d.get("sizes", sizes) != sizes):
                        raise ValueError("file_delayed_load disagrees with the re-encoded leaves")
        head = struct.pack("<I", gflags) + pack_metamap(meta) + pack_string(g["map"]["type"]) + g["map"]["raw"]
        block_pos = grid_pos + len(head) + len(topo)
        end_pos = block_pos + len(buffers)
        out += struct.pack("<3q", grid_pos, block_pos, end_pos) + head + topo + buffers
    return out


# ---------------------------------------------------------------------------
# Writing, reading back, checking
# ---------------------------------------------------------------------------


def path_of(name):
    return os.path.join(HERE, name)


def fixed_uuid(name):
    return str(uuid.uuid5(uuid.NAMESPACE_URL, "volscope/assets/vdb/" + name))


def write_vdb(name, grids, meta=None):
    """pyopenvdb write, then the fixed UUID, then the byte-exact re-encode check."""
    path = path_of(name)
    m = dict(FILE_META)
    m["fixture"] = name
    m.update(meta or {})
    vdb.write(path, grids, metadata=m)
    data = bytearray(open(path, "rb").read())
    data[21:57] = fixed_uuid(name).encode("ascii")  # after magic, version, 2 x lib version, offsets flag
    open(path, "wb").write(data)
    f = parse_vdb(bytes(data))
    if encode_vdb(f) != bytes(data):
        raise AssertionError(name + ": re-encoding did not reproduce OpenVDB's bytes")
    return f


def transcode(src_name, dst_name, flags):
    f = parse_vdb(open(path_of(src_name), "rb").read())
    f["uuid"] = fixed_uuid(dst_name)
    for e in f["meta"]:
        if e[0] == "fixture":
            e[2] = dst_name.encode("utf-8")
    out = encode_vdb(f, flags)
    open(path_of(dst_name), "wb").write(out)
    f2 = parse_vdb(out)
    if encode_vdb(f2) != out:
        raise AssertionError(dst_name + ": not stable under re-encoding")
    return f2


def write_vol(name, values, bbox):
    xres, yres, zres = values.shape
    head = b"VOL" + bytes([3]) + struct.pack("<i3ii6f", 1, xres, yres, zres, 1, *bbox)
    data = np.ascontiguousarray(values.transpose(2, 1, 0)).astype("<f4").tobytes()  # x fastest
    open(path_of(name), "wb").write(head + data)


def read_back(name):
    grids, meta = vdb.readAll(path_of(name))
    return {g.name: g for g in grids}, meta


def dense(grid, lo, hi):
    a = np.zeros(tuple(h - l + 1 for l, h in zip(lo, hi)), dtype=np.float32)
    grid.copyToArray(a, ijk=lo)
    return a


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def check_values(grid, lo, expect, what):
    got = dense(grid, lo, tuple(l + s - 1 for l, s in zip(lo, expect.shape)))
    check(np.array_equal(got, expect), what + ": values differ from the source array")


def check_parser_against_openvdb(name, parsed, grids):
    """Every leaf and tile the parser decoded must match OpenVDB's accessor."""
    for pg in parsed["grids"]:
        g = grids[pg["unique_name"]]
        for leaf in pg["leaves"]:
            o = leaf["origin"]
            block = dense(g, o, (o[0] + 7, o[1] + 7, o[2] + 7))  # [x, y, z], leaf offset z fastest
            check(np.array_equal(block.reshape(-1), leaf["values"]),
                  "%s/%s: leaf %s decoded differently" % (name, g.name, o))
        acc = g.getAccessor()

        def walk(node, log2_levels):
            log2, ct, _ = NODE_LEVELS[log2_levels]
            for off in np.nonzero(~node["child_mask"])[0][:: 97 if log2 == 5 else 13]:
                o = child_origin(node["origin"], log2, ct, int(off))
                val, on = acc.probeValue(o)
                check(val == node["values"][off] and on == node["value_mask"][off],
                      "%s/%s: tile at %s decoded differently" % (name, g.name, o))
            for off in np.nonzero(node["value_mask"])[0]:
                o = child_origin(node["origin"], log2, ct, int(off))
                check(acc.probeValue(o) == (node["values"][off], True), "%s: active tile %s" % (name, o))
            if log2_levels == 0:
                for ch in node["children"]:
                    walk(ch, 1)

        for node in pg["root_children"]:
            walk(node, 0)


def tile_counts(grid):
    """Active tiles and voxels per tree depth (0 root, 1 upper, 2 lower, 3 leaf)."""
    on = Counter()
    on_voxels = 0
    for it in grid.iterOnValues():
        if it.count > 1:
            on[it.depth] += 1
        else:
            on_voxels += 1
    return on, on_voxels


def inactive_tiles(parsed_grid):
    """Inactive tiles whose value is not the background, per depth, from the parse."""
    out = Counter()
    bg = np.float32(parsed_grid["background"])

    def walk(node, depth):
        sel = ~node["child_mask"] & ~node["value_mask"] & (node["values"] != bg)
        if sel.any():
            out[depth] += int(sel.sum())
        for ch in node["children"]:
            if ch["level"] != "leaf":
                walk(ch, depth + 1)

    for node in parsed_grid["root_children"]:
        walk(node, 1)
    for _, v, on in parsed_grid["root_tiles"]:
        if not on and v != parsed_grid["background"]:
            out[0] += 1
    return out


def probe_points(grid, extra):
    """About 20 index points: bounds, outside, negative, active voxels, tiles."""
    (lo, hi) = grid.evalActiveVoxelBoundingBox()
    mid = tuple((a + b) // 2 for a, b in zip(lo, hi))
    pts = [tuple(lo), tuple(hi), mid,
           (lo[0] - 1, lo[1], lo[2]), (hi[0] + 1, hi[1], hi[2]), (hi[0] + 1, hi[1] + 1, hi[2] + 1),
           (0, 0, 0), (-1, -1, -1), (-4096, -4096, -4096), (4096, 0, -1), (-100000, 7, 3)]
    voxels, tiles = [], []
    for it in grid.iterOnValues():
        (voxels if it.count == 1 else tiles).append(it)
    voxels.sort(key=lambda it: it.min)
    for t in range(9):
        if voxels:
            pts.append(tuple(voxels[(t * (len(voxels) - 1)) // 8].min))
    for it in sorted(tiles, key=lambda it: it.min)[:4]:
        pts.append(tuple(it.min))
        pts.append(tuple(it.max))
    pts.extend(extra)
    out, seen = [], set()
    acc = grid.getAccessor()
    for p in pts:
        p = tuple(int(v) for v in p)
        if p in seen:
            continue
        seen.add(p)
        val, on = acc.probeValue(p)
        out.append({"ijk": list(p), "value": float(val), "active": bool(on)})
    return out


def world_bounds(grid, lo, hi):
    xf = grid.transform
    cells = [xf.indexToWorld(tuple(v - 0.5 for v in lo)), xf.indexToWorld(tuple(v + 0.5 for v in hi))]
    centres = [xf.indexToWorld(tuple(float(v) for v in lo)), xf.indexToWorld(tuple(float(v) for v in hi))]
    return ([list(np.minimum(*cells)), list(np.maximum(*cells))],
            [list(np.minimum(*centres)), list(np.maximum(*centres))])


def jsonable(v):
    if isinstance(v, dict):
        return {k: jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def summarize_delayed_load(pg):
    raw = next((r for n, t, r in pg["meta"] if t == "__delayedload"), None)
    if raw is None:
        return None
    d = decode_delayed_load(raw)
    out = {"count": d["count"], "mask_codes_stored_as": d.get("mask_codes_stored_as"),
           "sizes_stored_as": d.get("sizes_stored_as"),
           "mask_code_histogram": {str(k): v for k, v in sorted(Counter(d.get("mask_codes", [])).items())}}
    if "sizes" in d:
        out["sizes_first"] = d["sizes"][:4]
        out["sizes_sum"] = sum(d["sizes"])
    return out


def compact_json(obj):
    """Indented JSON with every innermost list and small object on one line."""
    text = json.dumps(obj, indent=1)
    flat = lambda m: re.sub(r"\s*\n\s*", " ", m.group(0)).replace("[ ", "[").replace(" ]", "]")
    text = re.sub(r"\[[^\[\]{}]*\]", flat, text)
    text = re.sub(r"\{[^{}]*\}", lambda m: flat(m).replace("{ ", "{").replace(" }", "}")
                  if len(m.group(0)) < 400 else m.group(0), text)
    return text + "\n"


def grid_entry(name, g, pg, extra_probes):
    lo, hi = g.evalActiveVoxelBoundingBox()
    on_tiles, on_voxels = tile_counts(g)
    cells, centres = world_bounds(g, lo, hi)
    nodes = Counter()

    def count(node):
        nodes[node["level"]] += 1
        for ch in node.get("children", []):
            count(ch)

    for node in pg["root_children"]:
        count(node)
    m = pg["map"]
    return {
        "name": g.name,
        "valueTypeName": g.valueTypeName,
        "gridClass": g.gridClass,
        "saveFloatAsHalf": g.saveFloatAsHalf,
        "background": g.background,
        "activeVoxelCount": g.activeVoxelCount(),
        "evalActiveVoxelBoundingBox": [list(lo), list(hi)],
        "leafCount": g.leafCount(),
        "nonLeafCount": g.nonLeafCount(),
        "evalMinMax": list(g.evalMinMax()),
        "transform": {
            "typeName": g.transform.typeName,
            "indexToWorld_000": list(g.transform.indexToWorld((0, 0, 0))),
            "indexToWorld_111": list(g.transform.indexToWorld((1, 1, 1))),
            "voxelSize": list(g.transform.voxelSize()),
        },
        "world_bounds_of_active_cells": cells,
        "world_bounds_of_active_voxel_centres": centres,
        "active_tiles_by_depth": {str(d): n for d, n in sorted(on_tiles.items())},
        "active_leaf_voxels": on_voxels,
        "inactive_nonbackground_tiles_by_depth": {str(d): n for d, n in sorted(inactive_tiles(pg).items())},
        "metadata": {k: v for k, v in sorted(g.metadata.items())},
        "probes": probe_points(g, extra_probes),
        "file_layout": {
            "descriptor_name": pg["unique_name"],
            "descriptor_type": pg["type"],
            "grid_pos": pg["grid_pos"], "block_pos": pg["block_pos"], "end_pos": pg["end_pos"],
            "topology_pos": pg["topology_pos"],
            "compression_flags": pg["compression"],
            "compression": compression_name(pg["compression"]),
            "metadata_entries": [[n, t, len(r)] for n, t, r in pg["meta"]],
            "delayed_load": summarize_delayed_load(pg),
            "map_type": m["type"],
            "map_members": m["fields"],
            "buffer_count": pg["buffer_count"],
            "background_as_stored": pg["background"],
            "root_tiles": [[list(o), v, on] for o, v, on in pg["root_tiles"]],
            "root_child_origins": [list(n["origin"]) for n in pg["root_children"]],
            "node_counts": dict(nodes),
            "leaf_origins_first": [list(l["origin"]) for l in pg["leaves"][:8]],
            **pg["stats"].as_json(),
        },
    }


def main():
    os.makedirs(HERE, exist_ok=True)
    files = {}
    blob = blob_values()
    vmax = float(blob.max())
    xf_blob = uniform_transform(S, (T0, T0, T0))
    check(xf_blob.indexToWorld((0, 0, 0)) == (T0, T0, T0), "blob transform origin")

    # 1. blob_float.vdb and its .vol twin
    g = grid_from_array("density", blob, (0, 0, 0), xf_blob)
    files["blob_float.vdb"] = write_vdb("blob_float.vdb", [g])
    write_vol("blob_twin.vol", blob, (-1, -1, -1, 1, 1, 1))

    # 2. blob_half.vdb
    th = tuple(-1.0 + (0.5 - d) * S for d in HALF_SHIFT)
    gh = grid_from_array("density", blob, HALF_SHIFT, uniform_transform(S, th))
    gh.saveFloatAsHalf = True
    files["blob_half.vdb"] = write_vdb("blob_half.vdb", [gh])

    # 3. two_grids.vdb
    temp = np.where(blob > 0, 300.0 + 1700.0 * blob.astype(np.float64) / vmax, 0.0).astype(np.float32)
    gd = grid_from_array("density", blob, (0, 0, 0), xf_blob)
    gt = grid_from_array("temperature", temp, (0, 0, 0), xf_blob)
    gt["units"] = "kelvin"
    files["two_grids.vdb"] = write_vdb("two_grids.vdb", [gd, gt])

    # 4. nonuniform_scale.vdb
    gn = grid_from_array("density", blob, (0, 0, 0),
                         scale_translate_transform((2.0 / 24, 1.0 / 24, 3.0 / 24), (0.25, -0.5, 0.1)))
    files["nonuniform_scale.vdb"] = write_vdb("nonuniform_scale.vdb", [gn])

    # 5. tiles.vdb
    xf_tiles = uniform_transform(1.0 / 64.0)
    tg, td = build_tiles_grids(xf_tiles)
    files["tiles.vdb"] = write_vdb("tiles.vdb", [tg, td])

    # 6. plume.vdb
    pd, pt = plume_values()
    porigin = PLUME_ORIGIN
    xf_plume = uniform_transform(PLUME_S, PLUME_T)
    gpd = grid_from_array("density", pd, porigin, xf_plume)
    gpt = grid_from_array("temperature", pt, porigin, xf_plume)
    gpt["units"] = "kelvin"
    files["plume.vdb"] = write_vdb("plume.vdb", [gpd, gpt])

    # 8. other codecs, re-encoded from blob_float.vdb
    files["blob_zip.vdb"] = transcode("blob_float.vdb", "blob_zip.vdb", COMPRESS_ZIP | COMPRESS_ACTIVE_MASK)
    files["blob_mask.vdb"] = transcode("blob_float.vdb", "blob_mask.vdb", COMPRESS_ACTIVE_MASK)
    files["blob_raw.vdb"] = transcode("blob_float.vdb", "blob_raw.vdb", COMPRESS_NONE)

    # 9. error fixtures (not parsed by this script's byte parser)
    error_files = write_error_fixtures()
    vector_files = write_vector_fixtures()

    # ---- read everything back through OpenVDB and check it
    back = {name: read_back(name) for name in files}
    blob_half = blob.astype(np.float16).astype(np.float32)
    for name in ("blob_float.vdb", "two_grids.vdb", "nonuniform_scale.vdb",
                 "blob_zip.vdb", "blob_mask.vdb", "blob_raw.vdb"):
        b = back[name][0]["density"]
        check_values(b, (-8, -8, -8), np.pad(blob, 8), name)
        check(b.activeVoxelCount() == int((blob > 0).sum()), name + ": active count")
        check(b.leafCount() == 27, name + ": leaf count")
    check_values(back["two_grids.vdb"][0]["temperature"], (0, 0, 0), temp, "temperature")
    bh = back["blob_half.vdb"][0]["density"]
    check(bh.saveFloatAsHalf, "half flag read back")
    check_values(bh, HALF_SHIFT, blob_half, "blob_half")
    for i in (0, 5, 23):
        w0 = back["blob_float.vdb"][0]["density"].transform.indexToWorld((i, i, i))
        w1 = bh.transform.indexToWorld((i + HALF_SHIFT[0], i + HALF_SHIFT[1], i + HALF_SHIFT[2]))
        check(max(abs(a - b) for a, b in zip(w0, w1)) < 1e-12, "blob_half world positions")
    nn = back["nonuniform_scale.vdb"][0]["density"].transform
    check(nn.typeName == "ScaleTranslateMap", "nonuniform map type")
    pb = back["plume.vdb"][0]
    check_values(pb["density"], porigin, pd, "plume density")
    check_values(pb["temperature"], porigin, pt, "plume temperature")
    check(pb["density"].activeVoxelCount() == pb["temperature"].activeVoxelCount(), "plume active sets")

    tb = back["tiles.vdb"][0]
    on_tiles, on_vox = tile_counts(tb["density"])
    check(on_tiles == Counter({1: 1, 2: 3}) and on_vox == 125, "tiles: %s %d" % (on_tiles, on_vox))
    on_tiles_d, on_vox_d = tile_counts(tb["density_dense"])
    check(not on_tiles_d, "density_dense has tiles")
    for lo, hi in DENSE_BOXES:
        check(np.array_equal(dense(tb["density"], lo, hi), dense(tb["density_dense"], lo, hi)),
              "density_dense differs inside %s..%s" % (lo, hi))
    acc_t, acc_d = tb["density"].getAccessor(), tb["density_dense"].getAccessor()
    for lo, hi in DENSE_BOXES:
        for x in range(lo[0], hi[0] + 1, 3):
            for y in range(lo[1], hi[1] + 1, 3):
                for z in range(lo[2], hi[2] + 1, 3):
                    check(acc_t.probeValue((x, y, z)) == acc_d.probeValue((x, y, z)), "dense active states")

    vol = open(path_of("blob_twin.vol"), "rb").read()
    check(len(vol) == 48 + 4 * N ** 3, "vol size")
    vv = np.frombuffer(vol[48:], "<f4").reshape(N, N, N).transpose(2, 1, 0)
    check(np.array_equal(vv, blob), "vol twin values")

    for name, f in files.items():
        check_parser_against_openvdb(name, f, back[name][0])

    # ---- manifest
    extra = {
        "blob_float.vdb": [(0, 11, 11), (23, 11, 11), (11, 0, 11), (11, 23, 11), (11, 11, 0), (11, 11, 23), (12, 12, 12)],
        "tiles.vdb": [(64, 64, 64), (127, 127, 127), (128, 127, 127), (131, 3, 5), (139, 11, 12), (-4, -12, 3),
                      (147, 3, 3), (135, 20, 3), (135, 24, 3), (134, 24, 7), (130, 20, 3), (200, 100, 100)],
        "plume.vdb": [(0, -30, 0), (0, 0, 0), (0, 13, 0), (10, 13, 0), (-10, 13, 5), (0, 30, 0)],
    }
    for n in ("two_grids.vdb", "nonuniform_scale.vdb", "blob_zip.vdb", "blob_mask.vdb", "blob_raw.vdb"):
        extra[n] = extra["blob_float.vdb"]
    extra["blob_half.vdb"] = [tuple(a + d for a, d in zip(p, HALF_SHIFT)) for p in extra["blob_float.vdb"]]
    manifest = {
        "about": "Written by make_fixtures.py. Values are what OpenVDB (pyopenvdb %s) reports after reading each "
                 "file back; 'file_layout' is what the script's own byte parser found. Index boxes are inclusive. "
                 "Float values are the exact float32 values, printed as shortest round-trip doubles."
                 % ".".join(map(str, vdb.LIBRARY_VERSION)),
        "files": {},
    }
    for name in sorted(list(files) + ["blob_twin.vol"]):
        data = open(path_of(name), "rb").read()
        entry = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
        if name.endswith(".vol"):
            entry.update({"format": "Mitsuba .vol v3", "res": [N, N, N], "channels": 1,
                          "bbox": [[-1, -1, -1], [1, 1, 1]], "same_values_as": "blob_float.vdb density"})
        else:
            f = files[name]
            grids, fmeta = back[name]
            entry.update({
                "file_version": f["file_version"], "library_version": f["library_version"],
                "uuid": f["uuid"], "file_metadata": fmeta,
                "file_metadata_types": [[n, t] for n, t, _ in f["meta"]],
                "grids": [grid_entry(name, grids[pg["unique_name"]], pg, extra.get(name, []))
                          for pg in f["grids"]],
            })
        manifest["files"][name] = entry
    manifest["error_fixtures"] = {}
    for name in sorted(error_files):
        data = open(path_of(name), "rb").read()
        entry = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
        entry.update(error_files[name])
        manifest["error_fixtures"][name] = entry
    manifest["vector_fixtures"] = {}
    for name in sorted(vector_files):
        data = open(path_of(name), "rb").read()
        entry = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
        entry.update(vector_files[name])
        manifest["vector_fixtures"][name] = entry
    with open(path_of("manifest.json"), "w") as fp:
        fp.write(compact_json(jsonable(manifest)))
    write_readme(manifest)

    total = sum(os.path.getsize(path_of(n)) for n in os.listdir(HERE))
    for n in sorted(os.listdir(HERE)):
        print("%8d  %s" % (os.path.getsize(path_of(n)), n))
    print("%8d  total" % total)
    check(total < 1_000_000, "fixtures exceed 1 MB")


ROTATION_DEG = 30.0
ROTATED_S = 0.1
ROTATED_T = (0.25, -0.5, 0.1)


def write_raw_vdb(name, grids):
    """pyopenvdb write with the fixed UUID, no byte-parser check (non-float or affine grids)."""
    path = path_of(name)
    m = dict(FILE_META)
    m["fixture"] = name
    vdb.write(path, grids, metadata=m)
    data = bytearray(open(path, "rb").read())
    data[21:57] = fixed_uuid(name).encode("ascii")
    open(path, "wb").write(data)


VEC_ORIGIN = (6, 2, 6)
VEC_DIMS = (5, 4, 3)
VEC_ZERO_AT = (1, 1, 1)
VEC_INACTIVE_AT = (11, 2, 6)
VEC_INACTIVE_VALUE = (9.0, -9.0, 4.5)
VEC_XF = (0.1, (0.05, -1.0, 0.25))


def vec_value(a, b, c):
    if (a, b, c) == VEC_ZERO_AT:
        return (0.0, 0.0, 0.0)
    return (0.5 + a - 0.25 * b, -1.0 + 0.125 * c * c, 0.75 * a * b - c)


def write_vector_fixtures():
    """velocity.vdb: cell-centred and staggered vec3 grids, float and half."""
    grids = []
    for name, cls, vt, half in (("vel_centred", vdb.GridClass.UNKNOWN, vdb.VectorType.CONTRAVARIANT_RELATIVE, False),
                                ("vel_staggered_half", vdb.GridClass.STAGGERED, None, True)):
        g = vdb.Vec3SGrid()
        g.name = name
        g.gridClass = cls
        if vt is not None:
            g.vectorType = vt
        g.saveFloatAsHalf = half
        g.transform = uniform_transform(VEC_XF[0], VEC_XF[1])
        acc = g.getAccessor()
        for a in range(VEC_DIMS[0]):
            for b in range(VEC_DIMS[1]):
                for c in range(VEC_DIMS[2]):
                    ijk = (VEC_ORIGIN[0] + a, VEC_ORIGIN[1] + b, VEC_ORIGIN[2] + c)
                    acc.setValueOn(ijk, vec_value(a, b, c))
        acc.setValueOff(VEC_INACTIVE_AT, VEC_INACTIVE_VALUE)
        grids.append(g)
    write_raw_vdb("velocity.vdb", grids)
    back, _ = read_back("velocity.vdb")
    entries = []
    n = VEC_DIMS[0] * VEC_DIMS[1] * VEC_DIMS[2]
    probes = [(VEC_ORIGIN[0] + a, VEC_ORIGIN[1] + b, VEC_ORIGIN[2] + c)
              for a, b, c in ((0, 0, 0), (4, 3, 2), (3, 0, 1), (1, 1, 1), (2, 3, 0))]
    probes += [VEC_INACTIVE_AT, (0, 0, 0), (100, -50, 7), (8, 2, 6)]
    for g in grids:
        r = back[g.name]
        check(r.valueTypeName == "vec3s", g.name + ": type")
        check(r.activeVoxelCount() == n, g.name + ": active count")
        acc = r.getAccessor()
        for a in range(VEC_DIMS[0]):
            for b in range(VEC_DIMS[1]):
                for c in range(VEC_DIMS[2]):
                    ijk = (VEC_ORIGIN[0] + a, VEC_ORIGIN[1] + b, VEC_ORIGIN[2] + c)
                    check(tuple(acc.probeValue(ijk)[0]) == vec_value(a, b, c), g.name + ": value at %s" % (ijk,))
        check(tuple(acc.probeValue(VEC_INACTIVE_AT)[0]) == VEC_INACTIVE_VALUE, g.name + ": inactive value")
        lo, hi = r.evalActiveVoxelBoundingBox()
        entries.append({
            "name": r.name,
            "type": "Tree_vec3s_5_4_3" + (HALF_SUFFIX if r.saveFloatAsHalf else ""),
            "valueTypeName": r.valueTypeName,
            "gridClass": r.gridClass,
            "vectorType": r.vectorType,
            "saveFloatAsHalf": r.saveFloatAsHalf,
            "background": list(r.background),
            "activeVoxelCount": r.activeVoxelCount(),
            "evalActiveVoxelBoundingBox": [list(lo), list(hi)],
            "leafCount": r.leafCount(),
            "metadata": {k: v for k, v in sorted(r.metadata.items())},
            "transform": {"typeName": r.transform.typeName,
                          "indexToWorld_000": list(r.transform.indexToWorld((0, 0, 0))),
                          "indexToWorld_111": list(r.transform.indexToWorld((1, 1, 1)))},
            "probes": [{"ijk": list(p), "value": list(acc.probeValue(p)[0]), "active": acc.probeValue(p)[1]}
                       for p in probes],
        })
    return {"velocity.vdb": {"grids": entries}}


def write_error_fixtures():
    """rotated.vdb and vector.vdb: files a scale-translate float reader must refuse cleanly."""
    out = {}
    # rotated.vdb: an AffineMap with a rotation of 30 degrees about z (row-vector
    # convention, world = [i j k 1] * M, translation in the last row).
    a = np.radians(ROTATION_DEG)
    c, s = float(np.cos(a)), float(np.sin(a))
    mat = [[ROTATED_S * c, ROTATED_S * s, 0.0, 0.0],
           [-ROTATED_S * s, ROTATED_S * c, 0.0, 0.0],
           [0.0, 0.0, ROTATED_S, 0.0],
           [ROTATED_T[0], ROTATED_T[1], ROTATED_T[2], 1.0]]
    g = new_grid("density", vdb.createLinearTransform(mat))
    g.fill((0, 0, 0), (1, 1, 1), 1.0, True)
    write_raw_vdb("rotated.vdb", [g])
    grids, _ = read_back("rotated.vdb")
    rg = grids["density"]
    check(rg.transform.typeName == "AffineMap", "rotated.vdb: map is %s" % rg.transform.typeName)
    w = rg.transform.indexToWorld((1, 0, 0))
    check(max(abs(p - q) for p, q in zip(w, (ROTATED_T[0] + ROTATED_S * c, ROTATED_T[1] + ROTATED_S * s,
                                              ROTATED_T[2]))) < 1e-12, "rotated.vdb: rotation")
    check(rg.activeVoxelCount() == 8, "rotated.vdb: active count")
    out["rotated.vdb"] = {
        "grids": [{"name": "density", "valueTypeName": rg.valueTypeName, "type": "Tree_float_5_4_3",
                   "activeVoxelCount": rg.activeVoxelCount(),
                   "transform": {"typeName": rg.transform.typeName,
                                 "indexToWorld_000": list(rg.transform.indexToWorld((0, 0, 0))),
                                 "indexToWorld_100": list(w)},
                   "matrix_rows": mat}],
        "expected_error": "UnsupportedTransform (AffineMap with a rotation) when reading grid 'density'",
    }
    # vector.vdb: a vec3s grid, then a float grid.
    xf = uniform_transform(0.1)
    v = vdb.Vec3SGrid()
    v.name = "velocity"
    v.transform = xf
    v.getAccessor().setValueOn((0, 0, 0), (1.0, 2.0, 3.0))
    d = new_grid("density", uniform_transform(0.1))
    d.getAccessor().setValueOn((0, 0, 0), 1.0)
    write_raw_vdb("vector.vdb", [v, d])
    grids, _ = read_back("vector.vdb")
    check(grids["velocity"].valueTypeName == "vec3s", "vector.vdb: velocity type")
    check(tuple(grids["velocity"].getAccessor().probeValue((0, 0, 0))[0]) == (1.0, 2.0, 3.0), "vector.vdb: value")
    check(grids["density"].getAccessor().probeValue((0, 0, 0)) == (1.0, True), "vector.vdb: density")
    out["vector.vdb"] = {
        "grids": [{"name": "velocity", "valueTypeName": "vec3s", "type": "Tree_vec3s_5_4_3",
                   "activeVoxelCount": grids["velocity"].activeVoxelCount()},
                  {"name": "density", "valueTypeName": "float", "type": "Tree_float_5_4_3",
                   "activeVoxelCount": grids["density"].activeVoxelCount(),
                   "probes": [{"ijk": [0, 0, 0], "value": 1.0, "active": True}]}],
        "expected_error": "NotFloat when reading grid 'velocity' (Tree_vec3s_5_4_3); 'density' reads",
    }
    return out


def fmt_box(b):
    return "(%d,%d,%d)..(%d,%d,%d)" % (*b[0], *b[1])


def fmt_vec(v):
    return "(" + ", ".join("%.6g" % x for x in v) + ")"


def write_readme(manifest):
    rows = []
    for name, e in manifest["files"].items():
        if name.endswith(".vol"):
            rows.append("| `%s` | Mitsuba .vol, 24x24x24 float32, box [-1,1]^3, x fastest | | | | | | %d |"
                        % (name, e["bytes"]))
            continue
        for g in e["grids"]:
            lay = g["file_layout"]
            tiles = ", ".join("d%s: %d" % kv for kv in g["active_tiles_by_depth"].items()) or "none"
            rows.append("| `%s` | `%s` %s%s | %d (%d in leaves; tiles %s) | %s | %s..%s | %s: s=%s, t=%s | %s (%d) | %d |" % (
                name, g["name"], g["valueTypeName"], " (half)" if g["saveFloatAsHalf"] else "",
                g["activeVoxelCount"], g["active_leaf_voxels"], tiles,
                fmt_box(g["evalActiveVoxelBoundingBox"]),
                fmt_vec(g["world_bounds_of_active_cells"][0]), fmt_vec(g["world_bounds_of_active_cells"][1]),
                lay["map_type"], fmt_vec(lay["map_members"].get("scale", [0, 0, 0])),
                fmt_vec(lay["map_members"].get("translation", [0, 0, 0])),
                lay["compression"], lay["compression_flags"], e["bytes"]))
    erows = ["| `%s` | %s | %s | %d |" % (name, ", ".join("`%s` %s" % (g["name"], g["type"]) for g in e["grids"]),
                                         e["expected_error"], e["bytes"])
             for name, e in manifest.get("error_fixtures", {}).items()]
    vrows = ["| `%s` | `%s` %s | %s | %s | %d | %s | %d |" % (
        name, g["name"], g["type"], g["gridClass"], g["vectorType"], g["activeVoxelCount"],
        fmt_box(g["evalActiveVoxelBoundingBox"]), e["bytes"])
        for name, e in manifest.get("vector_fixtures", {}).items() for g in e["grids"]]
    text = (README_TEMPLATE.replace("@TABLE@", "\n".join(rows)).replace("@ERROR_TABLE@", "\n".join(erows))
            .replace("@VECTOR_TABLE@", "\n".join(vrows)))
    with open(path_of("README.md"), "w") as fp:
        fp.write(text)


README_TEMPLATE = """# OpenVDB test fixtures

Small `.vdb` files written by OpenVDB itself (Debian's `python3-openvdb`,
OpenVDB 10.0.1, file format 224, library version 10.0), for testing volscope's
own VDB reader. This README is generated by `make_fixtures.py`; its docstring
says what each file is for, and `manifest.json` lists, per grid, what OpenVDB
reports after reading the file back (counts, bounds, transform, min/max, tiles
per depth, ~20 probe points with `getValue` and active state) plus what the
script's byte parser found (compression flags, map members, node counts,
mask-compression codes, Blosc frame headers).

Regenerate (the outputs are committed, so CI does not need python3-openvdb):

```sh
sudo apt-get install -y python3-openvdb python3-numpy
/usr/bin/python3 assets/vdb/make_fixtures.py
```

The script is deterministic (fixed header UUIDs, no randomness): a rerun
reproduces every file byte for byte.

All grids: `float`, tree `Tree_float_5_4_3`, class fog volume, background 0.
Index boxes are inclusive active-voxel bounds; world bounds are those of the
active voxels' cells (voxel centre +- half a voxel); `s` and `t` are the map's
scale and translation (world = index * s + t). Compression "blosc + active
values" is what pyopenvdb always writes (flags 6: Blosc LZ4, clevel 9, byte
shuffle, typesize 4); `blob_zip`, `blob_mask` and `blob_raw` are the same grid
re-encoded by the script and read back identically by OpenVDB.

| file | grid | active voxels | index box | world box | map | compression (flags) | file bytes |
|---|---|---|---|---|---|---|---|
@TABLE@

Error fixtures (listed under `error_fixtures` in `manifest.json`; written by
pyopenvdb too, but outside what volscope reads, so a reader must refuse them
with a clean error; `tests/render/vdb.rs` checks the error variants and messages):

| file | grids | expected error | file bytes |
|---|---|---|---|
@ERROR_TABLE@

Vector fixtures (listed under `vector_fixtures` in `manifest.json`: vec3
grids, read by `VdbFile::read_vec3_grid`; `tests/render/vdb_vec3.rs` checks
them):

| file | grid | class | vector type | active voxels | index box | file bytes |
|---|---|---|---|---|---|---|
@VECTOR_TABLE@

- `velocity.vdb`: a 5 x 4 x 3 block from (6, 2, 6), value
  (0.5 + a - b/4, -1 + c^2/8, 3ab/4 - c) at offset (a, b, c), except (0, 0, 0)
  (active) at offset (1, 1, 1); voxel (11, 2, 6) inactive holding
  (9, -9, 4.5); `UniformScaleTranslateMap` 0.1, translation (0.05, -1, 0.25).
- `rotated.vdb`: `AffineMap` (16 doubles, row-vector convention, translation in
  the last row) for a 30 degree rotation about z, voxel size 0.1, translation
  (0.25, -0.5, 0.1); grid "density" is a 2^3 block of 1.0 at (0,0,0)..(1,1,1).
- `vector.vdb`: `Vec3SGrid` "velocity" with (1, 2, 3) at (0,0,0), then float
  "density" with 1.0 at (0,0,0); both `UniformScaleMap` 0.1.

Notes for readers:

- `tiles.vdb` "density": an active 128^3 tile (depth 1) at (0,0,0)..(127,127,127)
  = 0.25; active 8^3 tiles (depth 2) at (128,0,0) = 0.75, (136,8,8) = 1.5 and
  (-8,-16,0) = 1.25; an inactive 8^3 tile at (144,0,0) holding 0.5; leaf voxels
  (130..134, 20..24, 3..7) = 0.1 + 0.01 (a + 5b + 25c) with a, b, c the offsets
  from (130,20,3); inactive leaf voxels (135, 20..23, 3) holding 0.5. OpenVDB's
  `getValue` returns 0.5 at the inactive ones. "density_dense" has the same
  values and active states as leaf voxels only, inside (112,0,0)..(151,31,15)
  and (-8,-16,0)..(-1,-9,7); elsewhere it is background.
- `blob_half.vdb` stores halves in the leaf and internal-node value buffers, but
  the background, root tiles and the per-node "inactive value" fields stay
  4-byte floats (OpenVDB rounds them to half precision first, except root tiles).
- Blosc chunks (`int64` byte count, then a Blosc 1 frame, format version 2,
  LZ4, typesize 4 even for half data) come in three kinds here: split
  (header flags 0x21: four byte-planes compressed separately), not split
  (0x31), and "memcpyed" (0x33: the data follows the 16-byte header
  uncompressed; every small or incompressible buffer, and the 0-byte buffers of
  internal nodes without active tiles, whose frame is 16 bytes with nbytes 0).
  pyopenvdb never wrote a negative (stored) Blosc count in these files; in
  `blob_zip.vdb` the two empty internal-node buffers are stored as count 0.
- Half grids write nothing at all (not even a count) for a buffer of 0 values;
  float grids write a chunk for it.
- Layout reminders: a leaf's 512 values and mask bits run z fastest (offset
  `(x & 7) << 6 | (y & 7) << 3 | (z & 7)`), and likewise in internal nodes with
  child-sized steps, while `.vol` data runs x fastest. Mask words are
  little-endian `u64`, bit `n % 64` of word `n / 64`.
- No fixture has root-level tiles (a root tile spans 4096^3 voxels).
- OpenVDB's own writer drops zlib for fog volumes and level sets
  (`Archive::setGridCompression`), so a zlib-compressed fog volume such as
  `blob_zip.vdb` only comes from other writers; OpenVDB reads it fine.
"""


if __name__ == "__main__":
    sys.exit(main())
