//! Shards of a plan (`monoslam sweep --shard I/N`) and the fixed hashes that make run ids and
//! shard assignments the same on every machine.

use super::*;

/// One of `count` disjoint slices of an experiment's runs (`monoslam sweep --shard INDEX/COUNT`):
/// a run belongs to shard `fnv1a(id) mod count` (FNV-1a 64 of its id's 16 hex digits), so the
/// assignment depends on the run alone — not on the plan's order or the machine — and the
/// shards `0/N` … `N−1/N` together hold every run exactly once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0-based: `0..count` (as Slurm's `--array=0-N−1` sets `$SLURM_ARRAY_TASK_ID`).
    pub index: u64,
    /// How many shards there are (≥ 1).
    pub count: u64,
}

/// The most shards an experiment is cut into (an experiment has at most [`MAX_RUNS`] runs).
pub const MAX_SHARDS: u64 = MAX_RUNS as u64;

impl Shard {
    /// Parses `I/N` (0 ≤ I < N ≤ [`MAX_SHARDS`]), or says what is wrong.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let form = "expected INDEX/COUNT with 0 ≤ INDEX < COUNT, e.g. 0/4 … 3/4 (0-based, as `$SLURM_ARRAY_TASK_ID` of `--array=0-3`)";
        let (i, n) = text.split_once('/').ok_or_else(|| form.to_string())?;
        let number = |s: &str| s.parse::<u64>().ok().filter(|_| !s.starts_with('+'));
        let (Some(index), Some(count)) = (number(i), number(n)) else {
            return Err(form.to_string());
        };
        if count == 0 {
            return Err("the count of shards must be at least 1".to_string());
        }
        if count > MAX_SHARDS {
            return Err(format!("at most {MAX_SHARDS} shards (an experiment has at most {MAX_RUNS} runs)"));
        }
        if index >= count {
            return Err(format!(
                "shard indices are 0-based: 0 to {} for {count} shards (`--array=0-{}` in Slurm)",
                count - 1,
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }

    /// The shard, of `count`, that a run id belongs to.
    pub fn of(id: &str, count: u64) -> u64 {
        fnv1a(id.as_bytes()) % count.max(1)
    }

    /// Whether `run` is in this shard.
    pub fn holds(&self, run: &RunSpec) -> bool {
        Self::of(&run.id, self.count) == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// A hash of a plan (its run ids in order, 16 hex digits): two sweeps with the same plan hash run
/// the same runs, whatever files their experiments read.
pub fn plan_hash(plan: &[RunSpec]) -> String {
    let ids: Vec<&str> = plan.iter().map(|r| r.id.as_str()).collect();
    format!("{:016x}", fnv1a(ids.join(",").as_bytes()))
}

/// 64-bit FNV-1a (offset basis 0xcbf29ce484222325, prime 0x100000001b3): fixed, unlike Rust's
/// `DefaultHasher`, so run ids and shard assignments stay the same across builds and machines.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3))
}
