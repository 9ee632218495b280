//! Persistent contact lists.
//!
//! A [`ContactList`] holds every candidate pair found by the neighbour search (pairs
//! whose gap is below the Verlet skin), sorted by the key `(a, b)`: the keys as two
//! columns (the merge reads them), everything else of a pair as one record
//! ([`ContactRec`]), so that the force loop reads one stream per list where it read
//! eight columns (about 10 % of the cost per particle-step at 10⁵ bonded balls; the
//! same numbers, VALIDATION "Scaling").
//! For ball-ball pairs `a < b` are ball indices; for ball-wall pairs `a` is the ball
//! index and `b` the wall index. A pair is *active* while its surfaces overlap; its
//! history (stored shear force and the normal it was stored against) lives as long as
//! it stays active and is cleared when it separates, as PFC deletes an inactive linear
//! contact's force.
//!
//! When the neighbour list is rebuilt the new sorted key list is merged with the old
//! one, so history carries over without a hash map, and iteration (hence force
//! accumulation) order is canonical: it never depends on insertion or hash order.

use crate::laws::geometry::rotate_into_plane;
use crate::laws::linear::LinearParams;
use crate::laws::linear::{LinearOut, linear_force};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Candidate and active contacts of one kind, sorted by `(a, b)`. Files (specimens,
/// checkpoints) keep the column layout ([`ContactColumns`]), so that a file written
/// before the record loads unchanged.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(try_from = "ContactColumns", into = "ContactColumns")]
pub struct ContactList {
    /// First index (ball).
    pub a: Vec<u32>,
    /// Second index (ball with `b > a`, or wall).
    pub b: Vec<u32>,
    /// Everything else of a pair, one record each.
    pub rec: Vec<ContactRec>,
}

/// One pair's state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactRec {
    /// Normal at the last step the contact was active (A to B).
    pub normal: DVec3,
    /// Shear force exerted by A on B, N.
    pub fs: DVec3,
    /// Linear parameters.
    pub params: LinearParams,
    /// Normal force, N (compression positive; 0 when inactive).
    pub fn_: f64,
    /// Overlap at the last force step, m (0 when inactive).
    pub overlap: f64,
    /// Index of the pair's bond in the world's bond list, or [`NO_BOND`].
    pub bond: u32,
    /// Surfaces overlap.
    pub active: bool,
    /// Slipped in the last step.
    pub slipping: bool,
}

/// The file layout of a [`ContactList`]: one column per quantity, in this order (the
/// layout of the files written before [`ContactRec`]).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ContactColumns {
    a: Vec<u32>,
    b: Vec<u32>,
    params: Vec<LinearParams>,
    normal: Vec<DVec3>,
    fn_: Vec<f64>,
    fs: Vec<DVec3>,
    overlap: Vec<f64>,
    active: Vec<bool>,
    slipping: Vec<bool>,
    bond: Vec<u32>,
}

impl From<ContactList> for ContactColumns {
    fn from(l: ContactList) -> Self {
        let r = &l.rec;
        ContactColumns {
            params: column(r, |r| r.params),
            normal: column(r, |r| r.normal),
            fn_: column(r, |r| r.fn_),
            fs: column(r, |r| r.fs),
            overlap: column(r, |r| r.overlap),
            active: column(r, |r| r.active),
            slipping: column(r, |r| r.slipping),
            bond: column(r, |r| r.bond),
            a: l.a,
            b: l.b,
        }
    }
}

impl TryFrom<ContactColumns> for ContactList {
    type Error = String;
    /// Columns of unequal length (a damaged or hand-edited file) are refused.
    fn try_from(c: ContactColumns) -> Result<Self, String> {
        let n = c.a.len();
        let lens = [
            ("b", c.b.len()),
            ("params", c.params.len()),
            ("normal", c.normal.len()),
            ("fn_", c.fn_.len()),
            ("fs", c.fs.len()),
            ("overlap", c.overlap.len()),
            ("active", c.active.len()),
            ("slipping", c.slipping.len()),
            ("bond", c.bond.len()),
        ];
        equal_columns("contact", n, &lens)?;
        let rec = (0..n)
            .map(|k| ContactRec {
                normal: c.normal[k],
                fs: c.fs[k],
                params: c.params[k],
                fn_: c.fn_[k],
                overlap: c.overlap[k],
                bond: c.bond[k],
                active: c.active[k],
                slipping: c.slipping[k],
            })
            .collect();
        Ok(ContactList {
            a: c.a,
            b: c.b,
            rec,
        })
    }
}

/// One field of every record, as a file column.
pub(crate) fn column<R, T>(rec: &[R], field: impl Fn(&R) -> T) -> Vec<T> {
    rec.iter().map(field).collect()
}

/// A file's columns, `(name, length)`, all of length `n` (the key column's), or the
/// first that is not, named with its `kind` (contact, bond).
pub(crate) fn equal_columns(kind: &str, n: usize, lens: &[(&str, usize)]) -> Result<(), String> {
    match lens.iter().find(|(_, len)| *len != n) {
        Some((name, len)) => Err(format!(
            "{kind} column `{name}` has {len} entries where `a` has {n}"
        )),
        None => Ok(()),
    }
}

/// Marker of a pair without a bond.
pub const NO_BOND: u32 = u32::MAX;

impl ContactList {
    /// Number of candidate pairs.
    pub fn len(&self) -> usize {
        self.a.len()
    }
    /// No pairs?
    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }
    /// Number of active contacts.
    pub fn active_count(&self) -> usize {
        self.rec.iter().filter(|r| r.active).count()
    }

    /// Mark pair `k` separated: its linear force and shear history are cleared.
    #[inline]
    pub fn deactivate(&mut self, k: usize) {
        let r = &mut self.rec[k];
        r.active = false;
        r.slipping = false;
        r.fn_ = 0.0;
        r.fs = DVec3::ZERO;
        r.overlap = 0.0;
    }

    /// Advance pair `k`'s linear contact: `overlap` is the geometric overlap (stored),
    /// `lin_overlap > 0` the one the law sees (overlap less the reference), `n` the
    /// current normal, `dus` the shear increment, `twist` the mean spin about `n` times
    /// the step. Returns the force on B and the step's slip dissipation.
    #[inline]
    pub fn update_linear(
        &mut self,
        k: usize,
        overlap: f64,
        lin_overlap: f64,
        n: DVec3,
        dus: DVec3,
        twist: f64,
    ) -> (DVec3, f64) {
        let r = &self.rec[k];
        let fs_rot = if r.active && r.params.ks != 0.0 {
            rotate_into_plane(r.fs, r.normal, n, twist)
        } else {
            DVec3::ZERO
        };
        self.update_linear_rotated(k, overlap, lin_overlap, n, dus, fs_rot)
    }

    /// [`ContactList::update_linear`] with the stored shear force already turned into
    /// the current plane by the caller (`fs_rot`: zero if the pair was inactive; unused
    /// when `k_s = 0`), so that a bonded pair can share one rotation between the
    /// linear contact and its bond.
    #[inline]
    pub fn update_linear_rotated(
        &mut self,
        k: usize,
        overlap: f64,
        lin_overlap: f64,
        n: DVec3,
        dus: DVec3,
        fs_rot: DVec3,
    ) -> (DVec3, f64) {
        let out = linear_force(&self.rec[k].params, lin_overlap, dus, fs_rot);
        (self.store(k, overlap, n, &out), out.slip_dissipation)
    }

    /// Store the law's output `out` as pair `k`'s state (active, at normal `n` and
    /// geometric `overlap`); returns the force on B.
    #[inline]
    pub fn store(&mut self, k: usize, overlap: f64, n: DVec3, out: &LinearOut) -> DVec3 {
        let r = &mut self.rec[k];
        r.active = true;
        r.normal = n;
        r.fn_ = out.fn_;
        r.fs = out.fs;
        r.overlap = overlap;
        r.slipping = out.slipping;
        n * out.fn_ + out.fs
    }

    fn clear(&mut self) {
        self.a.clear();
        self.b.clear();
        self.rec.clear();
    }

    fn push_from(&mut self, other: &ContactList, k: usize, params: LinearParams) {
        self.a.push(other.a[k]);
        self.b.push(other.b[k]);
        self.rec.push(ContactRec {
            params,
            ..other.rec[k]
        });
    }

    fn push_new(&mut self, a: u32, b: u32, params: LinearParams) {
        self.a.push(a);
        self.b.push(b);
        self.rec.push(ContactRec {
            params,
            bond: NO_BOND,
            ..ContactRec::default()
        });
    }

    /// Replace the pair set by `keys` (sorted, unique), keeping the history of pairs
    /// present in both and refreshing every pair's parameters with `params(a, b)`.
    /// An old *active* pair missing from `keys` cannot happen when the skin rule holds;
    /// should it, its history is dropped like that of a separated contact.
    /// `spare` is a reusable buffer (no allocation once warmed up).
    pub fn merge(
        &mut self,
        keys: &[(u32, u32)],
        spare: &mut ContactList,
        mut params: impl FnMut(u32, u32) -> LinearParams,
    ) {
        spare.clear();
        let mut k = 0usize;
        for &(a, b) in keys {
            while k < self.len() && (self.a[k], self.b[k]) < (a, b) {
                k += 1;
            }
            let p = params(a, b);
            if k < self.len() && (self.a[k], self.b[k]) == (a, b) {
                spare.push_from(self, k, p);
                k += 1;
            } else {
                spare.push_new(a, b, p);
            }
        }
        std::mem::swap(self, spare);
    }

    /// Point every pair at its bond in `(bond_a, bond_b)` (sorted), or at [`NO_BOND`].
    pub fn link_bonds(&mut self, bond_a: &[u32], bond_b: &[u32]) {
        let mut m = 0usize;
        for k in 0..self.len() {
            let key = (self.a[k], self.b[k]);
            while m < bond_a.len() && (bond_a[m], bond_b[m]) < key {
                m += 1;
            }
            self.rec[k].bond = if m < bond_a.len() && (bond_a[m], bond_b[m]) == key {
                m as u32
            } else {
                NO_BOND
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_keeps_history_in_key_order() {
        let p = LinearParams {
            kn: 1.0,
            ks: 1.0,
            mu: 0.1,
        };
        let mut list = ContactList::default();
        let mut spare = ContactList::default();
        list.merge(&[(0, 1), (0, 3), (2, 3)], &mut spare, |_, _| p);
        list.rec[1].fs = DVec3::X;
        list.rec[1].active = true;
        list.merge(&[(0, 2), (0, 3), (1, 2)], &mut spare, |_, _| p);
        assert_eq!(list.a, vec![0, 0, 1]);
        assert_eq!(list.b, vec![2, 3, 2]);
        assert_eq!(list.rec[1].fs, DVec3::X);
        assert!(list.rec[1].active && !list.rec[0].active && !list.rec[2].active);
    }
}
