//! Per-ball lists of the interactions that touch it (compressed sparse rows). Each ball sums
//! its list in this fixed order, which makes the force gather independent of thread count.

use serde::{Deserialize, Serialize};

/// Entry = interaction index << 1 | side (0: the ball is i, 1: the ball is j).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Adjacency {
    pub start: Vec<u32>,
    pub entries: Vec<u32>,
}

impl Adjacency {
    /// Build from the (i, j) of every interaction, in interaction order.
    pub fn build(n_balls: usize, pairs: impl Iterator<Item = (u32, u32)> + Clone) -> Adjacency {
        let mut start = vec![0u32; n_balls + 1];
        let mut m = 0usize;
        for (i, j) in pairs.clone() {
            start[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
            m += 1;
        }
        for b in 0..n_balls {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut entries = vec![0u32; 2 * m];
        for (k, (i, j)) in pairs.enumerate() {
            let k = k as u32;
            entries[fill[i as usize] as usize] = k << 1;
            fill[i as usize] += 1;
            entries[fill[j as usize] as usize] = (k << 1) | 1;
            fill[j as usize] += 1;
        }
        Adjacency { start, entries }
    }

    #[inline]
    pub fn of(&self, b: usize) -> &[u32] {
        &self.entries[self.start[b] as usize..self.start[b + 1] as usize]
    }
}
