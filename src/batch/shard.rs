//! `--shard I/N`: which images of a batch this process renders. Round-robin (image k goes to
//! shard k mod N), so the frames of one animation spread over every shard, and the split
//! depends only on the jobs file: every process computes the same one without talking.

use std::fmt;
use std::str::FromStr;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based, below `count`.
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// The whole batch.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Image `k` (0-based, in jobs-file order) belongs to this shard.
    pub fn contains(&self, k: usize) -> bool {
        k % self.count as usize == self.index as usize
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let usage = "write I/N with 0 ≤ I < N, e.g. 0/4 (a Slurm array index or a Kubernetes \
                     completion index is already 0-based)";
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| format!("{text:?}: {usage}"))?;
        let (Ok(index), Ok(count)) = (i.trim().parse::<u32>(), n.trim().parse::<u32>()) else {
            return Err(format!("{text:?}: {usage}"));
        };
        if count == 0 {
            return Err(format!(
                "{text:?}: there must be at least one shard: {usage}"
            ));
        }
        if index >= count {
            return Err(format!(
                "{text:?}: the index must be below the count: use 0/{count} to {}/{count}",
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_image_exactly_once() {
        for count in 1..=9u32 {
            for images in [0, 1, 7, 8, 50] {
                let mut seen = vec![0; images];
                for index in 0..count {
                    let shard = Shard { index, count };
                    (0..images)
                        .filter(|&k| shard.contains(k))
                        .for_each(|k| seen[k] += 1);
                }
                assert!(seen.iter().all(|&n| n == 1), "N = {count}, {images} images");
            }
        }
    }

    #[test]
    fn parses_and_refuses() {
        assert_eq!("3/8".parse(), Ok(Shard { index: 3, count: 8 }));
        assert_eq!("0/1".parse(), Ok(Shard::ALL));
        for bad in ["8/8", "1/0", "3", "-1/4", "a/4", "1/4/2", ""] {
            let err = bad.parse::<Shard>().expect_err(bad);
            assert!(err.contains("0/") || err.contains("I/N"), "{bad}: {err}");
        }
    }
}
