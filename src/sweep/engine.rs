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

/// Runs `range` through `fill` in blocks of `block_len` indices, a chunk of
/// `bufs.len()` blocks at a time in parallel; then calls `consume` on each
/// filled buffer in index order (it should write and clear it) and
/// `progress(done, total)` after each chunk. Memory is `bufs`, whatever
/// the range.
pub fn run_ordered<T, E>(
    range: Range<u64>,
    block_len: usize,
    bufs: &mut [T],
    fill: impl Fn(Range<u64>, &mut T) + Sync,
    mut consume: impl FnMut(&mut T) -> Result<(), E>,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<(), E>
where
    T: Send,
{
    let total = range.end.saturating_sub(range.start);
    let block = block_len.max(1) as u64;
    let mut start = range.start;
    while start < range.end {
        let n = bufs.len().max(1);
        bufs.par_iter_mut().enumerate().for_each(|(b, buf)| {
            let lo = start.saturating_add(b as u64 * block).min(range.end);
            let hi = lo.saturating_add(block).min(range.end);
            if lo < hi {
                fill(lo..hi, buf);
            }
        });
        let chunk_end = start.saturating_add(n as u64 * block).min(range.end);
        let used = (chunk_end - start).div_ceil(block) as usize;
        for buf in &mut bufs[..used] {
            consume(buf)?;
        }
        start = chunk_end;
        progress(start - range.start, total);
    }
    Ok(())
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
pub fn sweep<M, T, E>(
    grid: &Grid,
    models: &[M],
    range: Range<u64>,
    bufs: &mut [T],
    per_row: impl Fn(&SweepRow, &mut T) + Sync,
    consume: impl FnMut(&mut T) -> Result<(), E>,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<(), E>
where
    M: CycleModel,
    T: Send,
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
        for (len, block, nbuf) in [(0u64, 3, 2), (10, 3, 2), (100, 7, 5), (5, 10, 4)] {
            let mut bufs = vec![Vec::new(); nbuf];
            let mut seen = Vec::new();
            let mut calls = 0;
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
                    assert!(done <= total);
                },
            )
            .unwrap();
            assert_eq!(seen, (3..3 + len).collect::<Vec<_>>());
            assert_eq!(calls as u64, len.div_ceil(block as u64 * nbuf as u64));
        }
    }
}
