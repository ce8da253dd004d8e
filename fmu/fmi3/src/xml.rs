//! The FMI 3.0 `modelDescription.xml`, `terminalsAndIcons/terminalsAndIcons.xml` and
//! `documentation/index.html` of a model, rendered from the same variable table as the FMI
//! 2.0 ones (`fmi2_export::xml`, whose unit, category and dependency pieces they share). The
//! committed `modelDescription/fmi3/*.xml` are these renderings; `fmu/pack`'s tests prove it.
//!
//! What differs from FMI 2.0: arrays are one variable with `<Dimension start="n"/>`, choices
//! are `<Enumeration>`s of an `<EnumerationType>`, the `independent` variable `time` and the
//! `event_indicators` variable are added (see [`crate::view`]), dependencies name whole
//! variables, and the capability flags of FMI 3.0 (event mode, early return, adjoint and
//! per-element dependencies).

use std::collections::BTreeSet;
use std::fmt::Write;

use fmi2_export::xml::{
    default_experiment, esc, log_categories, real, start_attr, start_text, type_text,
    unit_definitions,
};
use fmi2_export::{Causality, Group, GroupId, Initial, Layout, Model, Start, VarType};

use crate::dependencies;
use crate::view::{TIME, View, group_ty};

/// The `<Float64Type>` that carries a unit: FMI 3.0 variables may name their unit directly,
/// but the `fmi` crate's reader (fmi-schema 0.8) refuses a `unit` attribute on a variable,
/// so every unit comes through a declared type, as in the Modelica Reference FMUs.
const QUANTITIES: &[(&str, &str)] = &[
    ("rad", "Angle"),
    ("rad/s", "AngularVelocity"),
    ("rad/s2", "AngularAcceleration"),
    ("rad.s", "AngleIntegral"),
    ("N.m", "Torque"),
    ("N.m/rad", "TorsionalStiffness"),
    ("N.m/(rad.s)", "IntegralGain"),
    ("N.m.s/rad", "TorsionalDamping"),
    ("kg", "Mass"),
    ("s", "Time"),
    ("1/s", "Rate"),
    ("m", "Position"),
];

/// The declared type of a unit.
fn unit_type(unit: &str) -> &'static str {
    QUANTITIES
        .iter()
        .find(|(u, _)| *u == unit)
        .map(|(_, t)| *t)
        .unwrap_or_else(|| panic!("unit {unit:?} has no declared type in fmi3-export"))
}

/// The start attribute of a group: one value when all elements share it, else the list.
fn start_value(g: &Group) -> Option<String> {
    if g.initial == Some(Initial::Calculated) || matches!(g.start, Start::None) {
        return None;
    }
    let vals: Vec<String> = (0..g.len).filter_map(|e| start_attr(g, e)).collect();
    if vals.iter().all(|v| *v == vals[0]) {
        Some(vals[0].clone())
    } else {
        Some(vals.join(" "))
    }
}

/// The modelDescription.xml (FMI 3.0) of model `M`.
pub fn model_description<M: Model>() -> String {
    let info = M::INFO;
    let view = View::of::<M>();
    let groups = view.groups();
    let layout = Layout::new(groups);
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{}" description="{}" version="{}" generationTool="fmi3-export {}" variableNamingConvention="structured">"#,
        info.name,
        info.guid,
        esc(info.description),
        info.version,
        env!("CARGO_PKG_VERSION"),
    );
    let dd = info.directional_derivatives;
    let common = format!(
        r#"modelIdentifier="{}" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="{dd}" providesAdjointDerivatives="{dd}" providesPerElementDependencies="true""#,
        info.name
    );
    if info.model_exchange.is_some() {
        let _ = writeln!(
            x,
            r#"  <ModelExchange {common} needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>"#
        );
    }
    let _ = writeln!(
        x,
        r#"  <CoSimulation {common} canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="true" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="true" providesEvaluateDiscreteStates="false"/>"#
    );
    x.push_str(&unit_definitions(groups, &["s"]));
    let enums: Vec<_> = {
        let mut seen = BTreeSet::new();
        groups
            .iter()
            .filter_map(|g| match g.ty {
                VarType::Enumeration(e) if seen.insert(e.name) => Some(e),
                _ => None,
            })
            .collect()
    };
    let units: BTreeSet<&str> = groups
        .iter()
        .filter(|g| matches!(g.ty, VarType::Real))
        .filter_map(|g| g.unit)
        .chain(["s"])
        .collect();
    let _ = writeln!(x, "  <TypeDefinitions>");
    for u in QUANTITIES.iter().map(|q| q.0).filter(|u| units.contains(u)) {
        let _ = writeln!(
            x,
            r#"    <Float64Type name="{}" unit="{}"/>"#,
            unit_type(u),
            esc(u)
        );
    }
    for u in &units {
        unit_type(u); // every unit has its type
    }
    for e in enums {
        let _ = writeln!(x, r#"    <EnumerationType name="{}">"#, esc(e.name));
        for (k, (n, d)) in e.items.iter().enumerate() {
            let _ = writeln!(
                x,
                r#"      <Item name="{}" value="{}" description="{}"/>"#,
                esc(n),
                k + 1,
                esc(d)
            );
        }
        let _ = writeln!(x, "    </EnumerationType>");
    }
    let _ = writeln!(x, "  </TypeDefinitions>");
    x.push_str(&log_categories(info.log_categories));
    x.push_str(&default_experiment(&info));
    let _ = writeln!(x, "  <ModelVariables>");
    let _ = writeln!(
        x,
        r#"    <Float64 name="time" valueReference="{TIME}" causality="independent" variability="continuous" declaredType="Time" description="Simulation time"/>"#
    );
    let mut outputs = Vec::new();
    let mut derivatives = Vec::new();
    let mut initial_unknowns = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        let id = GroupId(gi);
        let vr = view.vr(id);
        let (_, element) = group_ty(g);
        let mut attrs = format!(
            r#"name="{}" valueReference="{vr}" description="{}" causality="{}" variability="{}""#,
            esc(&view.name(crate::view::Var::Group(id))),
            esc(g.description),
            g.causality.xml(),
            g.variability.xml()
        );
        if let Some(i) = g.initial {
            let _ = write!(attrs, r#" initial="{}""#, i.xml());
        }
        match (g.ty, g.unit) {
            (VarType::Enumeration(e), _) => {
                let _ = write!(attrs, r#" declaredType="{}""#, esc(e.name));
            }
            (VarType::Real, Some(u)) => {
                let _ = write!(attrs, r#" declaredType="{}""#, unit_type(u));
            }
            _ => {}
        }
        let integer = matches!(g.ty, VarType::Integer);
        let fmt = |v: f64| {
            if integer {
                (v as i64).to_string()
            } else {
                real(v)
            }
        };
        if !matches!(g.ty, VarType::Enumeration(_)) {
            if let Some(min) = g.min {
                let _ = write!(attrs, r#" min="{}""#, fmt(min));
            }
            if let Some(max) = g.max {
                let _ = write!(attrs, r#" max="{}""#, fmt(max));
            }
        }
        let start = start_value(g);
        if let (Some(s), false) = (&start, matches!(g.ty, VarType::String)) {
            let _ = write!(attrs, r#" start="{s}""#);
        }
        if let Some(of) = g.derivative_of {
            let _ = write!(attrs, r#" derivative="{}""#, view.vr(of));
        }
        if g.reinit {
            attrs.push_str(r#" reinit="true""#);
        }
        let mut children = String::new();
        if g.len > 1 {
            let _ = write!(children, r#"<Dimension start="{}"/>"#, g.len);
        }
        if let (Some(s), true) = (&start, matches!(g.ty, VarType::String)) {
            let _ = write!(children, r#"<Start value="{s}"/>"#);
        }
        if children.is_empty() {
            let _ = writeln!(x, "    <{element} {attrs}/>");
        } else {
            let _ = writeln!(x, "    <{element} {attrs}>{children}</{element}>");
        }
        let deps = |d, listed| dependencies::variables(&view, &layout, g, d, listed);
        if g.causality == Causality::Output {
            outputs.push((vr, deps(g.output_deps, true)));
            initial_unknowns.push((vr, deps(g.initial_deps, g.initial_deps_listed)));
        } else if g.derivative_of.is_some() {
            derivatives.push((vr, deps(g.derivative_deps, true)));
            initial_unknowns.push((vr, deps(g.initial_deps, g.initial_deps_listed)));
        }
    }
    if let Some(vr) = view.indicators_vr() {
        let _ = writeln!(
            x,
            r#"    <Float64 name="event_indicators" valueReference="{vr}" description="{}" causality="local" variability="continuous" initial="calculated"><Dimension start="{}"/></Float64>"#,
            esc(M::EVENT_INDICATORS),
            view.indicators()
        );
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let list = |d: &Option<Vec<u32>>| match d {
        Some(d) => format!(
            r#" dependencies="{}""#,
            d.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        ),
        None => String::new(),
    };
    for (vr, d) in &outputs {
        let _ = writeln!(x, r#"    <Output valueReference="{vr}"{}/>"#, list(d));
    }
    for (vr, d) in &derivatives {
        let _ = writeln!(
            x,
            r#"    <ContinuousStateDerivative valueReference="{vr}"{}/>"#,
            list(d)
        );
    }
    initial_unknowns.sort_by_key(|(vr, _)| *vr);
    for (vr, d) in &initial_unknowns {
        let _ = writeln!(
            x,
            r#"    <InitialUnknown valueReference="{vr}"{}/>"#,
            list(d)
        );
    }
    if let Some(vr) = view.indicators_vr() {
        let _ = writeln!(x, r#"    <EventIndicator valueReference="{vr}"/>"#);
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// `terminalsAndIcons/terminalsAndIcons.xml` of model `M`, if it declares terminals.
pub fn terminals_and_icons<M: Model>() -> Option<String> {
    if M::TERMINALS.is_empty() {
        return None;
    }
    let groups = M::variables();
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(x, r#"<fmiTerminalsAndIcons fmiVersion="3.0">"#);
    let _ = writeln!(x, "  <Terminals>");
    for t in M::TERMINALS {
        let _ = writeln!(
            x,
            r#"    <Terminal name="{}" matchingRule="plug" description="{}">"#,
            esc(t.name),
            esc(t.description)
        );
        for m in t.members {
            let name = esc(groups[m.0].name);
            let _ = writeln!(
                x,
                r#"      <TerminalMemberVariable variableName="{name}" memberName="{name}" variableKind="signal"/>"#
            );
        }
        let _ = writeln!(x, "    </Terminal>");
    }
    let _ = writeln!(x, "  </Terminals>");
    let _ = writeln!(x, "</fmiTerminalsAndIcons>");
    Some(x)
}

/// documentation/index.html of the FMI 3.0 archive: every variable with its value
/// reference, causality, variability, type, dimension, unit, start, range and description.
pub fn documentation<M: Model>() -> String {
    let info = M::INFO;
    let view = View::of::<M>();
    let mut h = String::new();
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{0}</title>\n<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}}th{{background:#eee}}code{{white-space:nowrap}}</style></head><body>\n<h1>{0}</h1>\n<p>{1}</p>\n<p>FMI 3.0 {3}, instantiationToken <code>{2}</code>. Value reference 0 is <code>time</code>; an array is one variable of the given dimension.</p>",
        info.name,
        esc(info.description),
        info.guid,
        if info.model_exchange.is_some() {
            "model exchange and co-simulation (event mode, early return)"
        } else {
            "co-simulation (event mode, early return)"
        }
    );
    let _ = writeln!(
        h,
        "<h2>Variables</h2>\n<table><tr><th>name</th><th>value reference</th><th>causality</th><th>variability</th><th>type</th><th>dimension</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>"
    );
    for (gi, g) in view.groups().iter().enumerate() {
        let id = GroupId(gi);
        let ty = match g.ty {
            VarType::Enumeration(_) => type_text(g, true).replace("Integer choice", "Enumeration"),
            _ => group_ty(g).1.to_string(),
        };
        let range = match (g.min, g.max) {
            (Some(a), Some(b)) => format!("[{}, {}]", real(a), real(b)),
            (Some(a), None) => format!("≥ {}", real(a)),
            (None, Some(b)) => format!("≤ {}", real(b)),
            _ => String::new(),
        };
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&view.name(crate::view::Var::Group(id))),
            view.vr(id),
            g.causality.xml(),
            g.variability.xml(),
            esc(&ty),
            if g.len > 1 {
                g.len.to_string()
            } else {
                String::new()
            },
            esc(g.unit.unwrap_or("")),
            esc(&start_text(g).unwrap_or_else(|| "calculated".to_string())),
            esc(&range),
            esc(g.description)
        );
    }
    if let Some(vr) = view.indicators_vr() {
        let _ = writeln!(
            h,
            "<tr><td><code>event_indicators</code></td><td>{vr}</td><td>local</td><td>continuous</td><td>Float64</td><td>{}</td><td></td><td>calculated</td><td></td><td>{}</td></tr>",
            view.indicators(),
            esc(M::EVENT_INDICATORS)
        );
    }
    let _ = writeln!(h, "</table>\n</body></html>");
    h
}
