//! The values of an instance's variables, in typed arrays laid out once from the table.
//! Access by group (for the model) and by value reference (for the master) is O(1) and
//! allocation-free.

use std::ffi::CString;

use crate::variables::{Causality, Group, GroupId, Start, StoreKind, VarType};

/// Where a scalar lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slot {
    /// Typed array.
    pub kind: StoreKind,
    /// Index in that array.
    pub index: usize,
    /// The group it belongs to.
    pub group: GroupId,
    /// Its element index in the group.
    pub element: usize,
    /// Whether co-simulation computes it only when read (a state derivative).
    pub lazy: bool,
    /// Whether co-simulation computes it only when read ([`Group::on_demand`]).
    pub on_demand: bool,
    /// A Real input without bounds: settable in every state, every finite value accepted
    /// (the values a master sets at every step take the setters' short path).
    pub plain_input: bool,
}

/// Value-reference map and group offsets of a table.
#[derive(Debug, Clone)]
pub struct Layout {
    groups: &'static [Group],
    offsets: Vec<usize>,
    slots: Vec<Slot>,
    counts: [usize; 4],
    runs: Vec<RunInfo>,
    /// 1, 2, … n: consecutive value references compare equal to a slice of it.
    consecutive: Vec<u32>,
}

/// Per scalar (by value reference − 1): where its run of consecutively stored scalars starts
/// and how many scalars before it are lazy, on demand or not plain inputs, so that a range
/// of value references is classified in O(1) ([`Layout::span`]).
#[derive(Debug, Clone, Copy)]
struct RunInfo {
    /// The first value reference of the run this scalar belongs to: value references
    /// `run_start ..= vr` have one kind and consecutive indices in its typed array.
    run_start: u32,
    lazy_before: u32,
    on_demand_before: u32,
    not_plain_before: u32,
}

/// Value references `first ..= first + len − 1` (consecutive, as masters ask for a vector
/// variable) stored consecutively in one typed array: a get or set copies them without a
/// lookup per scalar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Span {
    /// Their typed array.
    pub kind: StoreKind,
    /// The index of the first in that array.
    pub index: usize,
    /// Whether one of them is lazy ([`Slot::lazy`]).
    pub lazy: bool,
    /// Whether one of them is computed on demand ([`Slot::on_demand`]).
    pub on_demand: bool,
    /// Whether all of them are plain inputs ([`Slot::plain_input`]).
    pub plain_input: bool,
}

fn kind_index(k: StoreKind) -> usize {
    match k {
        StoreKind::Real => 0,
        StoreKind::Integer => 1,
        StoreKind::Boolean => 2,
        StoreKind::String => 3,
    }
}

impl Layout {
    /// Lays a table out: value reference r (1-based) is the r-th scalar.
    pub fn new(groups: &'static [Group]) -> Layout {
        let mut counts = [0usize; 4];
        let mut offsets = Vec::with_capacity(groups.len());
        let mut slots = Vec::new();
        for (gi, g) in groups.iter().enumerate() {
            let kind = g.ty.store();
            let ki = kind_index(kind);
            offsets.push(counts[ki]);
            for e in 0..g.len {
                slots.push(Slot {
                    kind,
                    index: counts[ki] + e,
                    group: GroupId(gi),
                    element: e,
                    lazy: g.derivative_of.is_some(),
                    on_demand: g.on_demand,
                    plain_input: g.causality == Causality::Input
                        && g.ty == VarType::Real
                        && g.min.is_none()
                        && g.max.is_none(),
                });
            }
            counts[ki] += g.len;
        }
        let mut runs: Vec<RunInfo> = Vec::with_capacity(slots.len());
        let (mut lazy, mut on_demand, mut not_plain) = (0, 0, 0);
        for (i, s) in slots.iter().enumerate() {
            let vr = i as u32 + 1;
            let run_start = match i.checked_sub(1).map(|p| (&slots[p], runs[p].run_start)) {
                Some((p, start)) if p.kind == s.kind && p.index + 1 == s.index => start,
                _ => vr,
            };
            runs.push(RunInfo {
                run_start,
                lazy_before: lazy,
                on_demand_before: on_demand,
                not_plain_before: not_plain,
            });
            lazy += s.lazy as u32;
            on_demand += s.on_demand as u32;
            not_plain += !s.plain_input as u32;
        }
        Layout {
            groups,
            offsets,
            slots,
            counts,
            consecutive: (1..=runs.len() as u32).collect(),
            runs,
        }
    }

    /// The [`Span`] of `vrs` when they are two or more consecutive value references stored
    /// consecutively; None otherwise (the caller goes scalar by scalar).
    #[inline]
    pub fn span(&self, vrs: &[u32]) -> Option<Span> {
        let (&first, &last) = (vrs.first()?, vrs.last()?);
        if vrs.len() < 2 || first == 0 {
            return None;
        }
        let (a, b) = (first as usize - 1, last as usize - 1);
        if self.consecutive.get(a..=b)? != vrs {
            return None;
        }
        let (ra, rb) = (&self.runs[a], &self.runs[b]);
        if rb.run_start > first {
            return None;
        }
        let (sa, sb) = (&self.slots[a], &self.slots[b]);
        Some(Span {
            kind: sa.kind,
            index: sa.index,
            lazy: rb.lazy_before + sb.lazy as u32 > ra.lazy_before,
            on_demand: rb.on_demand_before + sb.on_demand as u32 > ra.on_demand_before,
            plain_input: rb.not_plain_before + !sb.plain_input as u32 == ra.not_plain_before,
        })
    }

    /// The table.
    #[inline]
    pub fn groups(&self) -> &'static [Group] {
        self.groups
    }
    /// The slot of a value reference.
    #[inline]
    pub fn slot(&self, vr: u32) -> Option<Slot> {
        (vr as usize)
            .checked_sub(1)
            .and_then(|i| self.slots.get(i))
            .copied()
    }
    /// The index of a group's first element in its typed array (elements follow in order).
    #[inline]
    pub fn group_offset(&self, group: GroupId) -> usize {
        self.offsets[group.0]
    }
    /// First value reference of a group.
    pub fn first_vr(&self, group: GroupId) -> u32 {
        let before: usize = self.groups[..group.0].iter().map(|g| g.len).sum();
        before as u32 + 1
    }
    /// Number of scalars.
    pub fn len(&self) -> usize {
        self.slots.len()
    }
    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }
    /// Name of the scalar behind a value reference, formatted only when displayed (the
    /// checks of fmi2Set/Get run in the step loop and must not allocate).
    pub fn display(&self, vr: u32) -> VarName<'_> {
        VarName { layout: self, vr }
    }

    /// Name of the scalar behind a value reference.
    pub fn name(&self, vr: u32) -> String {
        match self.slot(vr) {
            Some(s) => self.groups[s.group.0].element_name(s.element),
            None => format!("<unknown value reference {vr}>"),
        }
    }
}

/// A variable's name for messages; see [`Layout::display`].
pub struct VarName<'a> {
    layout: &'a Layout,
    vr: u32,
}

impl std::fmt::Display for VarName<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.layout.slot(self.vr) {
            Some(s) => {
                let g = &self.layout.groups[s.group.0];
                if g.len == 1 {
                    f.write_str(g.name)
                } else {
                    write!(f, "{}[{}]", g.name, s.element + 1)
                }
            }
            None => write!(f, "<unknown value reference {}>", self.vr),
        }
    }
}

/// The current values of all variables.
#[derive(Debug, Clone, PartialEq)]
pub struct Store {
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
    strings: Vec<CString>,
    offsets: Vec<usize>,
}

impl Store {
    /// Values at their start values (zero / false / empty where none is declared).
    pub fn new(layout: &Layout) -> Store {
        let c = layout.counts;
        let mut s = Store {
            reals: vec![0.0; c[0]],
            integers: vec![0; c[1]],
            booleans: vec![false; c[2]],
            strings: vec![CString::default(); c[3]],
            offsets: layout.offsets.clone(),
        };
        for (gi, g) in layout.groups.iter().enumerate() {
            let off = layout.offsets[gi];
            for e in 0..g.len {
                match g.start {
                    Start::None => {}
                    Start::Real(v) => s.reals[off + e] = v[e.min(v.len() - 1)],
                    Start::Integer(v) => s.integers[off + e] = v[e.min(v.len() - 1)],
                    Start::Boolean(v) => s.booleans[off + e] = v[e.min(v.len() - 1)],
                    Start::String(v) => {
                        s.strings[off + e] = CString::new(v).expect("no NUL in start strings")
                    }
                }
            }
        }
        s
    }

    /// The Real values of a group.
    #[inline]
    pub fn real(&self, g: GroupId) -> &[f64] {
        &self.reals[self.offsets[g.0]..]
    }
    /// The Real values of a group, writable.
    #[inline]
    pub fn real_mut(&mut self, g: GroupId) -> &mut [f64] {
        let o = self.offsets[g.0];
        &mut self.reals[o..]
    }
    /// The first Real of a group.
    #[inline]
    pub fn real1(&self, g: GroupId) -> f64 {
        self.reals[self.offsets[g.0]]
    }
    /// The Integer values of a group.
    #[inline]
    pub fn integer(&self, g: GroupId) -> i32 {
        self.integers[self.offsets[g.0]]
    }
    /// Sets an Integer value of a group.
    #[inline]
    pub fn integer_mut(&mut self, g: GroupId) -> &mut [i32] {
        let o = self.offsets[g.0];
        &mut self.integers[o..]
    }
    /// The first Boolean of a group.
    #[inline]
    pub fn boolean(&self, g: GroupId) -> bool {
        self.booleans[self.offsets[g.0]]
    }
    /// The Boolean values of a group, writable.
    #[inline]
    pub fn boolean_mut(&mut self, g: GroupId) -> &mut [bool] {
        let o = self.offsets[g.0];
        &mut self.booleans[o..]
    }
    /// The String value of a group.
    pub fn string(&self, g: GroupId) -> &str {
        self.strings[self.offsets[g.0]].to_str().unwrap_or("")
    }

    /// The Reals at indices `i …` of the Real array, as many as `out` holds (a [`Span`]).
    #[inline]
    pub fn reals_into(&self, i: usize, out: &mut [f64]) {
        out.copy_from_slice(&self.reals[i..i + out.len()]);
    }
    /// Stores `values` at indices `i …` of the Real array.
    #[inline]
    pub(crate) fn set_reals_at(&mut self, i: usize, values: &[f64]) {
        self.reals[i..i + values.len()].copy_from_slice(values);
    }
    /// The Integers at indices `i …`, as many as `out` holds.
    #[inline]
    pub fn integers_into(&self, i: usize, out: &mut [i32]) {
        out.copy_from_slice(&self.integers[i..i + out.len()]);
    }
    /// The Booleans at indices `i …` as 0/1, as many as `out` holds.
    #[inline]
    pub fn booleans_into(&self, i: usize, out: &mut [i32]) {
        let n = out.len();
        for (o, b) in out.iter_mut().zip(&self.booleans[i..i + n]) {
            *o = *b as i32;
        }
    }
    /// The Real at index `i` of the Real array (a [`Slot`]'s index).
    #[inline]
    pub fn real_at(&self, i: usize) -> f64 {
        self.reals[i]
    }
    #[inline]
    pub(crate) fn set_real_at(&mut self, i: usize, v: f64) {
        self.reals[i] = v;
    }
    /// The Integer at index `i` of the Integer array.
    #[inline]
    pub fn integer_at(&self, i: usize) -> i32 {
        self.integers[i]
    }
    #[inline]
    pub(crate) fn set_integer_at(&mut self, i: usize, v: i32) {
        self.integers[i] = v;
    }
    /// The Boolean at index `i` of the Boolean array.
    #[inline]
    pub fn boolean_at(&self, i: usize) -> bool {
        self.booleans[i]
    }
    #[inline]
    pub(crate) fn set_boolean_at(&mut self, i: usize, v: bool) {
        self.booleans[i] = v;
    }
    /// The String at index `i` of the String array.
    pub fn string_at(&self, i: usize) -> &CString {
        &self.strings[i]
    }
    pub(crate) fn set_string_at(&mut self, i: usize, v: CString) {
        self.strings[i] = v;
    }

    /// Appends all values to a byte buffer (for serialized FMU states).
    pub fn write(&self, w: &mut crate::snapshot::Writer) {
        w.f64s(&self.reals);
        w.u64(self.integers.len() as u64);
        for v in &self.integers {
            w.i64(*v as i64);
        }
        w.u64(self.booleans.len() as u64);
        for v in &self.booleans {
            w.u8(*v as u8);
        }
        w.u64(self.strings.len() as u64);
        for v in &self.strings {
            w.bytes(v.as_bytes());
        }
    }

    /// Reads values written by [`Store::write`] for the same layout.
    pub fn read(&mut self, r: &mut crate::snapshot::Reader) -> Result<(), String> {
        let reals = r.f64s()?;
        if reals.len() != self.reals.len() {
            return Err(format!(
                "state holds {} Reals, this FMU has {}",
                reals.len(),
                self.reals.len()
            ));
        }
        let ni = r.u64()? as usize;
        if ni != self.integers.len() {
            return Err("state has another number of Integers".into());
        }
        let mut integers = Vec::with_capacity(ni);
        for _ in 0..ni {
            integers.push(r.i64()? as i32);
        }
        let nb = r.u64()? as usize;
        if nb != self.booleans.len() {
            return Err("state has another number of Booleans".into());
        }
        let mut booleans = Vec::with_capacity(nb);
        for _ in 0..nb {
            booleans.push(r.u8()? != 0);
        }
        let ns = r.u64()? as usize;
        if ns != self.strings.len() {
            return Err("state has another number of Strings".into());
        }
        let mut strings = Vec::with_capacity(ns);
        for _ in 0..ns {
            strings.push(
                CString::new(r.bytes()?).map_err(|_| "NUL inside a String value".to_string())?,
            );
        }
        self.reals = reals;
        self.integers = integers;
        self.booleans = booleans;
        self.strings = strings;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Variability;

    // vr 1-3 u (plain Real input), 4-5 b (Boolean output), 6-7 y (Real output, after the
    // Booleans in the table but next to u in the Real array), 8-9 ee (Real, on demand),
    // 10-11 lim (Real input with bounds: not plain).
    static GROUPS: &[Group] = &[
        Group::real_input("u", 3, &[0.0]),
        Group::boolean_output("b", 2),
        Group::real_output("y", 2, Variability::Continuous),
        Group::real_output("ee", 2, Variability::Continuous).on_demand(),
        Group::real_input("lim", 2, &[0.0]).range(-1.0, 1.0),
    ];

    #[test]
    fn a_span_is_consecutive_value_references_stored_consecutively() {
        let l = Layout::new(GROUPS);
        let span = |v: &[u32]| l.span(v);
        let u = span(&[1, 2, 3]).unwrap();
        assert_eq!(
            (u.kind, u.index, u.plain_input, u.on_demand),
            (StoreKind::Real, 0, true, false)
        );
        let b = span(&[4, 5]).unwrap();
        assert_eq!(
            (b.kind, b.index, b.plain_input),
            (StoreKind::Boolean, 0, false)
        );
        // u and y are neighbours in the Real array but not in value references; y and ee are both.
        assert_eq!(span(&[3, 4]), None); // Real then Boolean
        let yee = span(&[6, 7, 8, 9]).unwrap();
        assert_eq!(
            (yee.index, yee.on_demand, yee.plain_input),
            (3, true, false)
        );
        assert!(!span(&[6, 7]).unwrap().on_demand && span(&[7, 8]).unwrap().on_demand);
        assert!(!span(&[2, 3]).unwrap().lazy);
        assert!(!span(&[9, 10, 11]).unwrap().plain_input); // ee, lim: Real, consecutive, not plain
        // Not consecutive, reversed, repeated, too short, out of the table, vr 0: no span.
        for v in [
            &[1, 3][..],
            &[2, 1],
            &[1, 1],
            &[1],
            &[],
            &[11, 12],
            &[0, 1],
            &[1, 2, 4],
        ] {
            assert_eq!(span(v), None, "{v:?}");
        }
    }
}
