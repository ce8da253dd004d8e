//! The variables of one model as the master sees them: name, value reference, type
//! (with the items of an enumeration) and causality — read from an FMU's
//! `modelDescription.xml` ([`VariableTable::from_model_description`]) or from a linked
//! model's `fmi2-export` table ([`VariableTable::from_groups`]). Both give the same table
//! for the same model, so both modes of the master accept and reject the same `NAME=VALUE`.

use std::collections::HashMap;

use anyhow::{Context, Result, bail};
#[cfg(feature = "fmi")]
use fmi::fmi2::schema as md;

/// Type of a scalar variable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Kind {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
    /// An enumeration (exchanged as fmi2Integer): its type name and its items (name, value).
    /// An Integer whose description lists its codes, `"… (1 = none, 2 = constant)"`, is
    /// read as an enumeration without a type name.
    Enumeration {
        /// The declared type (TypeDefinitions/SimpleType name), if the FMU declares one.
        type_name: Option<String>,
        /// Items as (name, value).
        items: Vec<(String, i32)>,
    },
    /// A variable of an FMI 3.0 FMU that this master does not exchange: its type (`Float32`,
    /// `UInt8`, `Binary`, `Clock` …) or `Float64 array` (a variable with `<Dimension>`s,
    /// one value reference for all its elements). It cannot be set, wired or recorded.
    Unsupported(&'static str),
}

impl Kind {
    /// Short name for messages.
    pub fn name(&self) -> &'static str {
        match self {
            Kind::Real => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
            Kind::Enumeration { .. } => "Enumeration",
            Kind::Unsupported(what) => what,
        }
    }
}

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the master before or during initialization (or between steps if tunable).
    Parameter,
    /// Computed by the FMU from parameters.
    CalculatedParameter,
    /// Set by the master during the simulation.
    Input,
    /// Read by the master.
    Output,
    /// Internal.
    Local,
    /// The independent variable (time).
    Independent,
}

impl Causality {
    /// The XML spelling.
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// One scalar variable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Variable {
    /// Full scalar name (`payload`, `Kp[2]`, `fault.kind`).
    pub name: String,
    /// Value reference.
    pub vr: u32,
    /// Type.
    pub kind: Kind,
    /// Causality.
    pub causality: Causality,
    /// Whether the variability is `constant` (never settable).
    pub constant: bool,
}

impl Variable {
    /// Whether the master may set it (a non-constant parameter or an input of a type it
    /// exchanges).
    pub fn settable(&self) -> bool {
        !self.constant
            && matches!(self.causality, Causality::Parameter | Causality::Input)
            && !matches!(self.kind, Kind::Unsupported(_))
    }
    /// The array it belongs to and its 1-based index, for names like `Kp[2]`.
    pub fn array_element(&self) -> Option<(&str, usize)> {
        let open = self.name.rfind('[')?;
        let inner = self.name[open + 1..].strip_suffix(']')?;
        let k = inner.parse().ok()?;
        Some((&self.name[..open], k))
    }
}

/// The variables of one model, in value-reference (declaration) order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VariableTable {
    /// The model name (`PumaPlant`).
    pub model: String,
    /// The scalars.
    pub vars: Vec<Variable>,
    by_name: HashMap<String, usize>,
}

impl VariableTable {
    /// A table from its scalars.
    pub fn new(model: &str, vars: Vec<Variable>) -> VariableTable {
        let by_name = vars
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        VariableTable {
            model: model.to_string(),
            vars,
            by_name,
        }
    }

    /// PumaPlant's table, from the linked model (as in PumaPlant.fmu).
    pub fn plant() -> VariableTable {
        use fmi2_export::Model;
        let info = puma_plant::PumaPlant::INFO;
        VariableTable::from_groups(info.name, puma_plant::variables::VARIABLES)
    }

    /// PumaController's table, from the linked model (as in PumaController.fmu).
    pub fn controller() -> VariableTable {
        use fmi2_export::Model;
        let info = puma_controller::PumaController::INFO;
        VariableTable::from_groups(info.name, puma_controller::variables::VARIABLES)
    }

    /// The table of a linked model from its `fmi2-export` groups (value references are
    /// 1-based scalar indices in declaration order, as in the exported FMU).
    pub fn from_groups(model: &str, groups: &'static [fmi2_export::Group]) -> VariableTable {
        use fmi2_export::{Causality as C, VarType};
        let mut vars = Vec::new();
        let mut vr = 1u32;
        for g in groups {
            let kind = match g.ty {
                VarType::Real => Kind::Real,
                VarType::Integer => Kind::Integer,
                VarType::Boolean => Kind::Boolean,
                VarType::String => Kind::String,
                VarType::Enumeration(e) => Kind::Enumeration {
                    type_name: Some(e.name.to_string()),
                    items: e
                        .items
                        .iter()
                        .enumerate()
                        .map(|(i, (n, _))| (n.to_string(), i as i32 + 1))
                        .collect(),
                },
            };
            let causality = match g.causality {
                C::Parameter => Causality::Parameter,
                C::CalculatedParameter => Causality::CalculatedParameter,
                C::Input => Causality::Input,
                C::Output => Causality::Output,
                C::Local => Causality::Local,
            };
            for e in 0..g.len {
                vars.push(Variable {
                    name: g.element_name(e),
                    vr,
                    kind: kind.clone(),
                    causality,
                    constant: g.variability == fmi2_export::Variability::Constant,
                });
                vr += 1;
            }
        }
        VariableTable::new(model, vars)
    }

    /// The table of an FMU from its parsed model description. `xml` is the text of the
    /// same `modelDescription.xml`: the `fmi` crate's schema keeps neither the declared
    /// type of an enumeration variable nor the items of an enumeration type, so those are
    /// read from the XML directly.
    #[cfg(feature = "fmi")]
    pub fn from_model_description(
        desc: &md::Fmi2ModelDescription,
        xml: &str,
    ) -> Result<VariableTable> {
        let enums =
            enumerations(xml).context("reading the enumerations of modelDescription.xml")?;
        let mut vars = Vec::with_capacity(desc.model_variables.variables.len());
        for sv in &desc.model_variables.variables {
            let kind = match &sv.elem {
                md::ScalarVariableElement::Real(_) => Kind::Real,
                md::ScalarVariableElement::Integer(_) => {
                    match sv.description.as_deref().and_then(coded_choices) {
                        Some(items) => Kind::Enumeration {
                            type_name: None,
                            items,
                        },
                        None => Kind::Integer,
                    }
                }
                md::ScalarVariableElement::Boolean(_) => Kind::Boolean,
                md::ScalarVariableElement::String => Kind::String,
                md::ScalarVariableElement::Enumeration => {
                    let type_name = enums.declared.get(&sv.name).with_context(|| {
                        format!(
                            "modelDescription.xml: enumeration variable {} has no declaredType",
                            sv.name
                        )
                    })?;
                    let items = enums.types.get(type_name).with_context(|| {
                        format!(
                            "modelDescription.xml: {} is declared as {type_name}, which TypeDefinitions does not define",
                            sv.name
                        )
                    })?;
                    Kind::Enumeration {
                        type_name: Some(type_name.clone()),
                        items: items.clone(),
                    }
                }
            };
            let causality = match sv.causality {
                md::Causality::Parameter => Causality::Parameter,
                md::Causality::CalculatedParameter => Causality::CalculatedParameter,
                md::Causality::Input => Causality::Input,
                md::Causality::Output => Causality::Output,
                md::Causality::Local => Causality::Local,
                md::Causality::Independent => Causality::Independent,
            };
            vars.push(Variable {
                name: sv.name.clone(),
                vr: sv.value_reference,
                kind,
                causality,
                constant: sv.variability == Some(md::Variability::Constant),
            });
        }
        Ok(VariableTable::new(&desc.model_name, vars))
    }

    /// The table of an FMI 3.0 FMU from the text of its `modelDescription.xml`, read here
    /// (the `fmi` crate's FMI 3.0 schema leaves `<Enumeration>` variables out): `Float64`
    /// (Real), `Int32` (Integer, or a choice when its description lists the codes as in
    /// FMI 2.0), `Boolean`, `String` and `Enumeration` (exchanged as Int64, its items from
    /// `TypeDefinitions/EnumerationType`) variables with their causality; every other
    /// type, and any variable with `<Dimension>`s (an array under one value reference), is
    /// [`Kind::Unsupported`]: listed, so that a wiring or a parameter naming it is told
    /// why, but never exchanged.
    #[cfg(feature = "fmi")]
    pub fn from_fmi3_xml(xml: &str) -> Result<VariableTable> {
        let doc = Fmi3Xml::read(xml)?;
        let mut vars = Vec::with_capacity(doc.vars.len());
        for v in doc.vars {
            let kind = if v.array {
                Kind::Unsupported(match v.ty.as_str() {
                    "Float64" => "Float64 array",
                    "Float32" => "Float32 array",
                    "Int32" => "Int32 array",
                    "Int64" => "Int64 array",
                    "Boolean" => "Boolean array",
                    "Enumeration" => "Enumeration array",
                    "String" => "String array",
                    _ => "array",
                })
            } else {
                match v.ty.as_str() {
                    "Float64" => Kind::Real,
                    "Int32" => match v.description.as_deref().and_then(coded_choices) {
                        Some(items) => Kind::Enumeration {
                            type_name: None,
                            items,
                        },
                        None => Kind::Integer,
                    },
                    "Boolean" => Kind::Boolean,
                    "String" => Kind::String,
                    "Enumeration" => {
                        let type_name = v.declared_type.clone().with_context(|| {
                            format!(
                                "modelDescription.xml: enumeration variable {} has no declaredType",
                                v.name
                            )
                        })?;
                        let items = doc.enumerations.get(&type_name).with_context(|| {
                            format!(
                                "modelDescription.xml: {} is declared as {type_name}, which TypeDefinitions does not define as an EnumerationType",
                                v.name
                            )
                        })?;
                        Kind::Enumeration {
                            type_name: Some(type_name),
                            items: items.clone(),
                        }
                    }
                    other => Kind::Unsupported(fmi3_type_name(other)),
                }
            };
            let causality = match v.causality.as_deref().unwrap_or("local") {
                "parameter" | "structuralParameter" => Causality::Parameter,
                "calculatedParameter" => Causality::CalculatedParameter,
                "input" => Causality::Input,
                "output" => Causality::Output,
                "local" => Causality::Local,
                "independent" => Causality::Independent,
                other => bail!(
                    "modelDescription.xml: variable {} has the causality {other:?}, which FMI 3.0 does not define",
                    v.name
                ),
            };
            vars.push(Variable {
                name: v.name,
                vr: v.vr,
                kind,
                causality,
                constant: v.variability.as_deref() == Some("constant"),
            });
        }
        Ok(VariableTable::new(&doc.model, vars))
    }

    /// The scalar of that exact name.
    pub fn get(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|&i| &self.vars[i])
    }

    /// The elements `name[1]`, `name[2]`, … of an array, in index order (empty if `name`
    /// is not an array).
    pub fn array(&self, name: &str) -> Vec<&Variable> {
        let mut out = Vec::new();
        for k in 1.. {
            match self.get(&format!("{name}[{k}]")) {
                Some(v) => out.push(v),
                None => break,
            }
        }
        out
    }

    /// A scalar that the master must find, with the causality it needs (the coupling
    /// variables `q[1]`, `tau[1]` …).
    pub fn require(&self, name: &str, causality: Causality) -> Result<&Variable> {
        const WHICH: &str = "--plant must be PumaPlant.fmu and --controller PumaController.fmu";
        let v = self.get(name).with_context(|| {
            format!(
                "{} has no variable {name}, which the master couples; {WHICH}",
                self.model
            )
        })?;
        if v.causality != causality || v.kind != Kind::Real {
            bail!(
                "{}: {name} is a {} {} variable, but the master couples it as a Real {}; {WHICH}",
                self.model,
                v.kind.name(),
                v.causality.name(),
                causality.name()
            );
        }
        Ok(v)
    }

    /// The value references of `name[1]` … `name[n]`, which must be Real variables of the
    /// given causality.
    pub fn require_array(&self, name: &str, n: usize, causality: Causality) -> Result<Vec<u32>> {
        (1..=n)
            .map(|k| Ok(self.require(&format!("{name}[{k}]"), causality)?.vr))
            .collect()
    }

    /// The output variables, in table order.
    pub fn outputs(&self) -> impl Iterator<Item = &Variable> {
        self.vars
            .iter()
            .filter(|v| v.causality == Causality::Output)
    }

    /// Names close to `query` (for "did you mean"), best first: settable scalars and arrays
    /// (shown as `Kp[1..6]`).
    pub fn suggestions(&self, query: &str, max: usize) -> Vec<String> {
        let mut scored: Vec<(usize, String)> = Vec::new();
        let q = query.to_lowercase();
        for (label, key) in self.settable_names() {
            let k = key.to_lowercase();
            let d = levenshtein(&q, &k);
            let limit = (k.len().max(q.len()) / 3).max(2);
            let related = k.contains(&q) || (q.len() >= 3 && q.contains(&k) && k.len() >= 2);
            if d <= limit || related {
                scored.push((if related { d.min(limit) } else { d }, label));
            }
        }
        scored.sort();
        scored.dedup_by(|a, b| a.1 == b.1);
        scored.into_iter().take(max).map(|(_, n)| n).collect()
    }

    /// (label, key): every settable scalar that is not an array element, and every array
    /// of settable elements once (label `Kp[1..6]`, key `Kp`), in table order.
    pub fn settable_names(&self) -> Vec<(String, String)> {
        let mut out: Vec<(String, String)> = Vec::new();
        for v in self.vars.iter().filter(|v| v.settable()) {
            match v.array_element() {
                Some((base, 1)) => {
                    let n = self.array(base).len();
                    out.push((format!("{base}[1..{n}]"), base.to_string()));
                }
                Some(_) => {}
                None => out.push((v.name.clone(), v.name.clone())),
            }
        }
        out
    }
}

/// The codes of an Integer choice from its description: `"Fault shape (1 = none,
/// 2 = constant, 3 = sine)"` → [("none", 1), ("constant", 2), ("sine", 3)]. At least two
/// codes, each `INTEGER = NAME` with a name of letters, digits, `_`, `-` or `.`.
pub fn coded_choices(description: &str) -> Option<Vec<(String, i32)>> {
    let body = description.trim_end().strip_suffix(')')?;
    let open = body.rfind('(')?;
    let mut items = Vec::new();
    for part in body[open + 1..].split(',') {
        let (v, n) = part.split_once('=')?;
        let v: i32 = v.trim().parse().ok()?;
        let n = n.trim();
        let ok = !n.is_empty()
            && n.chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if !ok || items.iter().any(|(m, _): &(String, i32)| m == n) {
            return None;
        }
        items.push((n.to_string(), v));
    }
    (items.len() >= 2).then_some(items)
}

/// Levenshtein distance on characters.
pub fn levenshtein(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.iter().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// What the schema of the `fmi` crate leaves out of an FMI 2.0 model description.
#[cfg(feature = "fmi")]
#[derive(Debug, Default)]
struct Enumerations {
    /// Enumeration type name → items (name, value).
    types: HashMap<String, Vec<(String, i32)>>,
    /// Enumeration variable name → declared type.
    declared: HashMap<String, String>,
}

#[cfg(feature = "fmi")]
fn unescape(s: &str) -> String {
    if !s.contains('&') {
        return s.to_string();
    }
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Reads `TypeDefinitions/SimpleType/Enumeration/Item` and the `declaredType` of every
/// `ScalarVariable/Enumeration`.
#[cfg(feature = "fmi")]
fn enumerations(xml: &str) -> Result<Enumerations> {
    let mut out = Enumerations::default();
    let mut simple_type: Option<String> = None;
    let mut scalar: Option<String> = None;
    walk_xml(xml, |event, path, attrs| {
        let name = path.last().map(String::as_str).unwrap_or("");
        if event == XmlEvent::Closed {
            match name {
                "SimpleType" => simple_type = None,
                "ScalarVariable" => scalar = None,
                _ => {}
            }
            return Ok(());
        }
        let parent = path
            .len()
            .checked_sub(2)
            .and_then(|i| path.get(i))
            .map(String::as_str);
        match (parent, name) {
            (_, "SimpleType") => simple_type = take(attrs, "name"),
            (_, "ScalarVariable") => scalar = take(attrs, "name"),
            (Some("Enumeration"), "Item") => {
                let (Some(ty), Some(item), Some(value)) = (
                    simple_type.as_ref(),
                    take(attrs, "name"),
                    take(attrs, "value"),
                ) else {
                    bail!(
                        "modelDescription.xml: an enumeration Item lacks its type, name or value"
                    );
                };
                let value: i32 = value.parse().with_context(|| {
                    format!("modelDescription.xml: item {item} of {ty} has value {value:?}")
                })?;
                out.types.entry(ty.clone()).or_default().push((item, value));
            }
            (Some("ScalarVariable"), "Enumeration") => {
                if let (Some(var), Some(ty)) = (scalar.as_ref(), take(attrs, "declaredType")) {
                    out.declared.insert(var.clone(), ty);
                }
            }
            _ => {}
        }
        Ok(())
    })?;
    Ok(out)
}

/// What [`walk_xml`] reports of an element.
#[cfg(feature = "fmi")]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum XmlEvent {
    /// Its start tag is complete: the attributes are read.
    Opened,
    /// It ends (`</X>`, or right after `Opened` for `<X/>`).
    Closed,
}

/// Walks the elements of a model description: `on(event, path, attrs)`, with `path` the
/// element names from the root down to the element concerned (still on it when it closes)
/// and `attrs` its attributes (unescaped; when it opens).
#[cfg(feature = "fmi")]
fn walk_xml(
    xml: &str,
    mut on: impl FnMut(XmlEvent, &[String], &mut Vec<(String, String)>) -> Result<()>,
) -> Result<()> {
    use xmlparser::{ElementEnd, Token, Tokenizer};
    let mut path: Vec<String> = Vec::new();
    let mut attrs: Vec<(String, String)> = Vec::new();
    for token in Tokenizer::from(xml) {
        match token.context("modelDescription.xml is not well-formed XML")? {
            Token::ElementStart { local, .. } => {
                path.push(local.as_str().to_string());
                attrs.clear();
            }
            Token::Attribute { local, value, .. } => {
                attrs.push((local.as_str().to_string(), unescape(value.as_str())));
            }
            Token::ElementEnd { end, .. } => {
                if !matches!(end, ElementEnd::Close(..)) {
                    on(XmlEvent::Opened, &path, &mut attrs)?;
                }
                if !matches!(end, ElementEnd::Open) {
                    on(XmlEvent::Closed, &path, &mut attrs)?;
                    path.pop();
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// What an FMI 3.0 model description says of how to instantiate it for co-simulation.
#[cfg(feature = "fmi")]
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fmi3Interface {
    /// modelName.
    pub model: String,
    /// instantiationToken.
    pub token: String,
    /// The CoSimulation modelIdentifier (None: no co-simulation).
    pub co_simulation: Option<String>,
}

#[cfg(feature = "fmi")]
impl Fmi3Interface {
    /// Reads it from the text of an FMI 3.0 `modelDescription.xml`.
    pub fn read(xml: &str) -> Result<Fmi3Interface> {
        let doc = Fmi3Xml::read(xml)?;
        Ok(Fmi3Interface {
            token: doc
                .token
                .context("modelDescription.xml: fmiModelDescription has no instantiationToken")?,
            model: doc.model,
            co_simulation: doc.co_simulation,
        })
    }

    /// The model description of only this, which the `fmi` crate's FMI 3.0 import reads (its
    /// schema refuses attributes FMI 3.0 allows, such as a Float64's `unit`; the master's
    /// variables come from [`VariableTable::from_fmi3_xml`] on the archive's own XML).
    pub fn minimal_xml(&self) -> String {
        let esc = |s: &str| {
            s.replace('&', "&amp;")
                .replace('<', "&lt;")
                .replace('>', "&gt;")
                .replace('"', "&quot;")
        };
        let cs = self
            .co_simulation
            .as_ref()
            .map(|id| format!("<CoSimulation modelIdentifier=\"{}\"/>", esc(id)))
            .unwrap_or_default();
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\">{cs}<ModelVariables/><ModelStructure/></fmiModelDescription>",
            esc(&self.model),
            esc(&self.token)
        )
    }
}

/// The static name of an FMI 3.0 variable element this master does not exchange.
#[cfg(feature = "fmi")]
fn fmi3_type_name(ty: &str) -> &'static str {
    match ty {
        "Float32" => "Float32",
        "Int8" => "Int8",
        "UInt8" => "UInt8",
        "Int16" => "Int16",
        "UInt16" => "UInt16",
        "UInt32" => "UInt32",
        "Int64" => "Int64",
        "UInt64" => "UInt64",
        "Binary" => "Binary",
        "Clock" => "Clock",
        _ => "unknown FMI 3.0 type",
    }
}

/// Removes and returns the attribute `key`.
#[cfg(feature = "fmi")]
fn take(attrs: &mut Vec<(String, String)>, key: &str) -> Option<String> {
    attrs
        .iter()
        .position(|(k, _)| k == key)
        .map(|i| attrs.swap_remove(i).1)
}

/// One variable element of an FMI 3.0 `ModelVariables`, as written.
#[cfg(feature = "fmi")]
#[derive(Debug, Default)]
struct Fmi3Var {
    ty: String,
    name: String,
    vr: u32,
    causality: Option<String>,
    variability: Option<String>,
    declared_type: Option<String>,
    description: Option<String>,
    /// It has `<Dimension>` children.
    array: bool,
}

/// What the master reads of an FMI 3.0 model description.
#[cfg(feature = "fmi")]
#[derive(Debug, Default)]
struct Fmi3Xml {
    model: String,
    token: Option<String>,
    /// The CoSimulation modelIdentifier, if the FMU has that interface.
    co_simulation: Option<String>,
    vars: Vec<Fmi3Var>,
    /// EnumerationType name → items (name, value).
    enumerations: HashMap<String, Vec<(String, i32)>>,
}

#[cfg(feature = "fmi")]
impl Fmi3Xml {
    fn read(xml: &str) -> Result<Fmi3Xml> {
        const TYPES: [&str; 14] = [
            "Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64",
            "UInt64", "Boolean", "String", "Binary", "Clock",
        ];
        let mut out = Fmi3Xml::default();
        let mut version = None;
        // The variable being read (until its element closes) and the enumeration type.
        let mut var: Option<Fmi3Var> = None;
        let mut enum_type: Option<String> = None;
        walk_xml(xml, |event, path, attrs| {
            match event {
                XmlEvent::Opened => Self::opened(
                    path,
                    attrs,
                    &mut out,
                    &mut var,
                    &mut enum_type,
                    &mut version,
                    &TYPES,
                )?,
                XmlEvent::Closed => match path.last().map(String::as_str) {
                    Some("EnumerationType") => enum_type = None,
                    Some(_) if path.len() == 3 && path[1] == "ModelVariables" => {
                        if let Some(v) = var.take() {
                            out.vars.push(v);
                        }
                    }
                    _ => {}
                },
            }
            Ok(())
        })?;
        match version.as_deref() {
            Some(v) if v.starts_with("3.") => Ok(out),
            Some(v) => bail!("modelDescription.xml has fmiVersion=\"{v}\", not 3.0"),
            None => bail!("modelDescription.xml has no fmiModelDescription with an fmiVersion"),
        }
    }

    /// The start tag of the element at the end of `path` is complete (its attributes read).
    #[allow(clippy::too_many_arguments)]
    fn opened(
        path: &[String],
        attrs: &mut Vec<(String, String)>,
        out: &mut Fmi3Xml,
        var: &mut Option<Fmi3Var>,
        enum_type: &mut Option<String>,
        version: &mut Option<String>,
        types: &[&str],
    ) -> Result<()> {
        let name = path.last().map(String::as_str).unwrap_or("");
        let parent = path.len().checked_sub(2).map(|i| path[i].as_str());
        match (path.len(), parent, name) {
            (1, _, "fmiModelDescription") => {
                *version = take(attrs, "fmiVersion");
                out.model = take(attrs, "modelName").unwrap_or_default();
                out.token = take(attrs, "instantiationToken");
            }
            (2, _, "CoSimulation") => {
                out.co_simulation = Some(take(attrs, "modelIdentifier").with_context(|| {
                    "modelDescription.xml: CoSimulation has no modelIdentifier".to_string()
                })?);
            }
            (3, Some("TypeDefinitions"), "EnumerationType") => {
                *enum_type = take(attrs, "name");
            }
            (4, Some("EnumerationType"), "Item") => {
                let (Some(ty), Some(item), Some(value)) = (
                    enum_type.as_ref(),
                    take(attrs, "name"),
                    take(attrs, "value"),
                ) else {
                    bail!(
                        "modelDescription.xml: an enumeration Item lacks its type, name or value"
                    );
                };
                let value: i32 = value.parse().with_context(|| {
                    format!("modelDescription.xml: item {item} of {ty} has value {value:?}")
                })?;
                out.enumerations
                    .entry(ty.clone())
                    .or_default()
                    .push((item, value));
            }
            (3, Some("ModelVariables"), ty) if ty == "Enumeration" || types.contains(&ty) => {
                let name = take(attrs, "name").with_context(|| {
                    format!("modelDescription.xml: a {ty} variable has no name")
                })?;
                let vr = take(attrs, "valueReference").with_context(|| {
                    format!("modelDescription.xml: variable {name} has no valueReference")
                })?;
                let vr: u32 = vr.parse().with_context(|| {
                    format!("modelDescription.xml: variable {name} has valueReference {vr:?}")
                })?;
                *var = Some(Fmi3Var {
                    ty: ty.to_string(),
                    name,
                    vr,
                    causality: take(attrs, "causality"),
                    variability: take(attrs, "variability"),
                    declared_type: take(attrs, "declaredType"),
                    description: take(attrs, "description"),
                    array: false,
                });
            }
            (4, Some(_), "Dimension") => {
                if let Some(v) = var.as_mut() {
                    v.array = true;
                }
            }
            _ => {}
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance() {
        assert_eq!(levenshtein("Kpp", "Kp"), 1);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(levenshtein("", "abc"), 3);
    }

    #[test]
    fn integer_choices_from_descriptions() {
        let c = coded_choices("Fault shape (1 = none, 2 = constant, 3 = sine)").unwrap();
        assert_eq!(c[1], ("constant".to_string(), 2));
        assert_eq!(c.len(), 3);
        assert!(coded_choices("Faulty joint, 1 to 6").is_none());
        assert!(coded_choices("Gain (N.m/rad)").is_none());
        assert!(coded_choices("x (1 = a)").is_none());
        assert!(coded_choices("x (1 = a b, 2 = c)").is_none());
    }

    #[test]
    #[cfg(feature = "fmi")]
    fn enumerations_from_xml() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription>
  <TypeDefinitions>
    <SimpleType name="K"><Enumeration><Item name="a" value="1" description="x &amp; y"/><Item name="b" value="2"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="1"><Enumeration declaredType="K" start="1"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2"><Real start="1"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let e = enumerations(xml).unwrap();
        assert_eq!(e.types["K"], vec![("a".into(), 1), ("b".into(), 2)]);
        assert_eq!(e.declared["k"], "K");
        assert_eq!(e.declared.len(), 1);
    }

    #[test]
    #[cfg(feature = "fmi")]
    fn an_fmi3_model_description() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{x}">
  <CoSimulation modelIdentifier="M"/>
  <TypeDefinitions>
    <Float64Type name="Angle" unit="deg"/>
    <EnumerationType name="Mode"><Item name="a" value="1"/><Item name="b &amp; c" value="3"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="theta[1]" valueReference="1" causality="input" declaredType="Angle" start="0"/>
    <Float64 name="q" valueReference="2" causality="input" start="0"><Dimension start="6"/></Float64>
    <Enumeration name="mode" valueReference="3" causality="parameter" variability="fixed" declaredType="Mode" start="1"/>
    <Int32 name="kind" valueReference="4" causality="parameter" description="Kind (1 = x, 2 = y)" start="1"/>
    <Int32 name="n" valueReference="5" causality="parameter" start="1"/>
    <UInt8 name="byte" valueReference="6" causality="output"/>
    <Boolean name="flag" valueReference="7" causality="output"/>
    <Float64 name="k" valueReference="8" variability="constant" start="2"/>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;
        let t = VariableTable::from_fmi3_xml(xml).unwrap();
        assert_eq!(t.model, "M");
        assert_eq!(t.vars.len(), 9);
        let v = |n: &str| t.get(n).unwrap();
        assert_eq!(
            (v("time").vr, v("time").causality),
            (0, Causality::Independent)
        );
        assert_eq!(
            (v("theta[1]").kind.clone(), v("theta[1]").causality),
            (Kind::Real, Causality::Input)
        );
        assert_eq!(v("q").kind, Kind::Unsupported("Float64 array"));
        assert!(!v("q").settable());
        assert_eq!(
            v("mode").kind,
            Kind::Enumeration {
                type_name: Some("Mode".into()),
                items: vec![("a".into(), 1), ("b & c".into(), 3)]
            }
        );
        assert!(matches!(
            v("kind").kind,
            Kind::Enumeration {
                type_name: None,
                ..
            }
        ));
        assert_eq!(v("n").kind, Kind::Integer);
        assert_eq!(v("byte").kind, Kind::Unsupported("UInt8"));
        assert_eq!(
            (v("flag").kind.clone(), v("flag").causality),
            (Kind::Boolean, Causality::Output)
        );
        assert!(v("k").constant && v("k").causality == Causality::Local);
        let e = t
            .resolve(&crate::Assignment::parse("q=1").unwrap())
            .unwrap_err();
        assert!(e.to_string().contains("FMI 3.0 Float64 array"), "{e}");
        // Our own FMI 3.0 PumaController: its enumerations with their items, its arrays.
        let ours = VariableTable::from_fmi3_xml(include_str!(
            "../../../modelDescription/fmi3/PumaController.xml"
        ))
        .unwrap();
        assert!(
            matches!(&ours.get("mode").unwrap().kind, Kind::Enumeration { items, .. } if items.iter().any(|(n, _)| n == "hybrid"))
        );
        assert_eq!(
            ours.get("q").unwrap().kind,
            Kind::Unsupported("Float64 array")
        );
        let bad = xml.replace("fmiVersion=\"3.0\"", "fmiVersion=\"2.0\"");
        assert!(VariableTable::from_fmi3_xml(&bad).is_err());
    }

    #[test]
    fn tables_of_both_models() {
        let plant = VariableTable::from_groups("PumaPlant", puma_plant::variables::VARIABLES);
        assert_eq!(plant.get("q[1]").unwrap().causality, Causality::Output);
        assert_eq!(plant.array("tau_max").len(), 6);
        assert!(plant.get("fault.kind").unwrap().settable());
        let s = plant.suggestions("fault.knd", 3);
        assert_eq!(s[0], "fault.kind", "{s:?}");
        let c = VariableTable::from_groups("PumaController", puma_controller::variables::VARIABLES);
        let s = c.suggestions("Kpp", 5);
        assert!(s.contains(&"Kp[1..6]".to_string()), "{s:?}");
    }
}
