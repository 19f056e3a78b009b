//! The OpenVDB reader (`volscope::vdb`) and the sparse brick grid
//! (`volscope::density::SparseGrid`) against the fixtures in `assets/vdb/`,
//! which OpenVDB itself wrote and described in `manifest.json` (see
//! `assets/vdb/README.md` and `make_fixtures.py`).
//!
//! 1. every file and grid of the manifest: value kind, background, active voxel
//!    count and bounds, transform, value range, tiles per depth, and every probe
//!    point against OpenVDB's `getValue`; the four codecs decode to the same
//!    tree; the half grid is the float grid rounded to half.
//! 2. tiles: a tree of tiles equals the same values stored as leaves.
//! 3. `SparseGrid::lookup` against a straightforward reference (leaves in a hash
//!    map, tiles searched linearly, trilinear blend) at random points.
//! 4. transforms: world bounds, the half grid's shifted index space, a
//!    non-uniform scale.
//! 5. corrupt files: truncations, byte flips and bad magic never panic and never
//!    produce `VdbError::Internal` (a panic the reader caught); the clean errors
//!    (bad magic, version, rotation, missing grid, non-float grid) name what
//!    they found.
//!
//! The manifest is JSON; serde_json is not a dependency, so a small parser
//! below reads it.

use glam::{DVec3, IVec3};
use std::collections::HashMap;
use std::path::PathBuf;
use volscope::density::SparseGrid;
use volscope::vdb::{Compression, GridChoice, Leaf, Tree, ValueKind, VdbError, VdbFile, VdbGrid};

// ------------------------------------------------------------------ JSON

/// A JSON value (object keys in file order).
#[derive(Clone, Debug)]
pub(crate) enum Json {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Arr(Vec<Json>),
    Obj(Vec<(String, Json)>),
}

struct JsonParser<'a> {
    s: &'a [u8],
    i: usize,
}

impl JsonParser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }

    fn expect(&mut self, c: u8) {
        self.ws();
        assert_eq!(self.s.get(self.i), Some(&c), "JSON: expected {:?} at byte {}", c as char, self.i);
        self.i += 1;
    }

    fn peek(&mut self) -> u8 {
        self.ws();
        *self.s.get(self.i).unwrap_or_else(|| panic!("JSON: unexpected end"))
    }

    fn value(&mut self) -> Json {
        match self.peek() {
            b'{' => {
                self.i += 1;
                let mut out = Vec::new();
                if self.peek() == b'}' {
                    self.i += 1;
                    return Json::Obj(out);
                }
                loop {
                    let Json::Str(k) = self.value() else {
                        panic!("JSON: object key at byte {} is not a string", self.i)
                    };
                    self.expect(b':');
                    out.push((k, self.value()));
                    match self.peek() {
                        b',' => self.i += 1,
                        b'}' => {
                            self.i += 1;
                            return Json::Obj(out);
                        }
                        c => panic!("JSON: {:?} at byte {} in an object", c as char, self.i),
                    }
                }
            }
            b'[' => {
                self.i += 1;
                let mut out = Vec::new();
                if self.peek() == b']' {
                    self.i += 1;
                    return Json::Arr(out);
                }
                loop {
                    out.push(self.value());
                    match self.peek() {
                        b',' => self.i += 1,
                        b']' => {
                            self.i += 1;
                            return Json::Arr(out);
                        }
                        c => panic!("JSON: {:?} at byte {} in an array", c as char, self.i),
                    }
                }
            }
            b'"' => {
                self.i += 1;
                let mut out = String::new();
                loop {
                    let c = self.s[self.i];
                    self.i += 1;
                    match c {
                        b'"' => return Json::Str(out),
                        b'\\' => {
                            let e = self.s[self.i];
                            self.i += 1;
                            out.push(match e {
                                b'n' => '\n',
                                b't' => '\t',
                                b'r' => '\r',
                                b'b' => '\u{8}',
                                b'f' => '\u{c}',
                                b'u' => {
                                    let hex = std::str::from_utf8(&self.s[self.i..self.i + 4]).unwrap();
                                    self.i += 4;
                                    char::from_u32(u32::from_str_radix(hex, 16).unwrap()).unwrap_or('\u{fffd}')
                                }
                                other => other as char,
                            });
                        }
                        _ => {
                            // Copy a whole UTF-8 sequence.
                            let start = self.i - 1;
                            let mut end = self.i;
                            while end < self.s.len() && (self.s[end] & 0xC0) == 0x80 {
                                end += 1;
                            }
                            out.push_str(std::str::from_utf8(&self.s[start..end]).unwrap());
                            self.i = end;
                        }
                    }
                }
            }
            b't' => {
                self.i += 4;
                Json::Bool(true)
            }
            b'f' => {
                self.i += 5;
                Json::Bool(false)
            }
            b'n' => {
                self.i += 4;
                Json::Null
            }
            _ => {
                let start = self.i;
                while self.i < self.s.len() && b"+-0123456789.eE".contains(&self.s[self.i]) {
                    self.i += 1;
                }
                let t = std::str::from_utf8(&self.s[start..self.i]).unwrap();
                Json::Num(t.parse().unwrap_or_else(|_| panic!("JSON: bad number {t:?} at byte {start}")))
            }
        }
    }
}

impl Json {
    pub(crate) fn parse(text: &str) -> Json {
        let mut p = JsonParser { s: text.as_bytes(), i: 0 };
        let v = p.value();
        p.ws();
        assert_eq!(p.i, text.len(), "JSON: trailing bytes");
        v
    }

    pub(crate) fn opt(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Obj(m) => m.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => panic!("JSON: {key:?} looked up in a non-object"),
        }
    }

    pub(crate) fn get(&self, key: &str) -> &Json {
        self.opt(key).unwrap_or_else(|| panic!("JSON: no key {key:?}"))
    }

    pub(crate) fn num(&self) -> f64 {
        match self {
            Json::Num(v) => *v,
            other => panic!("JSON: {other:?} is not a number"),
        }
    }

    pub(crate) fn int(&self) -> i64 {
        let v = self.num();
        assert_eq!(v.fract(), 0.0, "JSON: {v} is not an integer");
        v as i64
    }

    pub(crate) fn str(&self) -> &str {
        match self {
            Json::Str(s) => s,
            other => panic!("JSON: {other:?} is not a string"),
        }
    }

    pub(crate) fn bool(&self) -> bool {
        match self {
            Json::Bool(b) => *b,
            other => panic!("JSON: {other:?} is not a bool"),
        }
    }

    pub(crate) fn arr(&self) -> &[Json] {
        match self {
            Json::Arr(a) => a,
            other => panic!("JSON: {other:?} is not an array"),
        }
    }

    fn obj(&self) -> &[(String, Json)] {
        match self {
            Json::Obj(m) => m,
            other => panic!("JSON: {other:?} is not an object"),
        }
    }

    pub(crate) fn ivec3(&self) -> IVec3 {
        let a = self.arr();
        assert_eq!(a.len(), 3);
        IVec3::new(a[0].int() as i32, a[1].int() as i32, a[2].int() as i32)
    }

    pub(crate) fn dvec3(&self) -> DVec3 {
        let a = self.arr();
        assert_eq!(a.len(), 3);
        DVec3::new(a[0].num(), a[1].num(), a[2].num())
    }
}

// ------------------------------------------------------------------ fixtures

pub(crate) fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/vdb").join(name)
}

fn bytes_of(name: &str) -> Vec<u8> {
    std::fs::read(asset(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

pub(crate) fn manifest() -> Json {
    Json::parse(&std::fs::read_to_string(asset("manifest.json")).unwrap())
}

fn open(name: &str) -> VdbFile {
    VdbFile::open(&asset(name)).unwrap_or_else(|e| panic!("{e}"))
}

fn read(name: &str, grid: &str) -> VdbGrid {
    open(name).read_grid(grid).unwrap_or_else(|e| panic!("{name} {grid}: {e}"))
}

fn sparse(g: &VdbGrid) -> SparseGrid {
    SparseGrid::from_tree(&g.tree, g.transform).unwrap_or_else(|e| panic!("{}: {e}", g.name))
}

/// The blob of `blob_half.vdb` is the blob of `blob_float.vdb` moved by this in index space.
const HALF_SHIFT: IVec3 = IVec3::new(-37, 5, -100);

/// The boxes of `tiles.vdb` where "density_dense" holds the values of "density".
const DENSE_BOXES: [(IVec3, IVec3); 2] =
    [(IVec3::new(112, 0, 0), IVec3::new(151, 31, 15)), (IVec3::new(-8, -16, 0), IVec3::new(-1, -9, 7))];

/// A small deterministic generator (SplitMix64).
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    fn dvec3(&mut self, lo: DVec3, hi: DVec3) -> DVec3 {
        DVec3::new(self.range(lo.x, hi.x), self.range(lo.y, hi.y), self.range(lo.z, hi.z))
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

// ------------------------------------------------------------------ reference

/// OpenVDB's `getValue`, and a trilinear blend, straight from a tree's leaves
/// (a hash map by origin) and tiles (searched linearly).
struct Reference<'a> {
    tree: &'a Tree,
    leaves: HashMap<IVec3, &'a Leaf>,
}

impl<'a> Reference<'a> {
    fn new(tree: &'a Tree) -> Self {
        let leaves: HashMap<IVec3, &Leaf> = tree.leaves.iter().map(|l| (l.origin, l)).collect();
        assert_eq!(leaves.len(), tree.leaves.len(), "two leaves at one origin");
        Self { tree, leaves }
    }

    /// The leaf holding `ijk` and the voxel's offset in it (x slowest).
    fn leaf(&self, ijk: IVec3) -> Option<(&'a Leaf, usize)> {
        let l = self.leaves.get(&(ijk & IVec3::splat(!7)))?;
        let d = ijk & IVec3::splat(7);
        Some((l, ((d.x << 6) | (d.y << 3) | d.z) as usize))
    }

    fn tile(&self, ijk: IVec3) -> Option<&'a volscope::vdb::Tile> {
        self.tree.tiles.iter().find(|t| {
            let d = ijk.as_i64vec3() - t.origin.as_i64vec3();
            d.min_element() >= 0 && d.max_element() < (1i64 << t.log2)
        })
    }

    fn value(&self, ijk: IVec3) -> f32 {
        if let Some((l, n)) = self.leaf(ijk) {
            return l.values[n];
        }
        self.tile(ijk).map_or(self.tree.background, |t| t.value)
    }

    fn active(&self, ijk: IVec3) -> bool {
        if let Some((l, n)) = self.leaf(ijk) {
            return (l.mask[n / 64] >> (n % 64)) & 1 == 1;
        }
        self.tile(ijk).is_some_and(|t| t.active)
    }

    /// Trilinear blend at continuous index coordinates `g` (voxel values at
    /// integer coordinates), in f64, and the largest magnitude of the eight
    /// voxels blended (the scale of an f32 blend's rounding).
    fn trilinear(&self, g: DVec3) -> (f64, f64) {
        let base = g.floor();
        let f = g - base;
        let i = base.as_ivec3();
        let (mut sum, mut scale) = (0.0, 0.0f64);
        for dz in 0..2 {
            for dy in 0..2 {
                for dx in 0..2 {
                    let w = (if dx == 1 { f.x } else { 1.0 - f.x })
                        * (if dy == 1 { f.y } else { 1.0 - f.y })
                        * (if dz == 1 { f.z } else { 1.0 - f.z });
                    let v = self.value(i + IVec3::new(dx, dy, dz)) as f64;
                    sum += w * v;
                    scale = scale.max(v.abs());
                }
            }
        }
        (sum, scale)
    }

    /// (min, max) of the active values (voxels and tiles), as OpenVDB's `evalMinMax`.
    fn active_range(&self) -> (f32, f32) {
        let mut r = (f32::INFINITY, f32::NEG_INFINITY);
        let mut add = |v: f32| r = (r.0.min(v), r.1.max(v));
        for l in &self.tree.leaves {
            for n in 0..512 {
                if (l.mask[n / 64] >> (n % 64)) & 1 == 1 {
                    add(l.values[n]);
                }
            }
        }
        self.tree.tiles.iter().filter(|t| t.active).for_each(|t| add(t.value));
        r
    }
}

// ------------------------------------------------------------------ 1. manifest

/// Tree depth (OpenVDB's: 0 root, 1 upper internal, 2 lower internal) of a tile of edge 2^log2.
fn depth_of(log2: u32) -> u32 {
    match log2 {
        12 => 0,
        7 => 1,
        3 => 2,
        other => panic!("tile of log2 {other}"),
    }
}

#[test]
fn manifest_grids_match_openvdb() {
    let m = manifest();
    let mut grids_checked = 0;
    let mut probes_checked = 0;
    for (file, entry) in m.get("files").obj() {
        if !file.ends_with(".vdb") {
            continue;
        }
        let data = bytes_of(file);
        assert_eq!(data.len() as i64, entry.get("bytes").int(), "{file}: size");
        let f = open(file);
        assert_eq!(f.format_version as i64, entry.get("file_version").int(), "{file}");
        let lib = entry.get("library_version").arr();
        assert_eq!(f.library_version, (lib[0].int() as u32, lib[1].int() as u32), "{file}");
        let grids = entry.get("grids").arr();
        let names: Vec<&str> = f.grids().iter().map(|g| g.name.as_str()).collect();
        let expect_names: Vec<&str> = grids.iter().map(|g| g.get("name").str()).collect();
        assert_eq!(names, expect_names, "{file}: grid list");
        for (info, g) in f.grids().iter().zip(grids) {
            let name = g.get("name").str();
            let what = format!("{file} {name}");
            let lay = g.get("file_layout");
            assert_eq!(info.type_name, lay.get("descriptor_type").str(), "{what}");
            assert_eq!(g.get("valueTypeName").str(), "float", "{what}");
            let kind = if g.get("saveFloatAsHalf").bool() { ValueKind::Half } else { ValueKind::Float };
            assert_eq!(info.kind, kind, "{what}");
            let grid = f.read_grid(name).unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_eq!(grid.kind, kind, "{what}");
            let flags = lay.get("compression_flags").int();
            let c = Compression { zip: flags & 1 != 0, active_mask: flags & 2 != 0, blosc: flags & 4 != 0 };
            assert_eq!(grid.compression, c, "{what}: compression");
            let tree = &grid.tree;
            assert_eq!(tree.background as f64, g.get("background").num(), "{what}: background");
            assert_eq!(tree.active_voxel_count() as i64, g.get("activeVoxelCount").int(), "{what}: active voxels");
            assert_eq!(tree.leaves.len() as i64, g.get("leafCount").int(), "{what}: leaves");
            let bb = g.get("evalActiveVoxelBoundingBox").arr();
            let bounds = (bb[0].ivec3(), bb[1].ivec3());
            assert_eq!(tree.active_index_bounds(), Some(bounds), "{what}: active bounds");

            // Tiles per depth, active and inactive (not background).
            let mut on = HashMap::<u32, i64>::new();
            let mut off = HashMap::<u32, i64>::new();
            for t in &tree.tiles {
                let d = depth_of(t.log2);
                if t.active {
                    *on.entry(d).or_default() += 1;
                } else if t.value != tree.background {
                    *off.entry(d).or_default() += 1;
                }
            }
            for (key, counts) in [("active_tiles_by_depth", &on), ("inactive_nonbackground_tiles_by_depth", &off)] {
                let expect: HashMap<u32, i64> =
                    g.get(key).obj().iter().map(|(d, n)| (d.parse().unwrap(), n.int())).collect();
                assert_eq!(counts, &expect, "{what}: {key}");
            }
            let leaf_active: i64 = tree.leaves.iter().map(|l| l.active as i64).sum();
            assert_eq!(leaf_active, g.get("active_leaf_voxels").int(), "{what}: active leaf voxels");

            // Transform.
            let xf = g.get("transform");
            assert_eq!(grid.transform.map_type, xf.get("typeName").str(), "{what}: map type");
            for (ijk, key) in [(DVec3::ZERO, "indexToWorld_000"), (DVec3::ONE, "indexToWorld_111")] {
                let got = grid.transform.index_to_world(ijk);
                let want = xf.get(key).dvec3();
                assert!((got - want).abs().max_element() <= 1e-12, "{what}: {key} {got} vs {want}");
            }
            let vs = xf.get("voxelSize").dvec3();
            assert!((grid.transform.scale.abs() - vs).abs().max_element() <= 1e-15, "{what}: voxel size");

            // Value range: OpenVDB's evalMinMax is over the active values;
            // Tree::value_range also takes in the background and inactive values,
            // which in these fixtures are 0 (the background) or 0.5 (tiles.vdb),
            // never beyond the active maximum.
            let mm = g.get("evalMinMax").arr();
            let (lo, hi) = (mm[0].num(), mm[1].num());
            let tol = if kind == ValueKind::Half { 1e-3 } else { 1e-6 };
            let r = Reference::new(tree);
            let (alo, ahi) = r.active_range();
            assert!(
                close(alo as f64, lo, tol) && close(ahi as f64, hi, tol),
                "{what}: active range {alo}..{ahi} vs {lo}..{hi}"
            );
            // The manifest prints the exact float32 values: equal, halves included.
            assert_eq!((alo as f64, ahi as f64), (lo, hi), "{what}: active range");
            let (vlo, vhi) = tree.value_range();
            assert_eq!((vlo as f64, vhi as f64), (lo.min(tree.background as f64), hi), "{what}: value_range");

            // The sparse grid and every probe point.
            let sg = sparse(&grid);
            assert_eq!(sg.stats().active_voxels as i64, g.get("activeVoxelCount").int(), "{what}");
            assert_eq!(sg.stats().clamped_values, 0, "{what}: no negative values in the fixtures");
            assert_eq!(sg.active_index_bounds(), Some(bounds), "{what}");
            assert_eq!(sg.background(), tree.background, "{what}");
            for p in g.get("probes").arr() {
                let ijk = p.get("ijk").ivec3();
                let want = p.get("value").num();
                // Exact: float files store f32, half files store halves that
                // OpenVDB widens exactly as the reader does.
                assert_eq!(sg.voxel(ijk) as f64, want, "{what}: SparseGrid::voxel{ijk}");
                assert_eq!(r.value(ijk) as f64, want, "{what}: tree value at {ijk}");
                assert_eq!(r.active(ijk), p.get("active").bool(), "{what}: active state at {ijk}");
                if kind == ValueKind::Half {
                    assert_eq!(half::f16::from_f64(want).to_f64(), want, "{what}: probe {ijk} is a half");
                }
                probes_checked += 1;
            }

            // World bounds: the active cells widened by half a voxel on each side.
            let cells = g.get("world_bounds_of_active_cells").arr();
            let (wlo, whi) = sg.world_bounds().unwrap();
            let half_voxel = 0.5 * grid.transform.scale.abs();
            for (got, want) in [(wlo, cells[0].dvec3() - half_voxel), (whi, cells[1].dvec3() + half_voxel)] {
                assert!(
                    (got.as_dvec3() - want).abs().max_element() <= 1e-6 * want.abs().max_element().max(1.0),
                    "{what}: world bounds {got} vs {want}"
                );
            }
            grids_checked += 1;
        }
    }
    println!("manifest: {grids_checked} grids, {probes_checked} probe points checked");
    assert_eq!(grids_checked, 12);
}

#[test]
fn codecs_decode_to_identical_trees() {
    let base = read("blob_float.vdb", "density");
    for (file, flags) in [
        ("blob_zip.vdb", (true, true, false)),
        ("blob_mask.vdb", (false, true, false)),
        ("blob_raw.vdb", (false, false, false)),
    ] {
        let g = read(file, "density");
        assert_eq!(g.compression, Compression { zip: flags.0, active_mask: flags.1, blosc: flags.2 }, "{file}");
        assert_eq!(g.transform, base.transform, "{file}: transform");
        assert_eq!(g.tree.background, base.tree.background, "{file}");
        assert_eq!(g.tree.tiles, base.tree.tiles, "{file}: tiles");
        assert_eq!(g.tree.leaves.len(), base.tree.leaves.len(), "{file}: leaf count");
        for (a, b) in g.tree.leaves.iter().zip(&base.tree.leaves) {
            assert_eq!(a.origin, b.origin, "{file}: leaf order");
            assert_eq!(a.mask, b.mask, "{file}: mask of leaf {}", a.origin);
            assert_eq!(a.active, b.active, "{file}: leaf {}", a.origin);
            if let Some(n) = (0..512).find(|&n| a.values[n].to_bits() != b.values[n].to_bits()) {
                panic!("{file}: leaf {} value {n}: {} vs {}", a.origin, a.values[n], b.values[n]);
            }
        }
        assert!(g.tree == base.tree, "{file}");
    }
    // two_grids.vdb's density is the same grid again.
    assert!(read("two_grids.vdb", "density").tree == base.tree, "two_grids.vdb density");
}

#[test]
fn half_grid_is_the_float_grid_rounded() {
    let f = read("blob_float.vdb", "density");
    let h = read("blob_half.vdb", "density");
    assert_eq!((f.kind, h.kind), (ValueKind::Float, ValueKind::Half));
    let (sf, sh) = (sparse(&f), sparse(&h));
    let (rf, rh) = (Reference::new(&f.tree), Reference::new(&h.tree));
    let mut nonzero = 0;
    for z in -8..32 {
        for y in -8..32 {
            for x in -8..32 {
                let ijk = IVec3::new(x, y, z);
                let (a, b) = (sf.voxel(ijk), sh.voxel(ijk + HALF_SHIFT));
                assert_eq!(b, half::f16::from_f32(a).to_f32(), "voxel {ijk}: float {a}, half {b}");
                assert!((a - b).abs() <= 1e-3 * a.abs(), "voxel {ijk}: float {a}, half {b}");
                assert_eq!(rf.active(ijk), rh.active(ijk + HALF_SHIFT), "active state of {ijk}");
                nonzero += (a != 0.0) as u32;
            }
        }
    }
    assert_eq!(nonzero, 7208);
}

// ------------------------------------------------------------------ 2. tiles

#[test]
fn tiles_equal_their_leaf_copy() {
    let t = read("tiles.vdb", "density");
    let d = read("tiles.vdb", "density_dense");
    assert!(d.tree.tiles.iter().all(|t| !t.active), "density_dense has active tiles");
    let (st, sd) = (sparse(&t), sparse(&d));
    let (rt, rd) = (Reference::new(&t.tree), Reference::new(&d.tree));
    let mut voxels = 0;
    for (lo, hi) in DENSE_BOXES {
        for z in lo.z..=hi.z {
            for y in lo.y..=hi.y {
                for x in lo.x..=hi.x {
                    let ijk = IVec3::new(x, y, z);
                    assert_eq!(st.voxel(ijk), sd.voxel(ijk), "voxel {ijk}");
                    assert_eq!(st.voxel(ijk), rt.value(ijk), "voxel {ijk} vs the tree");
                    assert_eq!(rt.active(ijk), rd.active(ijk), "active state of {ijk}");
                    voxels += 1;
                }
            }
        }
    }
    // Lookups at random points whose eight neighbours all lie inside a box.
    let mut rng = Rng(7);
    let mut worst = 0.0f64;
    for n in 0..10_000 {
        let (lo, hi) = DENSE_BOXES[n % 2];
        let g = rng.dvec3(lo.as_dvec3() + 1e-3, hi.as_dvec3() - 1e-3);
        let p = t.transform.index_to_world(g).as_vec3();
        let (a, b) = (st.lookup(p), sd.lookup(p));
        worst = worst.max((a - b).abs() as f64);
        assert!(close(a as f64, b as f64, 1e-6), "lookup at {p} (index {g}): tiles {a}, leaves {b}");
    }
    println!("tiles: {voxels} voxels equal, 10000 lookups within {worst:e}");
}

#[test]
fn tile_values_follow_getvalue() {
    let t = read("tiles.vdb", "density");
    let st = sparse(&t);
    let r = Reference::new(&t.tree);
    let mut rng = Rng(11);
    // The active 128^3 tile.
    for _ in 0..5000 {
        let ijk = IVec3::new(rng.below(128) as i32, rng.below(128) as i32, rng.below(128) as i32);
        assert_eq!(st.voxel(ijk), 0.25, "{ijk}");
        assert!(r.active(ijk), "{ijk}");
    }
    for c in [IVec3::ZERO, IVec3::splat(127), IVec3::new(127, 0, 0), IVec3::new(0, 127, 0), IVec3::new(0, 0, 127)] {
        assert_eq!(st.voxel(c), 0.25, "corner {c}");
    }
    // The 8^3 tiles, active and the inactive one holding 0.5.
    let eights = [
        (IVec3::new(128, 0, 0), 0.75, true),
        (IVec3::new(136, 8, 8), 1.5, true),
        (IVec3::new(-8, -16, 0), 1.25, true),
        (IVec3::new(144, 0, 0), 0.5, false),
    ];
    for (o, v, on) in eights {
        for z in 0..8 {
            for y in 0..8 {
                for x in 0..8 {
                    let ijk = o + IVec3::new(x, y, z);
                    assert_eq!(st.voxel(ijk), v, "{ijk}");
                    assert_eq!(r.active(ijk), on, "{ijk}");
                }
            }
        }
    }
    // The leaf cube and the inactive leaf voxels holding 0.5.
    for c in 0..5 {
        for b in 0..5 {
            for a in 0..5 {
                let ijk = IVec3::new(130 + a, 20 + b, 3 + c);
                let want = (0.1 + 0.01 * (a + 5 * b + 25 * c) as f64) as f32;
                assert_eq!(st.voxel(ijk), want, "{ijk}");
                assert!(r.active(ijk), "{ijk}");
            }
        }
    }
    for b in 0..4 {
        let ijk = IVec3::new(135, 20 + b, 3);
        assert_eq!(st.voxel(ijk), 0.5, "{ijk}");
        assert!(!r.active(ijk), "{ijk}");
    }
    // Background outside.
    for ijk in [
        IVec3::new(135, 24, 3),
        IVec3::new(128, 8, 0),
        IVec3::new(152, 0, 0),
        IVec3::new(144, 8, 0),
        IVec3::new(0, 128, 0),
        IVec3::new(-1, 0, 0),
        IVec3::new(-9, -16, 0),
        IVec3::new(-8, -17, 0),
        IVec3::new(200, 100, 100),
        IVec3::new(-100000, 7, 3),
        IVec3::new(i32::MAX, i32::MIN, 0),
    ] {
        assert_eq!(st.voxel(ijk), 0.0, "{ijk}");
        assert!(!r.active(ijk), "{ijk}");
    }
    // Lookups well inside the tiles.
    assert_eq!(st.lookup(t.transform.index_to_world(DVec3::splat(64.3)).as_vec3()), 0.25);
    assert_eq!(st.lookup(t.transform.index_to_world(DVec3::new(146.5, 3.2, 3.9)).as_vec3()), 0.5);
}

// ------------------------------------------------------------------ 3. brick storage vs dense

#[test]
fn sparse_lookup_matches_reference() {
    for (file, grid) in [
        ("plume.vdb", "density"),
        ("plume.vdb", "temperature"),
        ("tiles.vdb", "density"),
        ("tiles.vdb", "density_dense"),
    ] {
        let g = read(file, grid);
        let sg = sparse(&g);
        let r = Reference::new(&g.tree);
        let (lo, hi) = sg.world_bounds().unwrap();
        // Two voxels beyond the bounds on every side: the background is checked too.
        let pad = 2.0 * g.transform.scale.abs();
        let (lo, hi) = (lo.as_dvec3() - pad, hi.as_dvec3() + pad);
        let mut rng = Rng(0x5EED ^ file.len() as u64 ^ (grid.len() as u64) << 8);
        let (mut worst, mut nonzero) = (0.0f64, 0);
        for _ in 0..10_000 {
            let p = rng.dvec3(lo, hi).as_vec3();
            // The blend is compared at the grid's own (f32) index coordinates, so
            // only the brick storage is under test; the map is checked apart.
            let gi = sg.index_of(p);
            let exact = g.transform.world_to_index(p.as_dvec3());
            assert!((gi.as_dvec3() - exact).abs().max_element() < 1e-3, "{file} {grid}: index of {p}: {gi} vs {exact}");
            let (want, scale) = r.trilinear(gi.as_dvec3());
            let got = sg.lookup(p) as f64;
            // Relative to the voxels blended: near an edge a small result blends
            // large values (temperatures of ~2000 with the background 0), and
            // the f32 blend rounds at their scale.
            let err = (got - want).abs() / scale.max(1.0);
            worst = worst.max(err);
            assert!(
                err <= 1e-6,
                "{file} {grid}: lookup at {p} (index {gi}): {got} vs reference {want} (voxels up to {scale})"
            );
            nonzero += (want != 0.0) as u32;
        }
        println!("{file} {grid}: 10000 lookups, {nonzero} non-zero, worst relative difference {worst:e}");
        assert!(nonzero > 500, "{file} {grid}: too few points inside the grid");
    }
}

// ------------------------------------------------------------------ 4. transforms

#[test]
fn world_bounds_follow_the_manifest_transform() {
    let m = manifest();
    for file in ["blob_half.vdb", "nonuniform_scale.vdb", "blob_float.vdb"] {
        let e = &m.get("files").get(file).get("grids").arr()[0];
        let xf = e.get("transform");
        let t = xf.get("indexToWorld_000").dvec3();
        let s = xf.get("indexToWorld_111").dvec3() - t;
        let bb = e.get("evalActiveVoxelBoundingBox").arr();
        let (lo, hi) = (bb[0].ivec3().as_dvec3() - 1.0, bb[1].ivec3().as_dvec3() + 1.0);
        let (a, b) = (lo * s + t, hi * s + t);
        let (want_lo, want_hi) = (a.min(b), a.max(b));
        let g = read(file, "density");
        let (got_lo, got_hi) = sparse(&g).world_bounds().unwrap();
        for (got, want) in [(got_lo, want_lo), (got_hi, want_hi)] {
            assert!(
                (got.as_dvec3() - want).abs().max_element() <= 2e-6 * want.abs().max_element().max(1.0),
                "{file}: {got} vs {want}"
            );
        }
        println!("{file}: world bounds {got_lo}..{got_hi}");
    }
}

#[test]
fn half_grid_lookups_match_float_grid() {
    let f = sparse(&read("blob_float.vdb", "density"));
    let h = sparse(&read("blob_half.vdb", "density"));
    let mut rng = Rng(3);
    let (mut worst, mut inside) = (0.0f32, 0);
    for _ in 0..10_000 {
        let p = rng.dvec3(DVec3::splat(-1.15), DVec3::splat(1.15)).as_vec3();
        let (a, b) = (f.lookup(p), h.lookup(p));
        // Half rounding (2^-11 relative, and the blend of non-negative values keeps
        // it relative) plus the f32 rounding of two different index maps.
        assert!((a - b).abs() <= 1e-3 * a.abs() + 2e-5, "at {p}: float {a}, half {b}");
        worst = worst.max((a - b).abs());
        inside += (a > 0.0) as u32;
    }
    println!("blob_half vs blob_float: worst difference {worst:e}, {inside} of 10000 points inside");
    assert!(inside > 2000);
}

#[test]
fn nonuniform_scale_lookup_matches_index_space() {
    let n = read("nonuniform_scale.vdb", "density");
    let b = read("blob_float.vdb", "density");
    assert_eq!(n.transform.map_type, "ScaleTranslateMap");
    assert_eq!(n.transform.scale, DVec3::new(2.0 / 24.0, 1.0 / 24.0, 3.0 / 24.0));
    assert_eq!(n.transform.translation, DVec3::new(0.25, -0.5, 0.1));
    assert!(n.tree == b.tree, "same values");
    let (sn, sb) = (sparse(&n), sparse(&b));
    let mut rng = Rng(5);
    let mut worst = 0.0f32;
    for _ in 0..10_000 {
        let g = rng.dvec3(DVec3::splat(-1.5), DVec3::splat(24.5));
        let (pn, pb) = (n.transform.index_to_world(g).as_vec3(), b.transform.index_to_world(g).as_vec3());
        let (x, y) = (sn.lookup(pn), sb.lookup(pb));
        assert!((x - y).abs() <= 2e-5, "index {g}: nonuniform {x} at {pn}, blob {y} at {pb}");
        worst = worst.max((x - y).abs());
    }
    // At voxel centres the two agree with the voxels exactly.
    for ijk in [IVec3::new(11, 11, 11), IVec3::new(5, 9, 4), IVec3::new(0, 11, 11)] {
        let p = n.transform.index_to_world(ijk.as_dvec3()).as_vec3();
        assert!((sn.lookup(p) - sb.voxel(ijk)).abs() <= 1e-5, "{ijk}");
    }
    println!("nonuniform_scale vs blob_float in index space: worst difference {worst:e}");
}

// ------------------------------------------------------------------ 5. bad files

/// What happened to one variant of a file.
#[derive(Default)]
struct Tally {
    variants: u32,
    header_errors: u32,
    grid_errors: u32,
    all_ok: u32,
    sparse_built: u32,
    /// (file, mutation, message) of every VdbError::Internal.
    internal: Vec<String>,
    /// (file, mutation, panic) of every panic that escaped.
    escaped: Vec<String>,
    by_variant: HashMap<&'static str, u32>,
    /// The slowest variants: (seconds, description).
    slowest: Vec<(f64, String)>,
}

thread_local! {
    static LAST_PANIC: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Records where each panic happened (the reader's own caught ones included),
/// then prints it as usual.
fn install_panic_recorder() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let prev = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            LAST_PANIC.with(|l| *l.borrow_mut() = Some(info.to_string()));
            prev(info);
        }));
    });
}

fn error_name(e: &VdbError) -> &'static str {
    match e {
        VdbError::Truncated { .. } => "Truncated",
        VdbError::BadMagic { .. } => "BadMagic",
        VdbError::Version(_) => "Version",
        VdbError::Corrupt { .. } => "Corrupt",
        VdbError::UnsupportedTransform { .. } => "UnsupportedTransform",
        VdbError::NoSuchGrid { .. } => "NoSuchGrid",
        VdbError::NotFloat { .. } => "NotFloat",
        VdbError::NotVec3 { .. } => "NotVec3",
        VdbError::NoFloatGrid { .. } => "NoFloatGrid",
        VdbError::Unsupported(_) => "Unsupported",
        VdbError::Read(_) => "Read",
        VdbError::Internal(_) => "Internal",
    }
}

/// Lists and reads every grid of `data` (those it lists, and `names`), and
/// builds the sparse grid of every tree read; records the outcome.
fn exercise(file: &str, what: &str, data: Vec<u8>, names: &[String], tally: &mut Tally) -> Option<VdbError> {
    tally.variants += 1;
    LAST_PANIC.with(|l| *l.borrow_mut() = None);
    let start = std::time::Instant::now();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut errors = Vec::new();
        let mut sparse_built = 0;
        let f = match VdbFile::from_bytes(data) {
            Ok(f) => f,
            Err(e) => return (Some(e), Vec::new(), 0),
        };
        let mut all: Vec<String> = f.grids().iter().map(|g| g.name.clone()).collect();
        for n in names {
            if !all.contains(n) {
                all.push(n.clone());
            }
        }
        for n in &all {
            match f.read_grid(n) {
                Ok(g) => {
                    if let Ok(sg) = SparseGrid::from_tree(&g.tree, g.transform) {
                        sparse_built += 1;
                        // A few lookups over whatever was read.
                        if let Some((lo, hi)) = sg.world_bounds() {
                            let _ = sg.lookup((lo + hi) * 0.5) + sg.lookup(lo) + sg.lookup(hi);
                            // (Over a few voxels only: bounds_in visits every brick of its box,
                            // and a corrupt background can make the box 4096^3.)
                            let _ = sg.bounds_in(lo, lo + 4.0 * g.transform.scale.abs().as_vec3());
                        }
                    }
                }
                Err(e) => errors.push(e),
            }
        }
        (None, errors, sparse_built)
    }));
    tally.slowest.push((start.elapsed().as_secs_f64(), format!("{file} {what}")));
    tally.slowest.sort_by(|a, b| b.0.total_cmp(&a.0));
    tally.slowest.truncate(3);
    let where_ = || LAST_PANIC.with(|l| l.borrow().clone()).unwrap_or_default();
    match result {
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            tally.escaped.push(format!("{file} {what}: panic escaped: {msg} ({})", where_()));
            None
        }
        Ok((header, errors, built)) => {
            tally.sparse_built += built;
            for e in header.iter().chain(&errors) {
                *tally.by_variant.entry(error_name(e)).or_default() += 1;
                if let VdbError::Internal(msg) = e {
                    tally.internal.push(format!("{file} {what}: Internal({msg}) [{}]", where_()));
                }
            }
            if header.is_some() {
                tally.header_errors += 1;
            } else if !errors.is_empty() {
                tally.grid_errors += 1;
            } else {
                tally.all_ok += 1;
            }
            header.or_else(|| errors.into_iter().next())
        }
    }
}

/// Byte positions to corrupt in a file: the whole header, each grid's
/// descriptor (name length, offsets), compression flags, topology start (buffer
/// count, background, tile and child counts, first origin, mask words), the
/// first value buffers (metadata byte, chunk size, Blosc header), the first leaf
/// buffer, and evenly spread positions to ~300 in all.
fn positions(len: usize, grid_layouts: &[(usize, usize, usize, usize, usize)], rng: &mut Rng) -> Vec<usize> {
    let mut p: Vec<usize> = (0..64.min(len)).collect();
    for &(desc, grid_pos, topo, block, end) in grid_layouts {
        p.extend(desc..desc + 4); // name length
        p.extend(grid_pos - 24..grid_pos + 8); // grid, block and end offsets; flags; metadata count
        p.extend([topo.saturating_sub(9), topo.saturating_sub(1)]); // last map member (exponent byte)
        p.extend(topo..topo + 28); // buffer count, background, tiles, children, origin
        for k in [0, 8, 100, 1000, 2047, 4095] {
            p.push(topo + 28 + k); // upper child mask words
            p.push(topo + 28 + 4096 + k); // upper value mask words
        }
        p.extend(topo + 28 + 8192..topo + 28 + 8192 + 25); // metadata byte, chunk size, Blosc header
        for k in [0, 7, 31, 63] {
            p.push(block + k); // first leaf's value mask
        }
        p.extend(block + 64..block + 64 + 25); // its metadata byte, chunk size, Blosc header
        p.push(end - 1);
    }
    while p.len() < 300 {
        p.push(rng.below(len));
    }
    p.retain(|&i| i < len);
    p.sort_unstable();
    p.dedup();
    p
}

#[test]
fn corrupt_files_never_panic() {
    install_panic_recorder();
    let m = manifest();
    let files = ["blob_float.vdb", "two_grids.vdb", "tiles.vdb", "plume.vdb"];
    let tallies: Vec<(String, Tally)> = std::thread::scope(|s| {
        let handles: Vec<_> = files
            .iter()
            .map(|&file| {
                let entry = m.get("files").get(file).clone();
                s.spawn(move || {
                    let data = bytes_of(file);
                    let len = data.len();
                    let grids = entry.get("grids").arr();
                    let names: Vec<String> = grids.iter().map(|g| g.get("name").str().to_owned()).collect();
                    let layouts: Vec<_> = grids
                        .iter()
                        .map(|g| {
                            let l = g.get("file_layout");
                            let pos = |k: &str| l.get(k).int() as usize;
                            let name = l.get("descriptor_name").str().len();
                            let ty = l.get("descriptor_type").str().len();
                            // name, type, empty parent, then three i64 offsets.
                            let desc = pos("grid_pos") - 24 - 4 - (4 + ty) - (4 + name);
                            (desc, pos("grid_pos"), pos("topology_pos"), pos("block_pos"), pos("end_pos"))
                        })
                        .collect();
                    let mut t = Tally::default();
                    // The file itself reads.
                    assert!(exercise(file, "unchanged", data.clone(), &names, &mut t).is_none(), "{file} unchanged");
                    // Truncations: every length below 512, then ~200 spread, and at each grid's offsets.
                    let mut cuts: Vec<usize> = (0..512.min(len)).collect();
                    cuts.extend((0..200).map(|k| 512 + k * (len - 512) / 200));
                    for &(desc, gp, topo, block, end) in &layouts {
                        cuts.extend([desc, gp, topo, block, end - 1, block + 64]);
                    }
                    cuts.sort_unstable();
                    cuts.dedup();
                    for &n in &cuts {
                        let e = exercise(file, &format!("truncated to {n} bytes"), data[..n].to_vec(), &names, &mut t);
                        assert!(
                            e.is_some() || !t.escaped.is_empty(),
                            "{file} truncated to {n} bytes read without error"
                        );
                    }
                    // Byte overwrites.
                    let mut rng = Rng(len as u64);
                    for i in positions(len, &layouts, &mut rng) {
                        for (op, f) in [
                            ("^= 0xff", (|b: u8| b ^ 0xFF) as fn(u8) -> u8),
                            ("= 0x00", |_| 0x00),
                            ("= 0xff", |_| 0xFF),
                        ] {
                            let mut v = data.clone();
                            v[i] = f(v[i]);
                            exercise(file, &format!("byte {i} (was {:#04x}) {op}", data[i]), v, &names, &mut t);
                        }
                    }
                    // Wrong magic.
                    let mut magics: Vec<[u8; 8]> = vec![[0; 8], [0xFF; 8], *b"VDB \0\0\0\0", *b" BDV\0\0\0\x01"];
                    for k in 0..8 {
                        let mut mg: [u8; 8] = data[..8].try_into().unwrap();
                        mg[k] ^= 0x01;
                        magics.push(mg);
                    }
                    for mg in magics {
                        let mut v = data.clone();
                        v[..8].copy_from_slice(&mg);
                        let e = exercise(file, &format!("magic {mg:02x?}"), v, &names, &mut t);
                        assert!(
                            matches!(e, Some(VdbError::BadMagic { ref found }) if found[..] == mg[..]),
                            "{file}: magic {mg:02x?}: {e:?}"
                        );
                    }
                    (file.to_owned(), t)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut total = Tally::default();
    for (file, t) in &tallies {
        let mut kinds: Vec<_> = t.by_variant.iter().collect();
        kinds.sort();
        println!(
            "{file}: {} variants: {} header errors, {} grid read errors, {} read fully ({} sparse grids built); errors by kind {:?}",
            t.variants, t.header_errors, t.grid_errors, t.all_ok, t.sparse_built, kinds
        );
        println!("{file}: slowest variants {:?}", t.slowest);
        total.variants += t.variants;
        total.header_errors += t.header_errors;
        total.grid_errors += t.grid_errors;
        total.all_ok += t.all_ok;
        total.internal.extend(t.internal.iter().cloned());
        total.escaped.extend(t.escaped.iter().cloned());
    }
    println!(
        "all: {} variants: {} errors ({} header, {} grid), {} Ok",
        total.variants,
        total.header_errors + total.grid_errors,
        total.header_errors,
        total.grid_errors,
        total.all_ok
    );
    for line in total.internal.iter().chain(&total.escaped) {
        println!("BUG: {line}");
    }
    assert!(total.escaped.is_empty(), "{} panics escaped:\n{}", total.escaped.len(), total.escaped.join("\n"));
    assert!(total.internal.is_empty(), "{} Internal errors:\n{}", total.internal.len(), total.internal.join("\n"));
}

// ------------------------------------------------------------------ clean errors

#[test]
fn wrong_magic_is_bad_magic() {
    let mut data = bytes_of("blob_float.vdb");
    data[0] ^= 0x55;
    let e = VdbFile::from_bytes(data.clone()).unwrap_err();
    assert_eq!(e, VdbError::BadMagic { found: data[..8].to_vec() });
    let msg = e.to_string();
    assert!(msg.contains(&format!("{:02x?}", &data[..8])), "{msg}");
    for short in [vec![], vec![0x20, 0x42, 0x44]] {
        let e = VdbFile::from_bytes(short.clone()).unwrap_err();
        assert_eq!(e, VdbError::BadMagic { found: short }, "{e}");
    }
    // A Mitsuba .vol is no .vdb.
    assert!(matches!(VdbFile::from_bytes(bytes_of("blob_twin.vol")), Err(VdbError::BadMagic { .. })));
}

#[test]
fn unsupported_version_is_named() {
    for v in [221u32, 225, 0, u32::MAX] {
        let mut data = bytes_of("blob_float.vdb");
        data[8..12].copy_from_slice(&v.to_le_bytes());
        let e = VdbFile::from_bytes(data).unwrap_err();
        assert_eq!(e, VdbError::Version(v));
        assert!(e.to_string().contains(&v.to_string()), "{e}");
    }
    let mut data = bytes_of("blob_float.vdb");
    data[8..12].copy_from_slice(&222u32.to_le_bytes());
    assert!(VdbFile::from_bytes(data).is_ok(), "222 is supported");
}

#[test]
fn rotation_is_an_unsupported_transform() {
    let m = manifest();
    let e = m.get("error_fixtures").get("rotated.vdb");
    assert_eq!(bytes_of("rotated.vdb").len() as i64, e.get("bytes").int());
    let f = open("rotated.vdb");
    assert_eq!(f.grids()[0].kind, ValueKind::Float);
    assert_eq!(f.choose(None).unwrap().1, GridChoice::Density);
    let err = f.read_grid("density").unwrap_err();
    let VdbError::UnsupportedTransform { map, reason } = &err else {
        panic!("expected UnsupportedTransform, got {err:?}")
    };
    assert_eq!(map, "AffineMap");
    let msg = err.to_string();
    assert!(msg.contains("AffineMap") && msg.contains("rotates"), "{msg}");
    // The message shows the matrix: its first element, cos(30 degrees) / 10.
    let m00 = e.get("grids").arr()[0].get("matrix_rows").arr()[0].arr()[0].num();
    assert!(reason.contains(&format!("{m00:?}")), "{m00:?} not in {msg}");
    println!("{msg}");
}

#[test]
fn missing_grid_lists_the_grids() {
    let f = open("two_grids.vdb");
    for err in [f.read_grid("smoke").unwrap_err(), f.choose(Some("smoke")).unwrap_err()] {
        let VdbError::NoSuchGrid { name, available } = &err else { panic!("expected NoSuchGrid, got {err:?}") };
        assert_eq!(name, "smoke");
        assert!(available.contains("\"density\"") && available.contains("\"temperature\""), "{available}");
        let msg = err.to_string();
        assert!(
            msg.contains("\"smoke\"")
                && msg.contains("density")
                && msg.contains("temperature")
                && msg.contains("Tree_float_5_4_3"),
            "{msg}"
        );
    }
}

#[test]
fn vector_grid_is_not_float() {
    let m = manifest();
    assert_eq!(bytes_of("vector.vdb").len() as i64, m.get("error_fixtures").get("vector.vdb").get("bytes").int());
    let f = open("vector.vdb");
    let names: Vec<_> = f.grids().iter().map(|g| (g.name.as_str(), g.type_name.as_str(), g.kind)).collect();
    assert_eq!(
        names,
        [("velocity", "Tree_vec3s_5_4_3", ValueKind::Other), ("density", "Tree_float_5_4_3", ValueKind::Float)]
    );
    for err in [f.read_grid("velocity").unwrap_err(), f.choose(Some("velocity")).unwrap_err()] {
        assert_eq!(err, VdbError::NotFloat { name: "velocity".into(), type_name: "Tree_vec3s_5_4_3".into() });
        let msg = err.to_string();
        assert!(msg.contains("velocity") && msg.contains("Tree_vec3s_5_4_3"), "{msg}");
    }
    let (info, choice) = f.choose(None).unwrap();
    assert_eq!((info.name.as_str(), choice), ("density", GridChoice::Density));
    let g = f.read_grid("density").unwrap();
    assert_eq!(g.tree.active_voxel_count(), 1);
    assert_eq!(sparse(&g).voxel(IVec3::ZERO), 1.0);

    // Rename "density" and make its type unknown (same lengths, in place):
    // no scalar float grid is left.
    let mut data = bytes_of("vector.vdb");
    let desc = b"\x07\x00\x00\x00density\x10\x00\x00\x00Tree_float_5_4_3";
    let at = data.windows(desc.len()).position(|w| w == desc).expect("density descriptor");
    data[at + 4..at + 11].copy_from_slice(b"dens1ty");
    data[at + 15..at + 31].copy_from_slice(b"Tree_fl0at_5_4_3");
    let f = VdbFile::from_bytes(data).unwrap();
    let err = f.choose(None).unwrap_err();
    let VdbError::NoFloatGrid { available } = &err else { panic!("expected NoFloatGrid, got {err:?}") };
    assert!(
        available.contains("velocity") && available.contains("Tree_vec3s_5_4_3") && available.contains("dens1ty"),
        "{available}"
    );
    assert!(matches!(f.read_grid("dens1ty"), Err(VdbError::NotFloat { .. })));
}
