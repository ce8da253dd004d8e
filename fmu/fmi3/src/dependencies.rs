//! The dependencies of the FMI 3.0 view, from the table's `Dep` lists: per variable for
//! `<ModelStructure>` (FMI 3.0 lists whole variables there), per element for
//! fmi3GetVariableDependencies (`providesPerElementDependencies`).

use std::collections::BTreeSet;

use fmi2_export::xml::dep_indices;
use fmi2_export::{Causality, Group, Initial, Layout};

use crate::ffi::fmi3Dependent;
use crate::view::{TIME, Var, View};

/// One dependency of fmi3GetVariableDependencies: element `element` (1-based, 0 for all
/// elements or a scalar) of the dependent depends on element `known_element` of the
/// variable `known`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dependency {
    /// Element index of the dependent.
    pub element: usize,
    /// Value reference of the known.
    pub known: u32,
    /// Element index of the known.
    pub known_element: usize,
    /// Kind (always fmi3Dependent: no structure is claimed).
    pub kind: u32,
}

/// The role of a group in `<ModelStructure>`.
fn is_initial_unknown(g: &Group) -> bool {
    g.causality == Causality::Output || g.derivative_of.is_some()
}

/// The runtime dependency list of a group: an output's on inputs, a derivative's on states
/// and inputs; None for a variable that is neither.
fn runtime_deps(g: &Group) -> Option<&'static [fmi2_export::Dep]> {
    if g.derivative_of.is_some() {
        Some(g.derivative_deps)
    } else if g.causality == Causality::Output {
        Some(g.output_deps)
    } else {
        None
    }
}

/// The knowns of initialization mode (inputs, variables with initial = exact, the
/// independent variable), for an unknown declared to depend on all of them.
fn initial_knowns(view: &View) -> Vec<u32> {
    let mut out = vec![TIME];
    for (i, g) in view.groups().iter().enumerate() {
        let exact = match g.initial {
            Some(i) => i == Initial::Exact,
            None => matches!(g.causality, Causality::Parameter | Causality::Input),
        };
        if g.causality == Causality::Input || exact && g.causality == Causality::Parameter {
            out.push(view.vr(fmi2_export::GroupId(i)));
        }
    }
    out
}

/// The dependencies of a variable element by element: in initialization mode (`initial`)
/// those of `<InitialUnknown>`, else those of `<Output>` and `<ContinuousStateDerivative>`.
/// A variable that is no unknown there has none.
pub fn of(view: &View, layout: &Layout, v: Var, initial: bool) -> Vec<Dependency> {
    let Var::Group(gid) = v else {
        return Vec::new();
    };
    let g = &view.groups()[gid.0];
    let deps = if initial {
        if !is_initial_unknown(g) {
            return Vec::new();
        }
        if !g.initial_deps_listed {
            return initial_knowns(view)
                .into_iter()
                .map(|known| Dependency {
                    element: 0,
                    known,
                    known_element: 0,
                    kind: fmi3Dependent,
                })
                .collect();
        }
        g.initial_deps
    } else {
        match runtime_deps(g) {
            Some(d) => d,
            None => return Vec::new(),
        }
    };
    let mut out = Vec::new();
    for e in 0..g.len {
        let element = if g.len == 1 { 0 } else { e + 1 };
        for scalar in dep_indices(layout, deps, e) {
            let (known, known_element) = view.of_scalar(layout, scalar);
            out.push(Dependency {
                element,
                known,
                known_element,
                kind: fmi3Dependent,
            });
        }
    }
    out
}

/// The value references a group's dependency list names, whole variables (the
/// `dependencies` attribute of `<ModelStructure>`); None: not listed (depends on all).
pub fn variables(
    view: &View,
    layout: &Layout,
    g: &Group,
    deps: &[fmi2_export::Dep],
    listed: bool,
) -> Option<Vec<u32>> {
    if !listed {
        return None;
    }
    let mut out = BTreeSet::new();
    for e in 0..g.len {
        for scalar in dep_indices(layout, deps, e) {
            out.insert(view.of_scalar(layout, scalar).0);
        }
    }
    Some(out.into_iter().collect())
}
