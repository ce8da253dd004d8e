//! modelDescription.xml and documentation/index.html, generated from the variable table.
//! The committed `modelDescription/*.xml` files are these renderings; a test in each FMU
//! crate proves it.

use std::collections::BTreeSet;
use std::fmt::Write;

use crate::logger::STANDARD_CATEGORIES;
use crate::model::Model;
use crate::store::Layout;
use crate::variables::{Dep, Group, Initial, Start, VarType, Variability};

/// SI decomposition of the units the FMUs use: (name, kg, m, s, rad).
const UNITS: &[(&str, i32, i32, i32, i32)] = &[
    ("rad", 0, 0, 0, 1),
    ("rad/s", 0, 0, -1, 1),
    ("rad/s2", 0, 0, -2, 1),
    ("rad.s", 0, 0, 1, 1),
    ("N.m", 1, 2, -2, 0),
    ("N.m/rad", 1, 2, -2, -1),
    ("N.m/(rad.s)", 1, 2, -3, -1),
    ("N.m.s/rad", 1, 2, -1, -1),
    ("kg", 1, 0, 0, 0),
    ("s", 0, 0, 1, 0),
    ("1/s", 0, 0, -1, 0),
    ("m", 0, 1, 0, 0),
];

/// Escapes XML text and attribute values.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Shortest decimal that reads back to the same f64.
pub fn real(v: f64) -> String {
    let s = format!("{v:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

/// The start value of element `e` of a group as XML text (escaped), if it has one.
pub fn start_attr(g: &Group, e: usize) -> Option<String> {
    match g.start {
        Start::None => None,
        Start::Real(v) => Some(real(v[e.min(v.len() - 1)])),
        Start::Integer(v) => Some(v[e.min(v.len() - 1)].to_string()),
        Start::Boolean(v) => Some(
            if v[e.min(v.len() - 1)] {
                "true"
            } else {
                "false"
            }
            .to_string(),
        ),
        Start::String(v) => Some(esc(v)),
    }
}

/// The description, with the codes of a choice appended: "Fault shape (1 = none, 2 = constant, …)".
pub fn description(g: &Group) -> String {
    match g.ty {
        VarType::Enumeration(e) => {
            let codes: Vec<String> = e
                .items
                .iter()
                .enumerate()
                .map(|(k, (n, _))| format!("{} = {n}", k + 1))
                .collect();
            format!("{} ({})", g.description, codes.join(", "))
        }
        _ => g.description.to_string(),
    }
}

/// Scalar indices (1-based) a dependency list expands to for element `e`.
pub fn dep_indices(layout: &Layout, deps: &[Dep], e: usize) -> Vec<u32> {
    let mut out = BTreeSet::new();
    for d in deps {
        match *d {
            Dep::All(g) => {
                let first = layout.first_vr(g);
                for k in 0..layout.groups()[g.0].len as u32 {
                    out.insert(first + k);
                }
            }
            Dep::Each(g) => {
                out.insert(layout.first_vr(g) + e as u32);
            }
            Dep::Elements(g, lists) => {
                let len = layout.groups()[g.0].len;
                assert!(!lists.is_empty(), "Dep::Elements without a list");
                for &k in lists[e.min(lists.len() - 1)] {
                    assert!(
                        k < len,
                        "dependency on element {k} of {}, which has {len}",
                        layout.groups()[g.0].name
                    );
                    out.insert(layout.first_vr(g) + k as u32);
                }
            }
        }
    }
    out.into_iter().collect()
}

/// Numbers separated by blanks (the XML lists of value references).
pub fn join(v: &[u32]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// `7…12` for a group of 6 whose first value reference is 7 (`dash` between them).
pub fn vr_range(g: &Group, first: u32, dash: &str) -> String {
    if g.len == 1 {
        first.to_string()
    } else {
        format!("{first}{dash}{}", first + g.len as u32 - 1)
    }
}

/// The type in words; coded choices list their codes (with the item descriptions if asked).
pub fn type_text(g: &Group, item_descriptions: bool) -> String {
    match g.ty {
        VarType::Real => "Real".to_string(),
        VarType::Integer => "Integer".to_string(),
        VarType::Boolean => "Boolean".to_string(),
        VarType::String => "String".to_string(),
        VarType::Enumeration(e) => {
            let items: Vec<String> = e
                .items
                .iter()
                .enumerate()
                .map(|(k, (n, d))| {
                    if item_descriptions {
                        format!("{} = {n}: {d}", k + 1)
                    } else {
                        format!("{} {n}", k + 1)
                    }
                })
                .collect();
            if item_descriptions {
                format!("Integer choice {}: {}", e.name, items.join("; "))
            } else {
                format!("Integer: {}", items.join(", "))
            }
        }
    }
}

/// The start value(s) in words (one value if all elements share it); None if calculated.
pub fn start_text(g: &Group) -> Option<String> {
    if g.initial == Some(Initial::Calculated) {
        return None;
    }
    let vals: Vec<String> = (0..g.len).filter_map(|e| start_attr(g, e)).collect();
    let mut uniq = vals.clone();
    uniq.dedup();
    Some(if uniq.len() == 1 {
        uniq[0].clone()
    } else {
        vals.join(", ")
    })
}

/// `<UnitDefinitions>` of the units a table uses and of `extra` (both standards), with their
/// SI decomposition; empty if none.
pub fn unit_definitions(groups: &[Group], extra: &[&'static str]) -> String {
    let mut x = String::new();
    let used: BTreeSet<&str> = groups
        .iter()
        .filter_map(|g| g.unit)
        .chain(extra.iter().copied())
        .collect();
    if !used.is_empty() {
        let _ = writeln!(x, "  <UnitDefinitions>");
        for (name, kg, m, s, rad) in UNITS.iter().filter(|u| used.contains(u.0)) {
            let mut base = String::new();
            for (attr, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
                if *e != 0 {
                    let _ = write!(base, r#" {attr}="{e}""#);
                }
            }
            let _ = writeln!(
                x,
                r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#,
                esc(name)
            );
        }
        let _ = writeln!(x, "  </UnitDefinitions>");
        for u in &used {
            assert!(
                UNITS.iter().any(|k| k.0 == *u),
                "unit {u:?} has no SI decomposition in fmi2-export"
            );
        }
    }
    x
}

/// `<LogCategories>`: the layer's and the model's (both standards).
pub fn log_categories(model: &[(&str, &str)]) -> String {
    let mut x = String::new();
    let _ = writeln!(x, "  <LogCategories>");
    for (n, d) in STANDARD_CATEGORIES.iter().chain(model) {
        let _ = writeln!(x, r#"    <Category name="{n}" description="{}"/>"#, esc(d));
    }
    let _ = writeln!(x, "  </LogCategories>");
    x
}

/// `<DefaultExperiment>` (both standards), if the model has one.
pub fn default_experiment(info: &crate::model::ModelInfo) -> String {
    match info.default_experiment {
        Some((start, stop, step)) => format!(
            "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>\n",
            real(start),
            real(stop),
            real(step)
        ),
        None => String::new(),
    }
}

/// The modelDescription.xml of model `M`.
pub fn model_description<M: Model>() -> String {
    let info = M::INFO;
    let groups = M::variables();
    let layout = Layout::new(groups);
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" version="{}" generationTool="fmi2-export {}" variableNamingConvention="structured" numberOfEventIndicators="{}">"#,
        info.name,
        info.guid,
        esc(info.description),
        info.version,
        env!("CARGO_PKG_VERSION"),
        info.model_exchange.map_or(0, |m| m.event_indicators)
    );
    let dd = info.directional_derivatives;
    if info.model_exchange.is_some() {
        let _ = writeln!(
            x,
            r#"  <ModelExchange modelIdentifier="{}" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="{dd}"/>"#,
            info.name
        );
    }
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="{dd}"/>"#,
        info.name
    );
    x.push_str(&unit_definitions(groups, &[]));
    x.push_str(&log_categories(info.log_categories));
    x.push_str(&default_experiment(&info));
    let _ = writeln!(x, "  <ModelVariables>");
    let mut vr = 0u32;
    let mut outputs = Vec::new();
    let mut derivatives = Vec::new();
    let mut initial_unknowns = Vec::new();
    for g in groups {
        for e in 0..g.len {
            vr += 1;
            let name = g.element_name(e);
            let mut attrs = format!(
                r#"name="{}" valueReference="{vr}" description="{}" causality="{}" variability="{}""#,
                esc(&name),
                esc(&description(g)),
                g.causality.xml(),
                g.variability.xml()
            );
            if let Some(i) = g.initial {
                let _ = write!(attrs, r#" initial="{}""#, i.xml());
            }
            let mut type_attrs = String::new();
            if let VarType::Enumeration(en) = g.ty {
                let _ = write!(type_attrs, r#" min="1" max="{}""#, en.items.len());
            }
            if let Some(u) = g.unit {
                let _ = write!(type_attrs, r#" unit="{}""#, esc(u));
            }
            let is_real = matches!(g.ty, VarType::Real);
            let fmt = |v: f64| {
                if is_real {
                    real(v)
                } else {
                    (v as i64).to_string()
                }
            };
            if let Some(min) = g.min {
                let _ = write!(type_attrs, r#" min="{}""#, fmt(min));
            }
            if let Some(max) = g.max {
                let _ = write!(type_attrs, r#" max="{}""#, fmt(max));
            }
            if g.initial != Some(Initial::Calculated)
                && let Some(s) = start_attr(g, e)
            {
                let _ = write!(type_attrs, r#" start="{s}""#);
            }
            if let Some(of) = g.derivative_of {
                let _ = write!(
                    type_attrs,
                    r#" derivative="{}""#,
                    layout.first_vr(of) + e as u32
                );
            }
            if g.reinit {
                type_attrs.push_str(r#" reinit="true""#);
            }
            let elem = match g.ty {
                VarType::Real => "Real",
                VarType::Integer => "Integer",
                VarType::Boolean => "Boolean",
                VarType::String => "String",
                // Choices are coded Integers: libcosim (OSP) drops FMI 2.0 Enumeration
                // variables altogether, and every tool sets an Integer.
                VarType::Enumeration(_) => "Integer",
            };
            let _ = writeln!(
                x,
                "    <!-- {vr} --><ScalarVariable {attrs}><{elem}{type_attrs}/></ScalarVariable>"
            );
            let deps = |d| g.initial_deps_listed.then(|| dep_indices(&layout, d, e));
            if g.causality == crate::variables::Causality::Output {
                outputs.push((vr, dep_indices(&layout, g.output_deps, e)));
                initial_unknowns.push((vr, deps(g.initial_deps)));
            } else if g.derivative_of.is_some() {
                derivatives.push((vr, dep_indices(&layout, g.derivative_deps, e)));
                initial_unknowns.push((vr, deps(g.initial_deps)));
            }
        }
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let _ = writeln!(x, "    <Outputs>");
    for (i, d) in &outputs {
        let _ = writeln!(
            x,
            r#"      <Unknown index="{i}" dependencies="{}"/>"#,
            join(d)
        );
    }
    let _ = writeln!(x, "    </Outputs>");
    if !derivatives.is_empty() {
        let _ = writeln!(x, "    <Derivatives>");
        for (i, d) in &derivatives {
            let _ = writeln!(
                x,
                r#"      <Unknown index="{i}" dependencies="{}"/>"#,
                join(d)
            );
        }
        let _ = writeln!(x, "    </Derivatives>");
    }
    let _ = writeln!(x, "    <InitialUnknowns>");
    initial_unknowns.sort_by_key(|(i, _)| *i);
    for (i, d) in &initial_unknowns {
        match d {
            Some(d) => {
                let _ = writeln!(
                    x,
                    r#"      <Unknown index="{i}" dependencies="{}"/>"#,
                    join(d)
                );
            }
            // No dependencies attribute: it may depend on every known.
            None => {
                let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
            }
        }
    }
    let _ = writeln!(x, "    </InitialUnknowns>");
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// documentation/index.html of model `M`: every variable with its reference, causality,
/// variability, type, unit, start, range and description.
pub fn documentation<M: Model>() -> String {
    let info = M::INFO;
    let mut h = String::new();
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{0}</title>\n<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:3px 8px;text-align:left;vertical-align:top}}th{{background:#eee}}code{{white-space:nowrap}}</style></head><body>\n<h1>{0}</h1>\n<p>{1}</p>\n<p>FMI 2.0 {4}, GUID <code>{2}</code>, version {3}.</p>",
        info.name,
        esc(info.description),
        info.guid,
        info.version,
        if info.model_exchange.is_some() {
            "model exchange and co-simulation"
        } else {
            "co-simulation"
        }
    );
    if let Some((start, stop, step)) = info.default_experiment {
        let _ = writeln!(
            h,
            "<p>Default experiment: {} s to {} s, step {} s.</p>",
            real(start),
            real(stop),
            real(step)
        );
    }
    let _ = writeln!(
        h,
        "<h2>Variables</h2>\n<table><tr><th>name</th><th>value references</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>"
    );
    let layout = Layout::new(M::variables());
    for (gi, g) in M::variables().iter().enumerate() {
        let first = layout.first_vr(crate::variables::GroupId(gi));
        let vrs = vr_range(g, first, "…");
        let name = g.display_name();
        let ty = type_text(g, true);
        let start = start_text(g).unwrap_or_else(|| "calculated".to_string());
        let range = match (g.min, g.max) {
            (Some(a), Some(b)) => format!("[{}, {}]", real(a), real(b)),
            (Some(a), None) => format!("≥ {}", real(a)),
            (None, Some(b)) => format!("≤ {}", real(b)),
            _ => String::new(),
        };
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{vrs}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&name),
            g.causality.xml(),
            g.variability.xml(),
            esc(&ty),
            esc(g.unit.unwrap_or("")),
            esc(&start),
            esc(&range),
            esc(g.description)
        );
    }
    let _ = writeln!(h, "</table>\n<h2>Log categories</h2>\n<ul>");
    for (n, d) in STANDARD_CATEGORIES.iter().chain(info.log_categories) {
        let _ = writeln!(h, "<li><code>{n}</code>: {}</li>", esc(d));
    }
    let _ = writeln!(h, "</ul>\n</body></html>");
    h
}

/// A Markdown table of the variables of model `M` (for fmu/README.md), one row per group.
pub fn markdown<M: Model>() -> String {
    let layout = Layout::new(M::variables());
    let mut m = String::from(
        "| variable | vr | causality | type | unit | start | description |\n| --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for (gi, g) in M::variables().iter().enumerate() {
        let first = layout.first_vr(crate::variables::GroupId(gi));
        let vrs = vr_range(g, first, "–");
        let name = format!("`{}`", g.display_name());
        let ty = type_text(g, false);
        let start = match start_text(g) {
            None => String::new(),
            Some(shown) => match g.ty {
                VarType::Enumeration(e) => {
                    let v = shown.parse::<i32>().unwrap_or(0);
                    format!("{v} ({})", e.name_of(v).unwrap_or("?"))
                }
                VarType::String => format!("\"{shown}\""),
                _ => shown,
            },
        };
        // A tunable parameter may be set while the model runs: say so where it is listed.
        let causality = match g.variability {
            Variability::Tunable => format!("{}, tunable", g.causality.xml()),
            _ => g.causality.xml().to_string(),
        };
        let _ = writeln!(
            m,
            "| {name} | {vrs} | {causality} | {ty} | {} | {start} | {} |",
            g.unit.unwrap_or(""),
            g.description.replace('|', "\\|")
        );
    }
    m
}
