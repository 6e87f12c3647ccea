//! Shards: the slices a campaign's runs are split into, one per machine or job.

/// A slice of a campaign's runs: run r belongs to shard r mod count (the same on every
/// machine, and each shard a mix of every axis value).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, from 1.
    pub index: usize,
    /// The number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Parses `K/N` (1 ≤ K ≤ N).
    pub fn parse(s: &str) -> anyhow::Result<Shard> {
        let bad = || anyhow::anyhow!("shard = '{s}': allowed K/N with 1 ≤ K ≤ N (e.g. 3/16)");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether run `run` is this shard's.
    pub fn holds(&self, run: usize) -> bool {
        run % self.count == self.index - 1
    }
}
