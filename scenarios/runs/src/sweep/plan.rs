//! A sweep's trials, numbered: cells in sorted order, `trials` per cell, ids and seeds.
//!
//! - The i-th trial of the sweep (i from 0) is trial `i % trials` of cell `i / trials`.
//! - Its `trial_id` is `cell.index * TRIAL_ID_STRIDE + trial`: unique in the sweep and readable
//!   (`12000003` is trial 3 of cell 12). The same sweep file gives the same ids on every run.
//! - Its seed is `seed::trial_seed(sweep seed, cell key text, trial)`: from the cell's key
//!   (protocol, hand, object, scenario, target) and the trial's index, never from the order of
//!   running nor the cell's position, so adding a hand to a sweep leaves the other trials'
//!   seeds alone. The override variant is left out on purpose: the variants of a cell see the
//!   same scenes (common random numbers), so a friction sweep compares like with like.
//! - Shard K of N takes the trials with `i % N == K`: every cell spread evenly over the shards.

use std::fmt;
use std::str::FromStr;

use super::file::{Cell, Sweep};
use super::runner::SkippedCell;
use super::seed::trial_seed;
use scenarios::recording::Recording;
use scenarios::trial::TrialSpec;

/// `trial_id = cell index * TRIAL_ID_STRIDE + trial index`
pub const TRIAL_ID_STRIDE: u64 = 1_000_000;

/// A deterministic 1/N of a sweep's trials: those with `i % n == k`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: u32,
    pub n: u32,
}

impl Shard {
    /// the whole sweep: shard 0 of 1
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    pub fn contains(self, index: u64) -> bool {
        index % self.n as u64 == self.k as u64
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl FromStr for Shard {
    type Err = String;
    /// `K/N` with `0 <= K < N`
    fn from_str(s: &str) -> Result<Shard, String> {
        let (k, n) = s.split_once('/').ok_or_else(|| format!("shard '{s}' is not K/N (for example 0/4)"))?;
        let k: u32 = k.trim().parse().map_err(|_| format!("shard '{s}': K must be a whole number"))?;
        let n: u32 = n.trim().parse().map_err(|_| format!("shard '{s}': N must be a whole number"))?;
        if n == 0 {
            return Err(format!("shard '{s}': N must be at least 1"));
        }
        if k >= n {
            return Err(format!("shard '{s}': K must be less than N (shards are numbered 0 to {})", n - 1));
        }
        Ok(Shard { k, n })
    }
}

/// The trials of a checked sweep.
#[derive(Clone, Debug)]
pub struct Plan {
    pub seed: u64,
    pub trials: u32,
    pub cells: Vec<Cell>,
    /// per cell: why it is skipped, if it is
    pub skipped: Vec<Option<String>>,
    /// what every trial records for datasets (`[record]`)
    pub record: Recording,
}

impl Plan {
    /// The plan of `sweep`, with the cells a runner cannot do marked skipped.
    pub fn new(sweep: &Sweep, skipped: &[SkippedCell]) -> Plan {
        let cells = sweep.cells();
        let skipped =
            cells.iter().map(|c| skipped.iter().find(|s| s.cell == c.key && s.variant.is_none_or(|v| v == c.variant)).map(|s| s.reason.clone())).collect();
        Plan { seed: sweep.seed, trials: sweep.trials, cells, skipped, record: sweep.record }
    }

    /// trials in the sweep
    pub fn total(&self) -> u64 {
        self.cells.len() as u64 * self.trials as u64
    }

    /// trials in one shard
    pub fn shard_total(&self, shard: Shard) -> u64 {
        let (t, n, k) = (self.total(), shard.n as u64, shard.k as u64);
        t / n + u64::from(t % n > k)
    }

    pub fn trial_id(&self, index: u64) -> u64 {
        let (cell, trial) = (index / self.trials as u64, index % self.trials as u64);
        cell * TRIAL_ID_STRIDE + trial
    }

    /// the sweep index of a trial id, if the id belongs to this sweep
    pub fn index_of(&self, trial_id: u64) -> Option<u64> {
        let (cell, trial) = (trial_id / TRIAL_ID_STRIDE, trial_id % TRIAL_ID_STRIDE);
        (cell < self.cells.len() as u64 && trial < self.trials as u64).then(|| cell * self.trials as u64 + trial)
    }

    /// the cell a trial id belongs to
    pub fn cell_of(&self, trial_id: u64) -> Option<&Cell> {
        self.cells.get((trial_id / TRIAL_ID_STRIDE) as usize)
    }

    /// The i-th trial of the sweep.
    pub fn spec(&self, index: u64) -> TrialSpec {
        let cell = &self.cells[(index / self.trials as u64) as usize];
        let trial = (index % self.trials as u64) as u32;
        TrialSpec {
            trial_id: self.trial_id(index),
            cell: cell.key.clone(),
            trial,
            seed: trial_seed(self.seed, &cell.key_text(), trial),
            scene_seed: scenarios::trial::scene_seed(self.seed, &cell.key.object, cell.key.scenario, trial),
            params: cell.params.clone(),
            record: self.record,
        }
    }

    /// why the trial's cell is skipped, if it is
    pub fn skip_reason(&self, index: u64) -> Option<&str> {
        self.skipped[(index / self.trials as u64) as usize].as_deref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_refuse_k_at_or_above_n() {
        assert_eq!("1/4".parse::<Shard>(), Ok(Shard { k: 1, n: 4 }));
        assert!("4/4".parse::<Shard>().unwrap_err().contains("K must be less than N"));
        assert!("1/0".parse::<Shard>().unwrap_err().contains("N must be at least 1"));
        assert!("x".parse::<Shard>().unwrap_err().contains("K/N"));
    }

    #[test]
    fn shards_partition_the_sweep() {
        let text = "name='t'\nseed=1\ntrials=7\nhands=['robotiq_2f85']\nobjects=['cube_m_s']\nscenarios=['pile']\n[[protocol]]\nkind='opo'\ntargets=[2,3,4]\n";
        let plan = Plan::new(&Sweep::from_toml("t", text).unwrap(), &[]);
        assert_eq!(plan.total(), 4 * 7);
        for n in 1..6 {
            let sizes: Vec<u64> = (0..n).map(|k| plan.shard_total(Shard { k, n })).collect();
            assert_eq!(sizes.iter().sum::<u64>(), plan.total());
            for k in 0..n {
                assert_eq!((0..plan.total()).filter(|&i| Shard { k, n }.contains(i)).count() as u64, sizes[k as usize]);
            }
        }
        for i in 0..plan.total() {
            let spec = plan.spec(i);
            assert_eq!(plan.index_of(spec.trial_id), Some(i));
        }
        assert_eq!(plan.spec(8).trial_id, 1_000_001);
        assert_eq!(plan.index_of(4_000_000), None);
        assert_eq!(plan.index_of(7), None);
    }
}
