//! One part of a job split by index: the shards of a workspace analysis and of a
//! validation run are the same thing, so both use this one type.

use core::fmt;

/// The most shards a job is split into.
pub const MAX_SHARDS: u64 = 4096;

/// Which part of a job's indices to compute: those ≡ `index` (mod `count`).
///
/// # Example
/// ```
/// use nswrist_geometry::Shard;
/// // Shard 1 of 3 owns indices 1, 4, 7, …: three of the ten indices 0..10.
/// let shard = Shard::parse("1/3").unwrap();
/// assert!(shard.owns(4) && !shard.owns(5));
/// assert_eq!(shard.share(10), 3);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Shard {
    /// This shard, 0 ≤ index < count.
    pub index: u64,
    /// Number of shards, ≥ 1.
    pub count: u64,
}

/// Why a text is not a shard `I/N` (each layer words it in its own error).
///
/// ```
/// use nswrist_geometry::{Shard, ShardFault};
/// assert_eq!(Shard::parse("5/2"), Err(ShardFault::OutOfRange));
/// assert_eq!(ShardFault::TooMany.to_string(), "at most 4096 shards");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShardFault {
    /// No `/` between I and N.
    NoSlash,
    /// I is not a whole number.
    Index,
    /// N is not a whole number.
    Count,
    /// N = 0 or I ≥ N.
    OutOfRange,
    /// N above [`MAX_SHARDS`].
    TooMany,
}

impl fmt::Display for ShardFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoSlash => f.write_str("no `/`"),
            Self::Index => f.write_str("I is not a number"),
            Self::Count => f.write_str("N is not a number"),
            Self::OutOfRange => f.write_str("out of range"),
            Self::TooMany => write!(f, "at most {MAX_SHARDS} shards"),
        }
    }
}

impl Shard {
    /// The whole job.
    pub const WHOLE: Self = Self { index: 0, count: 1 };

    /// Parse `I/N` (spaces around either number allowed), 0 ≤ I < N ≤ [`MAX_SHARDS`].
    ///
    /// # Errors
    /// The [`ShardFault`], checked in the order of its variants.
    ///
    /// ```
    /// use nswrist_geometry::{Shard, ShardFault};
    /// assert_eq!(Shard::parse(" 2 / 4 "), Ok(Shard { index: 2, count: 4 }));
    /// assert_eq!(Shard::parse("2-4"), Err(ShardFault::NoSlash));
    /// assert_eq!(Shard::parse("0/5000"), Err(ShardFault::TooMany));
    /// ```
    pub fn parse(text: &str) -> Result<Self, ShardFault> {
        let (i, n) = text.split_once('/').ok_or(ShardFault::NoSlash)?;
        let index: u64 = i.trim().parse().map_err(|_| ShardFault::Index)?;
        let count: u64 = n.trim().parse().map_err(|_| ShardFault::Count)?;
        if count == 0 || index >= count {
            return Err(ShardFault::OutOfRange);
        }
        if count > MAX_SHARDS {
            return Err(ShardFault::TooMany);
        }
        Ok(Self { index, count })
    }

    /// Whether index `i` is this shard's.
    ///
    /// ```
    /// use nswrist_geometry::Shard;
    /// let last = Shard { index: 2, count: 3 };
    /// assert!(last.owns(2) && last.owns(5) && !last.owns(6));
    /// assert!(Shard::WHOLE.owns(12345));
    /// ```
    pub const fn owns(self, i: u64) -> bool {
        i % self.count == self.index
    }

    /// How many of the indices 0..n this shard owns.
    ///
    /// ```
    /// use nswrist_geometry::Shard;
    /// // 2000 trials over 3 shards: 667, 667 and 666.
    /// let shares: Vec<u64> = (0..3).map(|i| Shard { index: i, count: 3 }.share(2000)).collect();
    /// assert_eq!(shares, [667, 667, 666]);
    /// ```
    pub const fn share(self, n: u64) -> u64 {
        if self.count == 0 || n <= self.index {
            0
        } else {
            (n - 1 - self.index) / self.count + 1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_refuses_each_fault_in_order() {
        assert_eq!(Shard::parse("3"), Err(ShardFault::NoSlash));
        assert_eq!(Shard::parse("x/3"), Err(ShardFault::Index));
        assert_eq!(Shard::parse("1/y"), Err(ShardFault::Count));
        assert_eq!(Shard::parse("0/0"), Err(ShardFault::OutOfRange));
        assert_eq!(Shard::parse("0/4097"), Err(ShardFault::TooMany));
        assert_eq!(Shard::parse(" 1/ 3"), Ok(Shard { index: 1, count: 3 }));
        assert_eq!(Shard::parse("4095/4096").map(|s| s.count), Ok(MAX_SHARDS));
    }

    #[test]
    fn the_shares_of_every_shard_cover_the_indices_once() {
        for count in 1..7 {
            for n in 0..20 {
                let shards = (0..count).map(|index| Shard { index, count });
                let owned: u64 = shards.clone().map(|s| s.share(n)).sum();
                assert_eq!(owned, n);
                for s in shards {
                    assert_eq!(s.share(n), (0..n).filter(|&i| s.owns(i)).count() as u64);
                }
            }
        }
    }
}
