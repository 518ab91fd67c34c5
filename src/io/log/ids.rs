//! What a reader keeps per channel (MCAP) or connection (ROS 1 bag), found by the id every
//! message names: writers number them 0, 1, 2, …, so ids below [`DENSE`] are found by one
//! indexing (no hashing per message); larger ones, which a file may still use, by a map.

use std::collections::HashMap;

/// Ids below this are indexed directly (the index costs 4 bytes per id up to the largest).
const DENSE: u32 = 1 << 16;

#[derive(Debug)]
pub(crate) struct ById<T> {
    /// `slot[id]`: the position in `items`, or `NONE`.
    slot: Vec<u32>,
    sparse: HashMap<u32, u32>,
    items: Vec<T>,
}

const NONE: u32 = u32::MAX;

impl<T> Default for ById<T> {
    fn default() -> Self {
        ById {
            slot: Vec::new(),
            sparse: HashMap::new(),
            items: Vec::new(),
        }
    }
}

impl<T> ById<T> {
    /// The item of `id`.
    #[inline]
    pub(crate) fn get(&self, id: u32) -> Option<&T> {
        let at = if id < DENSE {
            *self.slot.get(id as usize)?
        } else {
            *self.sparse.get(&id)?
        };
        self.items.get(at as usize)
    }

    /// The item of `id`, to change.
    #[inline]
    pub(crate) fn get_mut(&mut self, id: u32) -> Option<&mut T> {
        let at = if id < DENSE {
            *self.slot.get(id as usize)?
        } else {
            *self.sparse.get(&id)?
        };
        self.items.get_mut(at as usize)
    }

    /// Every item, in the order of their first insertion.
    pub(crate) fn values(&self) -> impl Iterator<Item = &T> {
        self.items.iter()
    }

    pub(crate) fn contains(&self, id: u32) -> bool {
        self.get(id).is_some()
    }

    /// Sets `id`'s item (replacing the one it had, as a map would).
    pub(crate) fn insert(&mut self, id: u32, item: T) {
        let at = if id < DENSE {
            self.slot.get(id as usize).copied()
        } else {
            self.sparse.get(&id).copied()
        };
        if let Some(old) = at.and_then(|at| self.items.get_mut(at as usize)) {
            *old = item;
            return;
        }
        let at = self.items.len() as u32;
        if id < DENSE {
            let i = id as usize;
            if self.slot.len() <= i {
                self.slot.resize(i + 1, NONE);
            }
            self.slot[i] = at;
        } else {
            self.sparse.insert(id, at);
        }
        self.items.push(item);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_and_sparse_ids_find_their_items() {
        let mut m = ById::default();
        for id in [3, 0, 70_000, u32::MAX - 1, 65_535, 65_536] {
            m.insert(id, id.wrapping_mul(7));
        }
        for id in [3, 0, 70_000, u32::MAX - 1, 65_535, 65_536] {
            assert_eq!(m.get(id), Some(&id.wrapping_mul(7)));
        }
        m.insert(3, 1);
        m.insert(70_000, 2);
        assert_eq!(
            (m.get(3), m.get(70_000), m.get(0)),
            (Some(&1), Some(&2), Some(&0))
        );
        for id in [1, 2, 4, 65_534, 69_999, u32::MAX] {
            assert_eq!(m.get(id), None);
        }
    }
}
