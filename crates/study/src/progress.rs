//! How a stage reports progress: a callback the runner owns (it draws the bars; the library
//! prints nothing).

/// Called as work completes with `(done, total)` units of the stage's work (solves, sets,
/// evaluations); it may be called from several threads at once and `done` need not arrive
/// in order.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// A progress callback that ignores every report.
pub fn silent(_done: usize, _total: usize) {}
