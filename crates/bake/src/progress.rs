//! How a bake reports its progress while it runs, without knowing what draws it: the caller passes
//! anything implementing [`Progress`] (the `lodbake` binary adapts a terminal progress bar to it;
//! [`NoProgress`] shows nothing). Calls come from the rayon worker threads, hence `Sync`.

/// Receives a bake's phases and tile count. Every method defaults to doing nothing.
pub trait Progress: Sync {
    /// A new phase starts: "building BVH", "casting rays", "dilating", "encoding".
    fn phase(&self, _name: &str) {}
    /// The ray phase is about to trace `total` tiles of 16 x 16 texels.
    fn tiles(&self, _total: u64) {}
    /// One more tile is traced (called from any thread, `total` times in all).
    fn tile_done(&self) {}
    /// The bake is over (maps encoded); nothing more is reported.
    fn finished(&self) {}
}

/// A [`Progress`] that ignores everything: for tests, benchmarks and callers without a display.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}
