use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::occupancy_grid::OccupancyGrid;
use crate::interrupt::Poll;
use crate::Result;

/// Shortest path lengths (m) through the free cells of an [`OccupancyGrid`] to the nearest of a
/// set of source cells, by Dijkstra's algorithm over the grid's free moves; `INFINITY` where no
/// path exists. Descending it from any cell follows a shortest path to the sources.
#[derive(Debug, Clone)]
pub struct DistanceField {
    distance: Vec<f32>,
}

#[derive(PartialEq)]
struct Queued(f64, usize);

impl Eq for Queued {}

impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        // Smallest distance first (BinaryHeap is a max-heap); ties by cell for determinism.
        other
            .0
            .total_cmp(&self.0)
            .then_with(|| other.1.cmp(&self.1))
    }
}

impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl DistanceField {
    /// The field of `sources` (free cells; blocked ones are left out), one unit of `poll`'s
    /// work per cell settled ([`Error::Interrupted`](crate::Error::Interrupted) when it stops).
    pub fn new(grid: &OccupancyGrid, sources: &[usize], poll: &mut Poll) -> Result<DistanceField> {
        let mut distance = vec![f64::INFINITY; grid.num_cells()];
        let mut heap = BinaryHeap::new();
        for &s in sources.iter().filter(|&&s| grid.is_free(s)) {
            distance[s] = 0.0;
            heap.push(Queued(0.0, s));
        }
        let mut moves = Vec::with_capacity(26);
        while let Some(Queued(d, cell)) = heap.pop() {
            if d > distance[cell] {
                continue;
            }
            poll.work(1)?;
            grid.free_moves(cell, &mut moves);
            for &(next, step) in &moves {
                let through = d + step;
                if through < distance[next] {
                    distance[next] = through;
                    heap.push(Queued(through, next));
                }
            }
        }
        Ok(DistanceField {
            distance: distance.into_iter().map(|d| d as f32).collect(),
        })
    }

    /// The path length from `cell` to the sources, m (`INFINITY`: unreachable).
    pub fn at(&self, cell: usize) -> f64 {
        f64::from(self.distance[cell])
    }

    /// The next cell on a shortest path from `cell` (also from a blocked `cell`: into the free
    /// neighbour closest to the sources), or `None` at a source or where no path exists.
    pub fn next_cell(
        &self,
        grid: &OccupancyGrid,
        cell: usize,
        moves: &mut Vec<(usize, f64)>,
    ) -> Option<usize> {
        if grid.is_free(cell) && self.distance[cell] == 0.0 {
            return None;
        }
        grid.free_moves(cell, moves);
        moves
            .iter()
            .map(|&(n, step)| (self.at(n) + step, n))
            .filter(|(d, _)| d.is_finite())
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
            .map(|(_, n)| n)
    }
}
