//! Frames of a sequence loaded ahead of the playhead on a background thread,
//! within a memory budget.
//!
//! How it works: a [`FrameCache`] holds, for one source (a sequence with the
//! settings that shape its frames, told apart by a key string), the frames loaded
//! so far with their size in bytes, and a loader thread. The owner says where the
//! playhead is ([`FrameCache::set_playhead`]); the thread then loads, one at a
//! time, the nearest frame ahead in playback order (wrapping past the last frame
//! when playback loops) that is neither loaded nor failed, through the loader
//! function of the source. A loaded frame is kept if the budget allows, after
//! evicting the frames farthest ahead of the playhead (a frame behind it is the
//! farthest: it comes back only after a wrap); it is dropped instead when every
//! kept frame is nearer than it, and loading ahead stops there. So the bytes held
//! never exceed the budget. A frame that fails to load is remembered with its
//! message (the viewer shows it as a warning and keeps the last good frame) and
//! not tried again until the source changes. The frame being shown may be
//! loaded on the caller's thread ([`FrameCache::get_or_load`]) and is inserted by
//! the same rule. Changing the source empties the cache; a load of the old source
//! that finishes afterwards is discarded.

use std::collections::BTreeMap;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Instant;

/// Loads one frame: the data and its size in bytes, or why not.
pub type Loader<T> = Arc<dyn Fn(i64) -> Result<(T, u64), String> + Send + Sync>;

/// What the cache holds, for the status bar and the timeline.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CacheStats {
    /// Frames held, ascending.
    pub frames: Vec<i64>,
    /// Frames that failed, with why.
    pub failed: Vec<(i64, String)>,
    /// Bytes held.
    pub bytes: u64,
    /// The budget in bytes.
    pub budget_bytes: u64,
    /// Time the last frame took to load, ms.
    pub last_load_ms: Option<f64>,
    /// Mean load time, ms.
    pub mean_load_ms: Option<f64>,
}

/// One sequence's frames and how playback moves through them.
struct Source<T> {
    key: String,
    first: i64,
    last: i64,
    looping: bool,
    loader: Loader<T>,
}

struct State<T> {
    source: Option<Source<T>>,
    /// Increases with every new source, so a load of an old one is discarded.
    generation: u64,
    playhead: i64,
    budget_bytes: u64,
    frames: BTreeMap<i64, (Arc<T>, u64)>,
    failed: BTreeMap<i64, String>,
    /// Frames too far ahead to fit: not loaded again until the playhead moves.
    full_at: Option<i64>,
    loading: Option<i64>,
    loads: u32,
    load_ms_sum: f64,
    last_load_ms: Option<f64>,
    stop: bool,
}

struct Shared<T> {
    state: Mutex<State<T>>,
    wake: Condvar,
}

/// A frame cache with its loader thread (stopped when the cache is dropped).
pub struct FrameCache<T: Send + Sync + 'static> {
    shared: Arc<Shared<T>>,
}

impl<T: Send + Sync + 'static> FrameCache<T> {
    /// An empty cache holding at most `budget_bytes`, with its thread started.
    pub fn new(budget_bytes: u64) -> Self {
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                source: None,
                generation: 0,
                playhead: 0,
                budget_bytes,
                frames: BTreeMap::new(),
                failed: BTreeMap::new(),
                full_at: None,
                loading: None,
                loads: 0,
                load_ms_sum: 0.0,
                last_load_ms: None,
                stop: false,
            }),
            wake: Condvar::new(),
        });
        let worker = shared.clone();
        // Without the thread the cache still answers `get_or_load`; loading
        // ahead is what is lost, so a failed spawn is not an error.
        let _ = std::thread::Builder::new().name("volscope-frame-cache".into()).spawn(move || load_ahead(&worker));
        Self { shared }
    }

    fn lock(&self) -> MutexGuard<'_, State<T>> {
        lock(&self.shared)
    }

    /// Makes `key` the source (emptying the cache if it was another), with its
    /// frame range, playback order and loader.
    pub fn set_source(&self, key: &str, first: i64, last: i64, looping: bool, loader: Loader<T>) {
        let mut s = self.lock();
        let same = s.source.as_ref().is_some_and(|src| src.key == key && (src.first, src.last) == (first, last));
        if !same {
            s.frames.clear();
            s.failed.clear();
            s.full_at = None;
            s.generation += 1;
        }
        s.source = Some(Source { key: key.to_owned(), first, last, looping, loader });
        drop(s);
        self.shared.wake.notify_all();
    }

    /// Changes the budget, evicting what no longer fits.
    pub fn set_budget(&self, budget_bytes: u64) {
        let mut s = self.lock();
        s.budget_bytes = budget_bytes;
        s.full_at = None;
        while s.held_bytes() > s.budget_bytes {
            let Some(far) = s.farthest() else { break };
            s.frames.remove(&far);
        }
        drop(s);
        self.shared.wake.notify_all();
    }

    /// Moves the playhead: loading ahead goes on from there.
    pub fn set_playhead(&self, frame: i64) {
        let mut s = self.lock();
        if s.playhead != frame {
            s.playhead = frame;
            s.full_at = None;
        }
        drop(s);
        self.shared.wake.notify_all();
    }

    /// The frame if it is held (`Some(Err)` if it failed to load).
    pub fn get(&self, frame: i64) -> Option<Result<Arc<T>, String>> {
        let s = self.lock();
        if let Some((t, _)) = s.frames.get(&frame) {
            return Some(Ok(t.clone()));
        }
        s.failed.get(&frame).map(|e| Err(e.clone()))
    }

    /// The frame, loaded on this thread if it is not held (and then kept if the
    /// budget allows). `None` without a source.
    pub fn get_or_load(&self, frame: i64) -> Option<Result<Arc<T>, String>> {
        if let Some(held) = self.get(frame) {
            return Some(held);
        }
        let (loader, generation) = {
            let s = self.lock();
            (s.source.as_ref()?.loader.clone(), s.generation)
        };
        let start = Instant::now();
        let result = loader(frame);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let mut s = self.lock();
        let out = s.insert(generation, frame, result, ms);
        drop(s);
        self.shared.wake.notify_all();
        Some(out)
    }

    /// What is held.
    pub fn stats(&self) -> CacheStats {
        let s = self.lock();
        CacheStats {
            frames: s.frames.keys().copied().collect(),
            failed: s.failed.iter().map(|(f, e)| (*f, e.clone())).collect(),
            bytes: s.held_bytes(),
            budget_bytes: s.budget_bytes,
            last_load_ms: s.last_load_ms,
            mean_load_ms: (s.loads > 0).then(|| s.load_ms_sum / s.loads as f64),
        }
    }

    /// True while nothing is being loaded and nothing more would be (for tests
    /// and benchmarks that wait for the cache to fill).
    pub fn is_idle(&self) -> bool {
        let s = self.lock();
        s.loading.is_none() && s.next_to_load().is_none()
    }
}

impl<T: Send + Sync + 'static> Drop for FrameCache<T> {
    fn drop(&mut self) {
        self.lock().stop = true;
        self.shared.wake.notify_all();
    }
}

fn lock<T>(shared: &Shared<T>) -> MutexGuard<'_, State<T>> {
    // A loader that panicked poisons nothing of value: the map stays consistent
    // (every change is made under the lock in one step).
    shared.state.lock().unwrap_or_else(|p| p.into_inner())
}

impl<T> State<T> {
    fn held_bytes(&self) -> u64 {
        self.frames.values().map(|(_, b)| *b).sum()
    }

    /// How far ahead of the playhead `frame` is in playback order.
    fn ahead(&self, frame: i64) -> u64 {
        let Some(src) = &self.source else { return u64::MAX };
        let len = (src.last - src.first + 1) as u64;
        if frame >= self.playhead {
            (frame - self.playhead) as u64
        } else if src.looping {
            // Reached after the wrap: through the end, then from the first frame.
            (src.last - self.playhead) as u64 + 1 + (frame - src.first) as u64
        } else {
            // Behind the playhead with no wrap: farther than any frame ahead.
            len + (self.playhead - frame) as u64
        }
    }

    fn farthest(&self) -> Option<i64> {
        self.frames.keys().copied().max_by_key(|&f| self.ahead(f))
    }

    /// The nearest frame ahead that is neither held nor failed, unless loading
    /// ahead stopped there for lack of room.
    fn next_to_load(&self) -> Option<i64> {
        let src = self.source.as_ref()?;
        let len = (src.last - src.first + 1) as u64;
        let start = self.playhead.clamp(src.first, src.last);
        let mut f = start;
        for _ in 0..len {
            if !self.frames.contains_key(&f) && !self.failed.contains_key(&f) && self.loading != Some(f) {
                let blocked = self.full_at.is_some_and(|full| self.ahead(f) >= self.ahead(full));
                return (!blocked).then_some(f);
            }
            f = if f >= src.last {
                if !src.looping {
                    return None;
                }
                src.first
            } else {
                f + 1
            };
        }
        None
    }

    /// Keeps a loaded frame if the budget allows (evicting farther frames).
    fn insert(
        &mut self,
        generation: u64,
        frame: i64,
        result: Result<(T, u64), String>,
        ms: f64,
    ) -> Result<Arc<T>, String> {
        let stale = generation != self.generation;
        let (t, bytes) = match result {
            Ok(ok) => ok,
            Err(e) => {
                if !stale {
                    self.failed.insert(frame, e.clone());
                }
                return Err(e);
            }
        };
        let t = Arc::new(t);
        if stale {
            return Ok(t);
        }
        self.loads += 1;
        self.load_ms_sum += ms;
        self.last_load_ms = Some(ms);
        let mine = self.ahead(frame);
        while self.held_bytes() + bytes > self.budget_bytes {
            match self.farthest() {
                Some(far) if self.ahead(far) > mine => {
                    self.frames.remove(&far);
                }
                _ => break,
            }
        }
        if self.held_bytes() + bytes <= self.budget_bytes {
            self.frames.insert(frame, (t.clone(), bytes));
        } else {
            self.full_at = Some(frame);
        }
        Ok(t)
    }
}

/// The loader thread: waits for work, loads one frame at a time outside the lock.
fn load_ahead<T>(shared: &Shared<T>) {
    let mut s = lock(shared);
    loop {
        if s.stop {
            return;
        }
        let Some(frame) = s.next_to_load() else {
            s = shared.wake.wait(s).unwrap_or_else(|p| p.into_inner());
            continue;
        };
        let Some(loader) = s.source.as_ref().map(|src| src.loader.clone()) else { continue };
        let generation = s.generation;
        s.loading = Some(frame);
        drop(s);
        let start = Instant::now();
        let result = loader(frame);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        s = lock(shared);
        s.loading = None;
        // The result is returned to nobody: only kept.
        let _ = s.insert(generation, frame, result, ms);
        shared.wake.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    /// A loader whose frame f weighs `bytes` and fails for the frames in `bad`.
    fn loader(bytes: u64, bad: &'static [i64]) -> Loader<i64> {
        Arc::new(move |f| if bad.contains(&f) { Err(format!("frame {f} unreadable")) } else { Ok((f * 10, bytes)) })
    }

    fn wait_idle(c: &FrameCache<i64>) {
        let start = Instant::now();
        while !c.is_idle() {
            assert!(start.elapsed() < Duration::from_secs(10), "the cache never settled: {:?}", c.stats());
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    #[test]
    fn loads_ahead_of_the_playhead_and_never_exceeds_the_budget() {
        let c = FrameCache::new(350);
        c.set_source("a", 1, 20, true, loader(100, &[]));
        c.set_playhead(5);
        wait_idle(&c);
        let st = c.stats();
        assert_eq!(st.frames, vec![5, 6, 7], "the three nearest frames ahead fit in 350 bytes");
        assert!(st.bytes <= st.budget_bytes);
        // Moving on: the frames behind go first, the next ones are loaded.
        c.set_playhead(7);
        wait_idle(&c);
        assert_eq!(c.stats().frames, vec![7, 8, 9]);
        // Near the end the load wraps to the first frames when looping.
        c.set_playhead(19);
        wait_idle(&c);
        assert_eq!(c.stats().frames, vec![1, 19, 20]);
        assert_eq!(*c.get(20).unwrap().unwrap(), 200);
        assert!(c.stats().bytes <= 350);
    }

    #[test]
    fn holding_does_not_wrap_and_a_frame_loaded_in_place_obeys_the_budget() {
        let c = FrameCache::new(250);
        c.set_source("a", 1, 10, false, loader(100, &[]));
        c.set_playhead(10);
        wait_idle(&c);
        assert_eq!(c.stats().frames, vec![10]);
        // A scrub back loads on the caller's thread and keeps what fits.
        assert_eq!(*c.get_or_load(2).unwrap().unwrap(), 20);
        c.set_playhead(2);
        wait_idle(&c);
        let st = c.stats();
        assert_eq!(st.frames, vec![2, 3]);
        assert!(st.bytes <= 250 && st.mean_load_ms.is_some());
    }

    #[test]
    fn failed_frames_are_remembered_and_skipped() {
        let c = FrameCache::new(1000);
        c.set_source("a", 1, 5, false, loader(100, &[3]));
        c.set_playhead(1);
        wait_idle(&c);
        let st = c.stats();
        assert_eq!(st.frames, vec![1, 2, 4, 5]);
        assert_eq!(st.failed, vec![(3, "frame 3 unreadable".to_owned())]);
        assert_eq!(c.get(3), Some(Err("frame 3 unreadable".into())));
    }

    #[test]
    fn a_new_source_empties_the_cache_and_a_smaller_budget_evicts() {
        let c = FrameCache::new(1000);
        c.set_source("a", 1, 5, false, loader(100, &[]));
        c.set_playhead(1);
        wait_idle(&c);
        assert_eq!(c.stats().frames.len(), 5);
        c.set_budget(200);
        assert_eq!(c.stats().frames, vec![1, 2]);
        c.set_source("b", 1, 5, false, loader(50, &[]));
        let st = c.stats();
        assert_eq!(st.bytes, 50 * st.frames.len() as u64, "only frames of the new source are held");
        wait_idle(&c);
        assert_eq!(c.stats().frames, vec![1, 2, 3, 4]);
        assert_eq!(c.stats().bytes, 200);
    }

    #[test]
    fn a_frame_larger_than_the_budget_is_served_but_not_kept() {
        let c = FrameCache::new(50);
        c.set_source("a", 1, 3, false, loader(100, &[]));
        assert_eq!(*c.get_or_load(2).unwrap().unwrap(), 20);
        wait_idle(&c);
        assert_eq!(c.stats().bytes, 0);
    }
}
