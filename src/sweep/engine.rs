//! Parallel evaluation in index-ordered blocks: a chunk of blocks is filled
//! in parallel (each block from its own index range only), then handed on
//! in index order. The output depends on the indices alone, never on the
//! thread count or on which thread filled which block.

use std::ops::Range;

use rayon::prelude::*;

use super::grid::{Grid, GridPoint};
use crate::model::{CycleModel, CycleResult};

/// Rows per block: large enough to amortise scheduling, small enough that
/// a chunk of blocks stays a few megabytes.
pub const BLOCK_ROWS: usize = 4096;

/// Blocks per chunk for the current rayon pool (a few per thread, so an
/// uneven block does not idle the others).
pub fn blocks_per_chunk() -> usize {
    4 * rayon::current_num_threads().max(1)
}

/// Runs `range` through `fill` in blocks of `block_len` indices and hands
/// the filled buffers to `consume` in index order (it should write and
/// clear them), calling `progress(done, total)` after each chunk.
///
/// `bufs` is split in two halves: while `consume` writes one half's chunk,
/// the other half is filled in parallel with the next chunk, so writing
/// overlaps computing. Memory is `bufs`, whatever the range.
///
/// # Panics
/// If `bufs` is empty.
pub fn run_ordered<T, E>(
    range: Range<u64>,
    block_len: usize,
    bufs: &mut [T],
    fill: impl Fn(Range<u64>, &mut T) + Sync,
    mut consume: impl FnMut(&mut T) -> Result<(), E> + Send,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<(), E>
where
    T: Send,
    E: Send,
{
    assert!(!bufs.is_empty(), "run_ordered needs at least one buffer");
    let total = range.end.saturating_sub(range.start);
    let block = block_len.max(1) as u64;
    let half = bufs.len().div_ceil(2);
    // With one buffer `b` is empty: no overlap, one block at a time.
    let (mut a, mut b) = bufs.split_at_mut(half);
    // Fills `bufs` from `start` on; returns the end of what it covered and
    // how many buffers it used.
    let fill_chunk = |bufs: &mut [T], start: u64| -> (u64, usize) {
        bufs.par_iter_mut().enumerate().for_each(|(k, buf)| {
            let lo = start.saturating_add(k as u64 * block).min(range.end);
            let hi = lo.saturating_add(block).min(range.end);
            if lo < hi {
                fill(lo..hi, buf);
            }
        });
        let end = start
            .saturating_add(bufs.len() as u64 * block)
            .min(range.end);
        (end, (end - start).div_ceil(block) as usize)
    };
    let consume_all = |bufs: &mut [T], consume: &mut dyn FnMut(&mut T) -> Result<(), E>| {
        bufs.iter_mut().try_for_each(consume)
    };
    let mut start = range.start;
    if start >= range.end {
        return Ok(());
    }
    let (mut end, mut used) = fill_chunk(a, start);
    loop {
        let next = end;
        if next >= range.end || b.is_empty() {
            consume_all(&mut a[..used], &mut consume)?;
            progress(end - range.start, total);
            if next >= range.end {
                return Ok(());
            }
            start = next;
            (end, used) = fill_chunk(a, start);
            continue;
        }
        // Write this chunk while the next one is computed.
        let (written, (n_end, n_used)) = rayon::join(
            || consume_all(&mut a[..used], &mut consume),
            || fill_chunk(b, next),
        );
        written?;
        progress(end - range.start, total);
        std::mem::swap(&mut a, &mut b);
        (end, used) = (n_end, n_used);
    }
}

/// One evaluated grid point.
#[derive(Debug, Clone, Copy)]
pub struct SweepRow<'a> {
    /// Index in the full grid.
    pub index: u64,
    /// Name of the point's vehicle.
    pub vehicle: &'a str,
    /// The inputs.
    pub point: GridPoint,
    /// What the model says.
    pub result: CycleResult,
}

/// Evaluates the points `range` of `grid` with `models` (one per vehicle
/// of the grid, in its order) and streams them: `per_row` turns each row
/// into the block buffer `T` (in parallel), `consume` takes the buffers in
/// index order. Generic over the model, so any [`CycleModel`] sweeps.
///
/// # Panics
/// If `models` does not hold one model per vehicle of `grid`, or `bufs`
/// is empty.
pub fn sweep<M, T, E>(
    grid: &Grid,
    models: &[M],
    range: Range<u64>,
    bufs: &mut [T],
    per_row: impl Fn(&SweepRow, &mut T) + Sync,
    consume: impl FnMut(&mut T) -> Result<(), E> + Send,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<(), E>
where
    M: CycleModel,
    T: Send,
    E: Send,
{
    assert_eq!(
        models.len(),
        grid.vehicles().len(),
        "one model per vehicle of the grid"
    );
    let range = range.start.min(grid.len())..range.end.min(grid.len());
    run_ordered(
        range,
        BLOCK_ROWS,
        bufs,
        |r, buf| {
            for index in r {
                let point = grid.point(index);
                let (setting, cond) = point.setting();
                let result = models[point.vehicle].evaluate_cycle(&setting, &cond);
                let row = SweepRow {
                    index,
                    vehicle: &grid.vehicles()[point.vehicle],
                    point,
                    result,
                };
                per_row(&row, buf);
            }
        },
        consume,
        progress,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_come_back_in_order() {
        for (len, block, nbuf) in [
            (0u64, 3, 2),
            (10, 3, 2),
            (100, 7, 5),
            (5, 10, 4),
            (50, 4, 1),
            (33, 2, 3),
        ] {
            let mut bufs = vec![Vec::new(); nbuf];
            let mut seen = Vec::new();
            let mut calls = 0;
            let mut last = 0;
            run_ordered(
                3..3 + len,
                block,
                &mut bufs,
                |r, b: &mut Vec<u64>| b.extend(r),
                |b| {
                    seen.append(b);
                    Ok::<_, ()>(())
                },
                &mut |done, total| {
                    calls += 1;
                    assert!(done > last && done <= total);
                    last = done;
                },
            )
            .unwrap();
            assert_eq!(seen, (3..3 + len).collect::<Vec<_>>());
            assert_eq!(last, len);
            // A chunk is at most half the buffers (at least one) of blocks.
            let per_chunk = block as u64 * nbuf.div_ceil(2) as u64;
            assert!(calls as u64 >= len.div_ceil(per_chunk));
        }
    }
}
