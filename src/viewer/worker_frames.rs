//! The frames of a sequence scene, for the worker: the frame a job shows comes
//! from the frame cache (loaded on the worker's thread if the cache does not hold
//! it yet) and is handed to the build's bake cache, and the cache is told where
//! the playhead is so that it loads the next frames on its own thread.
//!
//! How it works: [`FrameFeed::prepare`] runs before each build. For a scene
//! whose density is a sequence it finds the frame source (the sequence, its
//! placement, its emission: [`frame_source`]), makes it the cache's source, sets
//! the budget from `animation.cache_mb` and the playhead from the job's frame,
//! and preloads that frame (its velocity too, with a shutter) into the
//! [`BakeCache`]. A frame that fails to load
//! fails the build with its message, so the image of the last good frame stays
//! on screen under the error.

use crate::render_scene::BakeCache;
use crate::render_scene::sequence::{LoadedFrame, frame_source};
use crate::sequence::cache::{CacheStats, FrameCache};
use crate::viewer::worker::Job;
use std::sync::Arc;

/// The viewer's frame cache, shared by the worker (which fills it) and the UI
/// (which shows what it holds).
#[derive(Clone)]
pub struct FrameFeed {
    cache: Arc<FrameCache<LoadedFrame>>,
}

impl Default for FrameFeed {
    fn default() -> Self {
        let budget = crate::scene::AnimationDesc::default().cache_mb * 1_000_000;
        Self { cache: Arc::new(FrameCache::new(budget)) }
    }
}

impl FrameFeed {
    /// What the cache holds.
    pub fn stats(&self) -> CacheStats {
        self.cache.stats()
    }

    /// Puts the frame `job` shows into `bake`, from the cache or read now.
    pub fn prepare(&self, job: &Job, bake: &mut BakeCache) -> Result<(), String> {
        let scene = &job.scene;
        let Some(source) = frame_source(scene, &job.assets, bake).map_err(|e| e.to_string())? else {
            return Ok(());
        };
        let t = &source.timeline;
        let frame = t.frame_of(&scene.animation).map_err(|e| e.to_string())?;
        self.cache.set_budget(scene.animation.cache_mb.saturating_mul(1_000_000));
        self.cache.set_source(&source.key, t.first, t.last, t.looping, source.loader.clone());
        self.cache.set_playhead(frame);
        match self.cache.get_or_load(frame) {
            Some(Ok(f)) => {
                let emission = f.emission.as_ref().map(|(d, e)| (d, e.clone()));
                bake.preload_vdb(&f.desc, &job.assets, f.density.clone(), emission, f.velocity.clone());
                Ok(())
            }
            Some(Err(e)) => Err(format!("frame {frame}: {e}")),
            None => Ok(()),
        }
    }
}
