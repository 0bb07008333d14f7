//! `--shard K/N`: one of N self-contained parts of a run over many
//! independent items (map cells, sweep ramps, values of a second
//! parameter, quantities of a sensitivity), joined again by `bifur merge`
//! into the file the whole run writes.

use serde::{Deserialize, Serialize};

/// Shard `index` of `count` (from 1): the items whose position `i` in the
/// run has `i mod count = index − 1`. Interleaved rather than in blocks, so
/// that items whose cost grows along an axis (speed) spread evenly.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, from 1.
    pub index: usize,
    /// How many shards the run is cut into.
    pub count: usize,
    /// How many items the whole run has.
    #[serde(default)]
    pub items: usize,
}

impl Shard {
    /// Parse `K/N` with 1 ≤ K ≤ N; `items` is filled in by the run.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let (index, count) = text
            .split_once('/')
            .ok_or_else(|| format!("'{text}' is not K/N (e.g. 2/8: the second of eight shards)"))?;
        let number = |part: &str, what: &str| -> Result<usize, String> {
            part.trim()
                .parse::<usize>()
                .map_err(|_| format!("'{text}': the {what} '{part}' is not a whole number"))
        };
        let (index, count) = (number(index, "shard")?, number(count, "count")?);
        if count == 0 || index == 0 || index > count {
            return Err(format!(
                "'{text}': the shard K must lie in 1..=N and N must be at least 1"
            ));
        }
        Ok(Shard {
            index,
            count,
            items: 0,
        })
    }

    /// Whether item `i` (from 0) belongs to this shard.
    pub fn owns(&self, i: usize) -> bool {
        i % self.count == self.index - 1
    }

    /// How many of `items` items (from 0) belong to this shard.
    pub fn owned_count(&self, items: usize) -> usize {
        (0..items).filter(|&i| self.owns(i)).count()
    }
}

/// Whether item `i` is computed: by `shard`, or every item without one.
pub fn owned(shard: Option<Shard>, i: usize) -> bool {
    shard.is_none_or(|s| s.owns(i))
}

/// How many of `items` items are computed: by `shard`, or all.
pub fn owned_count(shard: Option<Shard>, items: usize) -> usize {
    shard.map_or(items, |s| s.owned_count(items))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_split_the_items_between_them_once_each() {
        let shards: Vec<Shard> = (1..=3)
            .map(|k| Shard::parse(&format!("{k}/3")).unwrap())
            .collect();
        for i in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.owns(i)).count(), 1, "item {i}");
        }
        assert!(shards[0].owns(0) && shards[1].owns(1) && shards[2].owns(5));
        for bad in ["0/3", "4/3", "1/0", "3", "a/2", "1/-2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
