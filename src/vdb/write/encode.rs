//! The bytes of an OpenVDB file (format 224, as OpenVDB 10 writes it) holding
//! the grids to write.
//!
//! How it works: the header (magic, format 224, library version 10.0, "has
//! grid offsets", a 36-character UUID, the file metadata), the grid count, then
//! per grid its descriptor (name, tree type, no instance parent, and the grid,
//! block and end positions, patched once known), its compression flags, its
//! metadata (sorted by name, as OpenVDB's `MetaMap` writes them), its map, its
//! topology and its leaf buffers. The topology is OpenVDB's: one buffer per
//! node, the background, no root tiles, the root's children in coordinate order
//! (x, then y, then z), each internal node's child mask, an empty value mask,
//! its (empty) mask-compressed value buffer, its children in slot order, and
//! each leaf's value mask; then each leaf's value mask and active values, in
//! the same order. Every buffer is mask compressed with metadata 0 (inactive
//! values are the background) and stored raw or as a zlib chunk (an `i64`
//! byte count, negative for bytes stored raw where zlib would not shrink them).
//! The UUID is made from a hash of everything after the header, so the same
//! grids give the same bytes.

use super::{GridToWrite, GridValues, VdbWriteError, WriteCompression};
use crate::vdb::IndexToWorld;
use crate::vdb::tree::{LEAF_VOXELS, Leaf, Tree, VoxelValue};
use glam::IVec3;
use std::collections::BTreeMap;

/// The file format version written (OpenVDB 6 to 12 write 224).
pub const FORMAT_VERSION: u32 = 224;
/// The OpenVDB library version the file says wrote it: the version whose
/// output this writer reproduces (10.0).
const LIBRARY_VERSION: (u32, u32) = (10, 0);
/// " BDV" as a little-endian i64.
const MAGIC: i64 = 0x5644_4220;
/// Where the UUID starts: after magic (8), version (4), library version (8)
/// and the offsets flag (1).
const UUID_AT: usize = 21;

/// A growing little-endian byte buffer.
struct Out(Vec<u8>);

impl Out {
    fn bytes(&mut self, b: &[u8]) {
        self.0.extend_from_slice(b);
    }
    fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }
    fn i64(&mut self, v: i64) {
        self.bytes(&v.to_le_bytes());
    }
    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32);
        self.bytes(s.as_bytes());
    }
    fn ivec3(&mut self, v: [i32; 3]) {
        for c in v {
            self.bytes(&c.to_le_bytes());
        }
    }
    fn dvec3(&mut self, v: glam::DVec3) {
        for c in v.to_array() {
            self.bytes(&c.to_le_bytes());
        }
    }
    fn value<T: VoxelValue>(&mut self, v: T) {
        for c in &v.components()[..T::COMPONENTS] {
            self.bytes(&c.to_le_bytes());
        }
    }
    fn mask(&mut self, words: &[u64]) {
        for w in words {
            self.bytes(&w.to_le_bytes());
        }
    }
    /// One metadata entry: name, type name, byte size, value.
    fn meta(&mut self, name: &str, type_name: &str, value: &[u8]) {
        self.string(name);
        self.string(type_name);
        self.u32(value.len() as u32);
        self.bytes(value);
    }
}

/// The whole file for `grids` (checked by the caller).
pub(super) fn encode_file(grids: &[GridToWrite], compression: WriteCompression) -> Result<Vec<u8>, VdbWriteError> {
    let mut o = Out(Vec::new());
    o.i64(MAGIC);
    o.u32(FORMAT_VERSION);
    o.u32(LIBRARY_VERSION.0);
    o.u32(LIBRARY_VERSION.1);
    o.bytes(&[1]); // the file has grid offsets
    o.bytes(&[b'0'; 36]); // the UUID, patched at the end
    o.u32(1);
    o.meta("creator", "string", b"volscope");
    o.u32(grids.len() as u32);
    for g in grids {
        match &g.values {
            GridValues::Scalar(t) => write_grid(&mut o, g, t, "Tree_float_5_4_3", compression),
            GridValues::Vec3(t) => write_grid(&mut o, g, t, "Tree_vec3s_5_4_3", compression),
        }
    }
    let uuid = uuid_of(&o.0[UUID_AT + 36..]);
    o.0[UUID_AT..UUID_AT + 36].copy_from_slice(uuid.as_bytes());
    Ok(o.0)
}

/// A UUID-shaped string (version 4 and variant bits set) from a 128-bit FNV-1a
/// hash of `data`: the same grids give the same file.
fn uuid_of(data: &[u8]) -> String {
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    let mut h: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    for b in data {
        h = (h ^ *b as u128).wrapping_mul(PRIME);
    }
    let h = (h & !(0xf << 76) | (0x4 << 76)) & !(0x3 << 62) | (0x2 << 62);
    let s = format!("{h:032x}");
    format!("{}-{}-{}-{}-{}", &s[0..8], &s[8..12], &s[12..16], &s[16..20], &s[20..32])
}

/// The leaves of a tree grouped as OpenVDB's nodes hold them: upper-node
/// origin -> lower-node slot -> leaf slot -> leaf, each level in file order.
type Nodes<'a, T> = BTreeMap<[i32; 3], BTreeMap<usize, BTreeMap<usize, &'a Leaf<T>>>>;

/// Slot of the child containing `p` in a node at `origin` with 2^log2 slots per
/// axis, each 2^child_total voxels wide.
fn slot_of(p: IVec3, origin: IVec3, log2: u32, child_total: u32) -> usize {
    let l = ((p - origin) >> child_total as i32).as_uvec3();
    ((l.x as usize) << (2 * log2)) | ((l.y as usize) << log2) | l.z as usize
}

fn nodes<T>(tree: &Tree<T>) -> Nodes<'_, T> {
    let mut n: Nodes<'_, T> = BTreeMap::new();
    for l in &tree.leaves {
        let upper = l.origin & IVec3::splat(!4095);
        let lower = l.origin & IVec3::splat(!127);
        n.entry(upper.to_array())
            .or_default()
            .entry(slot_of(lower, upper, 5, 7))
            .or_default()
            .insert(slot_of(l.origin, lower, 4, 3), l);
    }
    n
}

/// OpenVDB 10's `memUsage` for the tree (64-bit Linux), written as
/// `file_mem_bytes`: the root (1304 bytes for float, 1320 for vec3), each
/// upper node (32^3 slots of 8 or 16 bytes plus two masks and the origin),
/// each lower node (16^3 slots), each leaf (96 bytes plus its values). These
/// sizes reproduce the fixtures' values in `assets/vdb/manifest.json`.
fn mem_bytes<T: VoxelValue>(uppers: usize, lowers: usize, leaves: usize) -> i64 {
    let (root, slot) = if T::COMPONENTS == 1 { (1304, 8) } else { (1320, 16) };
    let upper = 32768 * slot + 2 * 4096 + 12;
    let lower = 4096 * slot + 2 * 512 + 12;
    let leaf = 96 + 512 * 4 * T::COMPONENTS;
    (root + uppers * upper + lowers * lower + leaves * leaf) as i64
}

fn write_grid<T: VoxelValue>(o: &mut Out, g: &GridToWrite, tree: &Tree<T>, tree_type: &str, c: WriteCompression) {
    o.string(&g.name);
    o.string(tree_type);
    o.string(""); // no instance parent
    let positions_at = o.0.len();
    o.bytes(&[0; 24]);
    let grid_pos = o.0.len();
    o.u32(c.flags());
    let nodes = nodes(tree);
    let lowers: usize = nodes.values().map(|u| u.len()).sum();
    write_metadata::<T>(o, g, tree, c, mem_bytes::<T>(nodes.len(), lowers, tree.leaves.len()));
    write_map(o, &g.transform);
    // Topology.
    o.u32(1); // one buffer per node
    o.value(tree.background);
    o.u32(0); // root tiles
    o.u32(nodes.len() as u32);
    for (origin, lower_nodes) in &nodes {
        o.ivec3(*origin);
        write_internal_head(o, lower_nodes.keys().copied(), 32768, c);
        for leaves in lower_nodes.values() {
            write_internal_head(o, leaves.keys().copied(), 4096, c);
            for l in leaves.values() {
                o.mask(&l.mask);
            }
        }
    }
    // Buffers.
    let block_pos = o.0.len();
    for l in nodes.values().flat_map(|u| u.values()).flat_map(|lw| lw.values()) {
        o.mask(&l.mask);
        o.bytes(&[0]); // mask-compression metadata: inactive values are the background
        let mut raw = Out(Vec::with_capacity(l.active as usize * 4 * T::COMPONENTS));
        for n in (0..LEAF_VOXELS).filter(|&n| l.mask[n / 64] >> (n % 64) & 1 == 1) {
            raw.value(l.values[n]);
        }
        write_chunk(o, &raw.0, c);
    }
    let end_pos = o.0.len();
    for (i, p) in [grid_pos, block_pos, end_pos].into_iter().enumerate() {
        o.0[positions_at + 8 * i..positions_at + 8 * i + 8].copy_from_slice(&(p as i64).to_le_bytes());
    }
}

/// An internal node's child mask (children at `slots`), empty value mask and
/// empty value buffer.
fn write_internal_head(o: &mut Out, slots: impl Iterator<Item = usize>, count: usize, c: WriteCompression) {
    let mut child = vec![0u64; count / 64];
    for n in slots {
        child[n / 64] |= 1 << (n % 64);
    }
    o.mask(&child);
    o.mask(&vec![0u64; count / 64]);
    o.bytes(&[0]); // metadata: no inactive values stored
    write_chunk(o, &[], c);
}

/// Stored values: raw, or a zlib chunk with its signed byte count.
fn write_chunk(o: &mut Out, raw: &[u8], c: WriteCompression) {
    let WriteCompression::Zlib = c else {
        o.bytes(raw);
        return;
    };
    let zipped = zlib(raw);
    match zipped {
        Some(z) if z.len() < raw.len() => {
            o.i64(z.len() as i64);
            o.bytes(&z);
        }
        _ => {
            o.i64(-(raw.len() as i64));
            o.bytes(raw);
        }
    }
}

/// `raw` deflated into a zlib stream at the default level (6, OpenVDB's
/// `Z_DEFAULT_COMPRESSION`), or None if the encoder fails (never for a Vec).
fn zlib(raw: &[u8]) -> Option<Vec<u8>> {
    use std::io::Write;
    let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(raw).ok()?;
    e.finish().ok()
}

/// The grid metadata OpenVDB writes, sorted by name.
fn write_metadata<T: VoxelValue>(o: &mut Out, g: &GridToWrite, tree: &Tree<T>, c: WriteCompression, mem: i64) {
    // An empty grid's box is OpenVDB's empty CoordBBox: min i32::MAX, max i32::MIN.
    let (lo, hi) = match tree.active_index_bounds() {
        Some((lo, hi)) => (lo.to_array(), hi.to_array()),
        None => ([i32::MAX; 3], [i32::MIN; 3]),
    };
    let vec3i = |v: [i32; 3]| v.iter().flat_map(|c| c.to_le_bytes()).collect::<Vec<u8>>();
    let mut entries: Vec<(&str, &str, Vec<u8>)> = vec![
        ("class", "string", g.class.name().as_bytes().to_vec()),
        ("file_bbox_max", "vec3i", vec3i(hi)),
        ("file_bbox_min", "vec3i", vec3i(lo)),
        ("file_compression", "string", c.name().as_bytes().to_vec()),
        ("file_mem_bytes", "int64", mem.to_le_bytes().to_vec()),
        ("file_voxel_count", "int64", (tree.active_voxel_count() as i64).to_le_bytes().to_vec()),
        ("name", "string", g.name.as_bytes().to_vec()),
    ];
    if let (Some(v), GridValues::Vec3(_)) = (g.vector_type, &g.values) {
        entries.push(("vector_type", "string", v.name().as_bytes().to_vec()));
    }
    o.u32(entries.len() as u32);
    for (name, type_name, value) in entries {
        o.meta(name, type_name, &value);
    }
}

/// The map: `UniformScaleTranslateMap` for equal voxel sizes, else
/// `ScaleTranslateMap`; members translation, scale, voxel size (|scale|),
/// 1 / scale, 1 / scale^2 and 1 / (2 scale), as OpenVDB's maps write them.
fn write_map(o: &mut Out, t: &IndexToWorld) {
    o.string(map_type(t));
    let s = t.scale;
    o.dvec3(t.translation);
    o.dvec3(s);
    o.dvec3(s.abs());
    o.dvec3(1.0 / s);
    o.dvec3(1.0 / (s * s));
    o.dvec3(0.5 / s);
}

/// The map type written for `t`.
pub(super) fn map_type(t: &IndexToWorld) -> &'static str {
    let s = t.scale;
    if s.x == s.y && s.y == s.z { "UniformScaleTranslateMap" } else { "ScaleTranslateMap" }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_bytes_are_those_openvdb_wrote_for_the_same_map() {
        for name in ["blob_float.vdb", "nonuniform_scale.vdb"] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/vdb").join(name);
            let f = crate::vdb::VdbFile::open(&path).unwrap();
            let t = f.read_grid("density").unwrap().transform;
            let mut o = Out(Vec::new());
            write_map(&mut o, &t);
            let bytes = std::fs::read(&path).unwrap();
            assert!(bytes.windows(o.0.len()).any(|w| w == o.0), "{name}: {} map bytes not found", t.map_type);
        }
    }

    #[test]
    fn mem_bytes_match_openvdb_for_the_fixture_layouts() {
        // blob_float.vdb: 1 upper, 1 lower, 27 leaves; plume.vdb: 4, 4, 58.
        assert_eq!(mem_bytes::<f32>(1, 1, 27), 363344);
        assert_eq!(mem_bytes::<f32>(4, 4, 58), 1342264);
        // A Vec3SGrid of one voxel written by pyopenvdb 10.0.1.
        assert_eq!(mem_bytes::<[f32; 3]>(1, 1, 1), 606624);
        // velocity.vdb "vel_centred": 1 upper, 1 lower, 4 leaves.
        assert_eq!(mem_bytes::<[f32; 3]>(1, 1, 4), 625344);
    }

    #[test]
    fn the_uuid_is_uuid_shaped_and_follows_the_content() {
        let a = uuid_of(b"abc");
        assert_eq!(a.len(), 36);
        assert_eq!(&a[14..15], "4");
        assert!(a.chars().all(|c| c == '-' || c.is_ascii_hexdigit()), "{a}");
        assert_ne!(a, uuid_of(b"abd"));
    }
}
