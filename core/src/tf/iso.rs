//! The iso-surface table: surfaces painted into the pre-integrated lookup table.
//!
//! A ray segment from front scalar s_f to back scalar s_b crosses iso-value v when
//! s_f < v ≤ s_b (scalar increasing along the ray: the **front** colour is seen) or
//! s_b < v ≤ s_f (decreasing: the **back** colour). See Engel & Ertl, EG 2002 STAR, §5.1 and §8.3.

use serde::{Deserialize, Serialize};

/// One iso-surface: a data value and the colour of each side.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IsoSurface {
    /// Data value of the surface.
    pub value: f64,
    /// Colour and opacity (non-premultiplied RGBA in [0, 1]) seen when the ray crosses `value`
    /// with increasing scalar.
    pub front: [f64; 4],
    /// Colour and opacity seen when the ray crosses `value` with decreasing scalar.
    pub back: [f64; 4],
    /// Disabled surfaces stay in the table but are not painted.
    #[serde(default = "enabled_default")]
    pub enabled: bool,
}

fn enabled_default() -> bool {
    true
}

/// The most iso-surfaces a table holds. Painting composites every pair of surfaces a segment
/// crosses, so memory and time grow with the square of the count per table diagonal; 256 keeps
/// that to a few MB (peers draw a handful; VTK's contour lists are of that order too).
pub const MAX_ISO_SURFACES: usize = 256;

/// Why an iso-surface table was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IsoError {
    /// A value is NaN or infinite.
    #[error("iso-surface {index}: value {value} is not finite")]
    NonFiniteValue {
        /// Index of the entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// More than [`MAX_ISO_SURFACES`] entries.
    #[error("{count} iso-surfaces; a table holds at most {MAX_ISO_SURFACES}")]
    TooMany {
        /// How many were given.
        count: usize,
    },
    /// A colour channel is outside [0, 1] or not finite.
    #[error("iso-surface {index}: {side} colour channel {channel} = {found} is outside [0, 1]")]
    BadColor {
        /// Index of the entry.
        index: usize,
        /// "front" or "back".
        side: &'static str,
        /// 0..4 for r, g, b, a.
        channel: usize,
        /// The offending number.
        found: f64,
    },
}

/// Iso-surfaces sorted by value. Two surfaces may share a value (both are painted, in table
/// order); the table keeps the order stable.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IsoTable {
    entries: Vec<IsoSurface>,
}

impl IsoTable {
    /// Validates `entries` and sorts them by value (stable).
    pub fn new(mut entries: Vec<IsoSurface>) -> Result<Self, IsoError> {
        if entries.len() > MAX_ISO_SURFACES {
            return Err(IsoError::TooMany {
                count: entries.len(),
            });
        }
        for (index, e) in entries.iter().enumerate() {
            validate(index, e)?;
        }
        entries.sort_by(|a, b| a.value.total_cmp(&b.value));
        Ok(Self { entries })
    }

    /// All entries, sorted by value.
    pub fn entries(&self) -> &[IsoSurface] {
        &self.entries
    }

    /// The enabled entries, sorted by value.
    pub fn enabled(&self) -> impl Iterator<Item = &IsoSurface> {
        self.entries.iter().filter(|e| e.enabled)
    }

    /// Adds an entry at its sorted place (after any entries of equal value); returns its index.
    pub fn insert(&mut self, entry: IsoSurface) -> Result<usize, IsoError> {
        if self.entries.len() >= MAX_ISO_SURFACES {
            return Err(IsoError::TooMany {
                count: self.entries.len() + 1,
            });
        }
        validate(self.entries.len(), &entry)?;
        let index = self.entries.partition_point(|e| e.value <= entry.value);
        self.entries.insert(index, entry);
        Ok(index)
    }

    /// Removes and returns entry `index`, or `None` when there is no such entry.
    pub fn remove(&mut self, index: usize) -> Option<IsoSurface> {
        (index < self.entries.len()).then(|| self.entries.remove(index))
    }

    /// Replaces entry `index` (re-sorting if its value moved); returns its new index, or `None`
    /// when there is no such entry.
    pub fn replace(&mut self, index: usize, entry: IsoSurface) -> Result<Option<usize>, IsoError> {
        if index >= self.entries.len() {
            return Ok(None);
        }
        validate(index, &entry)?;
        self.entries.remove(index);
        self.insert(entry).map(Some)
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the table has no entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

fn validate(index: usize, e: &IsoSurface) -> Result<(), IsoError> {
    if !e.value.is_finite() {
        return Err(IsoError::NonFiniteValue {
            index,
            value: e.value,
        });
    }
    for (side, rgba) in [("front", &e.front), ("back", &e.back)] {
        for (channel, &found) in rgba.iter().enumerate() {
            if !(0.0..=1.0).contains(&found) {
                return Err(IsoError::BadColor {
                    index,
                    side,
                    channel,
                    found,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn surface(value: f64) -> IsoSurface {
        IsoSurface {
            value,
            front: [1.0; 4],
            back: [0.5; 4],
            enabled: true,
        }
    }

    #[test]
    fn the_table_holds_at_most_the_cap() {
        let full: Vec<IsoSurface> = (0..MAX_ISO_SURFACES).map(|k| surface(k as f64)).collect();
        let mut table = IsoTable::new(full.clone()).unwrap();
        assert_eq!(table.len(), MAX_ISO_SURFACES);
        assert_eq!(
            table.insert(surface(0.5)),
            Err(IsoError::TooMany {
                count: MAX_ISO_SURFACES + 1
            })
        );
        let mut over = full;
        over.push(surface(-1.0));
        assert_eq!(
            IsoTable::new(over),
            Err(IsoError::TooMany {
                count: MAX_ISO_SURFACES + 1
            })
        );
    }
}
