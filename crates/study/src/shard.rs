//! Slices of a batch: shard K of N, and the check that a set of parts is one whole split.

use serde::{Deserialize, Serialize};

/// A slice of a batch: shard `index` (1-based) of `count`. Items are dealt round-robin, so
/// shards are within one item of each other in size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which (1-based).
    pub index: usize,
    /// Of how many.
    pub count: usize,
}

impl Shard {
    /// The whole batch.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Whether item `k` (0-based) belongs to this shard.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }

    /// The shard's name in folder names: `shard-K-of-N`.
    pub fn name(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// Parses `K/N` (as `--shard` takes it), 1 <= K <= N.
    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {s:?}: expected K/N with 1 <= K <= N, e.g. 3/10");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// Checks that `parts` (a name for the messages, the shard it holds) are shards 1..N of one
/// N, each once; returns N. The error names the part of another split, the shard given
/// twice or the shards missing.
pub fn check_complete(parts: &[(String, Shard)]) -> Result<usize, String> {
    let Some((first_name, first)) = parts.first() else {
        return Err("no parts to merge".into());
    };
    let n = first.count;
    if let Some((name, s)) = parts.iter().find(|(_, s)| s.count != n) {
        return Err(format!(
            "{name}: shard {}/{} of another split than {first_name} ({}/{n})",
            s.index, s.count, first.index
        ));
    }
    let mut seen: Vec<Option<&str>> = vec![None; n];
    for (name, s) in parts {
        if let Some(prev) = seen[s.index - 1].replace(name) {
            return Err(format!(
                "shard {}/{n} is given twice: {prev} and {name}",
                s.index
            ));
        }
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| seen[k - 1].is_none())
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(format!("missing shard(s) {} of {n}", missing.join(", ")));
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(list: &[(usize, usize)]) -> Vec<(String, Shard)> {
        list.iter()
            .map(|&(index, count)| (format!("p{index}of{count}"), Shard { index, count }))
            .collect()
    }

    #[test]
    fn shards_deal_every_item_to_exactly_one() {
        for count in 1..6 {
            for k in 0..20 {
                let owners = (1..=count)
                    .filter(|&index| Shard { index, count }.owns(k))
                    .count();
                assert_eq!(owners, 1, "item {k} of {count} shards");
            }
        }
    }

    #[test]
    fn shard_specs_parse_and_name() {
        let s: Shard = "3/10".parse().unwrap();
        assert_eq!(
            s,
            Shard {
                index: 3,
                count: 10
            }
        );
        assert_eq!(s.name(), "shard-3-of-10");
        for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains(bad) && e.contains("K/N"), "{e}");
        }
    }

    #[test]
    fn a_whole_split_is_accepted_and_a_broken_one_named() {
        assert_eq!(check_complete(&parts(&[(2, 3), (1, 3), (3, 3)])), Ok(3));
        let e = check_complete(&parts(&[(1, 3), (3, 3)])).unwrap_err();
        assert_eq!(e, "missing shard(s) 2 of 3");
        let e = check_complete(&parts(&[(1, 2), (1, 2), (2, 2)])).unwrap_err();
        assert_eq!(e, "shard 1/2 is given twice: p1of2 and p1of2");
        let e = check_complete(&parts(&[(1, 2), (2, 3)])).unwrap_err();
        assert!(e.starts_with("p2of3: shard 2/3 of another split"), "{e}");
        assert!(check_complete(&[]).is_err());
    }
}
