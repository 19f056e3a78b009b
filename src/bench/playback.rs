//! Sequence playback (`volscope bench --playback`): how fast a simulated OpenVDB
//! sequence plays from the viewer's frame cache, what the cache holds, and what a
//! frame costs on each backend.
//!
//! How it works: a sequence of `frames` frames of a `res` x 1.5 `res` x `res`
//! smoke plume is simulated once (frame n after n steps, from step
//! [`WARMUP_STEPS`] on, so the plume has risen) and written with
//! [`crate::sequence::write`] under a folder kept between runs (keyed by the size
//! and the frame count). Its scene is the `smoke_sequence` preset's look (ray
//! marcher, 80 steps, light baked at 64 voxels). Every frame is loaded into a
//! [`FrameCache`] first (load time per frame, bytes held). Then playback runs
//! as the viewer's worker does per frame: the frame handed from the cache to the
//! bake cache, the scene built (majorant grid and light bake of that frame), the
//! renderer given the new scene (on the GPU: the upload), and one frame rendered
//! at `size`; twice through the sequence, the first pass untimed. The figure is
//! frames per second over the timed pass.

use crate::backend::{self, Backend, ImageSize};
use crate::error::SceneError;
use crate::render_scene::BakeCache;
use crate::render_scene::sequence::{LoadedFrame, frame_source};
use crate::scene::Scene;
use crate::sequence::cache::FrameCache;
use crate::smoke::Smoke;
use crate::{AssetSource, RenderScene};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Solver steps before the first written frame.
pub const WARMUP_STEPS: u32 = 24;

/// One backend's playback figures.
#[derive(Clone, Debug, PartialEq)]
pub struct Playback {
    /// The backend.
    pub backend: Backend,
    /// Frames per second over the timed pass.
    pub fps: f64,
    /// Mean build per frame (majorant grid, light bake), ms.
    pub build_ms: f64,
    /// Mean scene change per frame (the GPU's upload), ms.
    pub upload_ms: f64,
    /// Mean render of one frame, ms.
    pub render_ms: f64,
}

/// What the sequence and its cache cost.
#[derive(Clone, Debug, PartialEq)]
pub struct SequenceCost {
    /// Frames.
    pub frames: u32,
    /// Cells on the longest side.
    pub res: u32,
    /// Bytes on disk, all frames.
    pub disk_bytes: u64,
    /// Bytes the cache holds with every frame loaded.
    pub cache_bytes: u64,
    /// The cache's budget, bytes.
    pub budget_bytes: u64,
    /// Frames the cache holds.
    pub cached: usize,
    /// Mean load (read, decode, place) per frame, ms.
    pub load_ms: f64,
}

/// The scene of the benchmark's sequence at `pattern`.
fn scene_text(pattern: &str) -> String {
    format!(
        "background = [0.02, 0.025, 0.035]\n[camera]\neye = [0.0, 0.1, 3.3]\ntarget = [0.0, 0.05, 0.0]\n\
         [volume]\nshape = \"box\"\nmin = [-0.75, -1.0, -0.75]\nmax = [0.75, 1.0, 0.75]\n\
         [medium]\nsigma_a = 1.5\nsigma_s = 6.0\ng = 0.3\n\
         density = {{ kind = \"vdb\", path = {pattern:?}, grid = \"density\" }}\n\
         emission = {{ kind = \"blackbody\", grid = \"temperature\", intensity = 6.0 }}\n\
         [light]\ndir_to_light = [-0.5, 1.0, 0.45]\nirradiance = [3.0, 3.1, 3.4]\n\
         [render]\nsteps = 80\nlight_steps = 16\nbake_light = 64\n[animation]\nfps = 24\n"
    )
}

/// Simulates and writes the sequence into `dir` unless its last frame is there;
/// returns the scene that plays it.
pub fn sequence_scene(dir: &Path, res: u32, frames: u32) -> Result<Scene, SceneError> {
    let dir = dir.join(format!("smoke_{res}_{frames}"));
    let pattern = dir.join("smoke_####.vdb").to_string_lossy().into_owned();
    let last = dir.join(format!("smoke_{frames:04}.vdb"));
    if !last.is_file() {
        let io = |e: std::io::Error| SceneError::invalid("--playback", dir.display().to_string(), e.to_string());
        std::fs::create_dir_all(&dir).map_err(io)?;
        let y = res * 3 / 2;
        let text = format!(
            "[volume]\nshape = \"box\"\nmin = [-0.75, -1.0, -0.75]\nmax = [0.75, 1.0, 0.75]\n\
             [medium.density]\nkind = \"smoke\"\nresolution = [{res}, {y}, {res}]\nvorticity = 0.4\n\
             emitter = {{ center = [0.0, -0.75, 0.0], radius = 0.25, density_rate = 6.0, temperature_k = 1800.0 }}\n"
        );
        let scene = crate::scene::load::parse_scene(&text, "playback bench")?;
        let crate::scene::DensityDesc::Smoke(desc) = &scene.medium.density else {
            return Err(SceneError::invalid("medium.density", "not smoke", "the playback bench's simulation"));
        };
        let (min, max) = (glam::Vec3::new(-0.75, -1.0, -0.75), glam::Vec3::new(0.75, 1.0, 0.75));
        let mut sim = Smoke::new(desc, min, max)?;
        for _ in 0..WARMUP_STEPS {
            sim.step();
        }
        let options = crate::vdb::write::WriteOptions { compression: Default::default(), overwrite: true };
        for f in 1..=frames {
            sim.step();
            let path = dir.join(format!("smoke_{f:04}.vdb"));
            crate::sequence::write::write_smoke_frame(&sim, min, max, &path, options, 0.0)
                .map_err(|e| SceneError::invalid("--playback", path.display().to_string(), e.to_string()))?;
        }
    }
    crate::scene::load::parse_scene(&scene_text(&pattern), "playback bench")
}

/// Loads every frame of `scene`'s sequence into a fresh cache of `budget_bytes`.
pub fn fill_cache(
    scene: &Scene,
    res: u32,
    budget_bytes: u64,
) -> Result<(FrameCache<LoadedFrame>, SequenceCost, BakeCache), SceneError> {
    let assets = AssetSource::Dir(PathBuf::from("."));
    let mut bake = BakeCache::default();
    let Some(source) = frame_source(scene, &assets, &mut bake)? else {
        return Err(SceneError::invalid("medium.density", "not a sequence", "the playback bench plays a sequence"));
    };
    let t = &source.timeline;
    let cache = FrameCache::new(budget_bytes);
    cache.set_source(&source.key, t.first, t.last, t.looping, source.loader.clone());
    cache.set_playhead(t.first);
    let start = Instant::now();
    while !cache.is_idle() && start.elapsed() < Duration::from_secs(600) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let stats = cache.stats();
    let pattern = t.files()?;
    let disk_bytes =
        t.on_disk.iter().filter_map(|&f| std::fs::metadata(pattern.path_for(f)).ok()).map(|m| m.len()).sum();
    let cost = SequenceCost {
        frames: t.len() as u32,
        res,
        disk_bytes,
        cache_bytes: stats.bytes,
        budget_bytes: stats.budget_bytes,
        cached: stats.frames.len(),
        load_ms: stats.mean_load_ms.unwrap_or(0.0),
    };
    Ok((cache, cost, bake))
}

/// Plays the sequence of `scene` from `cache` on `backend` at `size`.
pub fn play(
    scene: &Scene,
    cache: &FrameCache<LoadedFrame>,
    bake: &mut BakeCache,
    backend_kind: Backend,
    gpu: Option<&crate::gpu::GpuContext>,
    size: ImageSize,
) -> Result<Playback, Box<dyn std::error::Error + Send + Sync>> {
    let assets = AssetSource::Dir(PathBuf::from("."));
    let t = crate::sequence::Timeline::of(scene, &assets)?.ok_or("not a sequence")?;
    let build = |frame: i64, bake: &mut BakeCache| -> Result<RenderScene, Box<dyn std::error::Error + Send + Sync>> {
        let mut s = scene.clone();
        s.animation.frame = Some(frame);
        let f = cache.get_or_load(frame).ok_or("no source")??;
        let emission = f.emission.as_ref().map(|(d, e)| (d, e.clone()));
        bake.preload_vdb(&f.desc, &assets, f.density.clone(), emission, f.velocity.clone());
        Ok(RenderScene::build_cached(&s, &assets, bake)?)
    };
    let first = std::sync::Arc::new(build(t.first, bake)?);
    let mut renderer = backend::open(backend_kind, gpu, first, size)?;
    let (mut build_ms, mut upload_ms, mut render_ms) = (0.0, 0.0, 0.0);
    let mut timed = Duration::ZERO;
    for pass in 0..2 {
        for frame in t.first..=t.last {
            let start = Instant::now();
            let s = std::sync::Arc::new(build(frame, bake)?);
            let built = start.elapsed();
            renderer.set_scene(s)?;
            let uploaded = start.elapsed();
            backend::render_frames(renderer.as_mut(), 1, |_| {})?;
            let done = start.elapsed();
            if pass == 1 {
                build_ms += built.as_secs_f64() * 1e3;
                upload_ms += (uploaded - built).as_secs_f64() * 1e3;
                render_ms += (done - uploaded).as_secs_f64() * 1e3;
                timed += done;
            }
        }
    }
    let n = t.len() as f64;
    Ok(Playback {
        backend: backend_kind,
        fps: n / timed.as_secs_f64().max(1e-9),
        build_ms: build_ms / n,
        upload_ms: upload_ms / n,
        render_ms: render_ms / n,
    })
}

/// The playback table.
pub fn playback_table(cost: &SequenceCost, rows: &[Playback], size: ImageSize) -> String {
    let mb = |b: u64| b as f64 / 1e6;
    let mut out = format!(
        "sequence: {} frames of a {}-cell plume: {:.1} MB on disk; the cache holds {} frames in {:.1} MB (budget {:.0} MB), \
         {:.1} ms a frame to load\n\n",
        cost.frames,
        cost.res,
        mb(cost.disk_bytes),
        cost.cached,
        mb(cost.cache_bytes),
        mb(cost.budget_bytes),
        cost.load_ms
    );
    out.push_str(&format!(
        "| backend | {}x{} fps | build ms | scene change (upload) ms | render ms |\n|---|---|---|---|---|\n",
        size.width, size.height
    ));
    for r in rows {
        out.push_str(&format!(
            "| {} | {:.1} | {:.1} | {:.2} | {:.1} |\n",
            r.backend.label(),
            r.fps,
            r.build_ms,
            r.upload_ms,
            r.render_ms
        ));
    }
    out
}
