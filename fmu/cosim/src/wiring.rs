//! How a controller FMU is connected to the plant and the bench: one link per connected
//! input, `to` ← `from`, with a linear unit conversion `to = factor · from + offset`.
//!
//! ```json
//! {"links": [
//!   {"to": "controller.theta[1]", "from": "plant.q[1]", "factor": 57.29577951308232},
//!   {"to": "controller.theta_ref[1]", "from": "reference.q[1]", "factor": 57.29577951308232},
//!   {"to": "plant.tau[1]", "from": "controller.u[1]"}
//! ]}
//! ```
//!
//! `to` is a Real input of the controller (from a plant output or the bench's reference
//! `reference.q[i]`, `reference.qd[i]`, `reference.qdd[i]`) or of the plant (from a
//! controller output). Every Real input of the controller and the plant's `tau[1..6]`
//! must be connected. The Python side (`pumaftc.wiring`) writes this file from a campaign's
//! or a scenario's `[wiring]` table, after checking names, causalities and units against
//! both model descriptions; this module checks names and causalities again, by value
//! reference, so that a hand-written file fails clearly too. Without a wiring file the
//! master couples PumaController's own names: q, qd ← plant q, qd; plant tau ← tau.

use anyhow::{Context, Result, bail};
use serde::Deserialize;

use crate::table::{Causality, Kind, VariableTable};

/// One connection as the wiring file gives it.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// The input: `controller.<name>` or `plant.<name>`.
    pub to: String,
    /// The source: `plant.<output>`, `controller.<output>` or `reference.q|qd|qdd[i]`.
    pub from: String,
    /// Unit conversion factor (default 1).
    #[serde(default = "one")]
    pub factor: f64,
    /// Unit conversion offset (default 0).
    #[serde(default)]
    pub offset: f64,
}

fn one() -> f64 {
    1.0
}

/// A wiring file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wiring {
    /// The connections.
    pub links: Vec<Link>,
}

impl Wiring {
    /// PumaController's own coupling.
    pub fn ours() -> Wiring {
        let mut links = Vec::new();
        for (to, from) in [("q", "q"), ("qd", "qd")] {
            for i in 1..=6 {
                links.push(Link {
                    to: format!("controller.{to}[{i}]"),
                    from: format!("plant.{from}[{i}]"),
                    factor: 1.0,
                    offset: 0.0,
                });
            }
        }
        for i in 1..=6 {
            links.push(Link {
                to: format!("plant.tau[{i}]"),
                from: format!("controller.tau[{i}]"),
                factor: 1.0,
                offset: 0.0,
            });
        }
        Wiring { links }
    }

    /// Reads a wiring file (JSON).
    pub fn load(path: &std::path::Path) -> Result<Wiring> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading the wiring file {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("the wiring file {}", path.display()))
    }
}

/// What the bench's reference offers a controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceSignal {
    /// q_ref (rad).
    Q,
    /// q̇_ref (rad/s).
    Qd,
    /// q̈_ref (rad/s²).
    Qdd,
}

/// A linear unit conversion; the identity is applied as a copy, so that PumaController's
/// own coupling passes every bit (and the sign of zero) unchanged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conversion {
    /// Factor.
    pub factor: f64,
    /// Offset.
    pub offset: f64,
}

impl Conversion {
    /// Whether it leaves values as they are (factor 1, offset 0).
    #[inline]
    pub fn is_identity(&self) -> bool {
        self.factor == 1.0 && self.offset == 0.0
    }
    /// Applies it.
    #[inline]
    pub fn apply(&self, x: f64) -> f64 {
        if self.is_identity() {
            x
        } else {
            self.factor * x + self.offset
        }
    }
}

/// Where a controller input takes its value from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// Index into the plant outputs the master reads each point.
    Plant(usize),
    /// The bench's reference, one signal of one joint (0-based).
    Reference(ReferenceSignal, usize),
}

/// The wiring resolved to value references, ready for the loop.
#[derive(Debug, Clone)]
pub struct Coupling {
    /// Plant Real outputs read at each point: q[1..6], qd[1..6] first (the metrics use q),
    /// then any other the wiring names.
    pub plant_read: Vec<u32>,
    /// Controller Real inputs set at each point, with their sources.
    pub controller_in: Vec<u32>,
    /// See [`Coupling::controller_in`].
    pub controller_src: Vec<(Source, Conversion)>,
    /// Controller Real outputs read at each point.
    pub controller_read: Vec<u32>,
    /// Plant Real inputs set at each point (tau[1..6] first, in joint order), each from
    /// an index into `controller_read`.
    pub plant_in: Vec<u32>,
    /// See [`Coupling::plant_in`].
    pub plant_src: Vec<(usize, Conversion)>,
    /// Whether the bench's reference is needed at each point.
    pub uses_reference: bool,
    /// Names of the variables of each exchange, for errors (`q[1..6], qd[1..6]`): the plant's
    /// read outputs, the controller's set inputs, its read outputs.
    pub labels: [String; 3],
}

/// `q[1], q[2], …, qd[1]` as `q[1..6], qd[1]`: runs of consecutive elements of an array
/// joined.
pub fn label(table: &VariableTable, vrs: &[u32]) -> String {
    let names: Vec<&str> = vrs
        .iter()
        .map(|vr| {
            table
                .vars
                .iter()
                .find(|v| v.vr == *vr)
                .map_or("?", |v| v.name.as_str())
        })
        .collect();
    let mut parts: Vec<String> = Vec::new();
    let mut run: Option<(&str, usize, usize)> = None;
    let split = |n: &str| -> Option<(String, usize)> {
        let open = n.rfind('[')?;
        let k = n[open + 1..].strip_suffix(']')?.parse().ok()?;
        Some((n[..open].to_string(), k))
    };
    let flush = |run: &mut Option<(&str, usize, usize)>, parts: &mut Vec<String>| {
        if let Some((base, a, b)) = run.take() {
            parts.push(if a == b {
                format!("{base}[{a}]")
            } else {
                format!("{base}[{a}..{b}]")
            });
        }
    };
    for n in &names {
        match split(n) {
            Some((base, k)) => {
                if let Some((b, _, last)) = run.as_mut()
                    && *b == base.as_str()
                    && *last + 1 == k
                {
                    *last = k;
                    continue;
                }
                flush(&mut run, &mut parts);
                let base: &str = &n[..n.rfind('[').unwrap_or(0)];
                run = Some((base, k, k));
            }
            None => {
                flush(&mut run, &mut parts);
                parts.push((*n).to_string());
            }
        }
    }
    flush(&mut run, &mut parts);
    parts.join(", ")
}

fn split(what: &str) -> Result<(&str, &str)> {
    what.split_once('.')
        .filter(|(p, n)| matches!(*p, "plant" | "controller" | "reference") && !n.is_empty())
        .with_context(|| {
            format!("wiring: {what:?} must start with plant., controller. or reference.")
        })
}

fn real(table: &VariableTable, name: &str, causality: Causality, link: &Link) -> Result<u32> {
    let Some(v) = table.get(name) else {
        // An element of an FMI 3.0 array (one value reference for all its elements).
        let base = name.split('[').next().unwrap_or(name);
        if let Some(a) = table
            .get(base)
            .filter(|a| matches!(a.kind, Kind::Unsupported(_)))
        {
            bail!(
                "wiring: {} ← {}: {} has no scalar {name}: {base} is an FMI 3.0 {}, which this master does not wire (export it as scalars {base}[1] …)",
                link.to,
                link.from,
                table.model,
                a.kind.name()
            );
        }
        bail!(
            "wiring: {} ← {}: {} has no variable {name}",
            link.to,
            link.from,
            table.model
        );
    };
    if v.causality != causality || v.kind != Kind::Real {
        bail!(
            "wiring: {} ← {}: {} {name} is a {} {}, not a Real {}",
            link.to,
            link.from,
            table.model,
            v.kind.name(),
            v.causality.name(),
            causality.name()
        );
    }
    Ok(v.vr)
}

fn reference(name: &str, link: &Link) -> Result<(ReferenceSignal, usize)> {
    let parsed = name.split_once('[').and_then(|(sig, rest)| {
        let k: usize = rest.strip_suffix(']')?.parse().ok()?;
        let s = match sig {
            "q" => ReferenceSignal::Q,
            "qd" => ReferenceSignal::Qd,
            "qdd" => ReferenceSignal::Qdd,
            _ => return None,
        };
        (1..=6).contains(&k).then_some((s, k - 1))
    });
    parsed.with_context(|| {
        format!(
            "wiring: {} ← {}: the bench's reference offers reference.q[i], reference.qd[i], reference.qdd[i] for i = 1 … 6",
            link.to, link.from
        )
    })
}

impl Coupling {
    /// Resolves `wiring` against both tables; every controller Real input and the plant's
    /// `tau[1..6]` must be connected once.
    pub fn resolve(
        wiring: &Wiring,
        plant: &VariableTable,
        controller: &VariableTable,
    ) -> Result<Coupling> {
        let mut c = Coupling {
            plant_read: plant.require_array("q", 6, Causality::Output)?,
            controller_in: Vec::new(),
            controller_src: Vec::new(),
            controller_read: Vec::new(),
            plant_in: plant.require_array("tau", 6, Causality::Input)?,
            plant_src: vec![
                (
                    usize::MAX,
                    Conversion {
                        factor: 1.0,
                        offset: 0.0
                    }
                );
                6
            ],
            uses_reference: false,
            labels: Default::default(),
        };
        c.plant_read
            .extend(plant.require_array("qd", 6, Causality::Output)?);
        for link in &wiring.links {
            let conv = Conversion {
                factor: link.factor,
                offset: link.offset,
            };
            if !(conv.factor.is_finite() && conv.offset.is_finite() && conv.factor != 0.0) {
                bail!(
                    "wiring: {} ← {}: the conversion must be finite with a factor ≠ 0",
                    link.to,
                    link.from
                );
            }
            let (to_fmu, to_name) = split(&link.to)?;
            let (from_fmu, from_name) = split(&link.from)?;
            match (to_fmu, from_fmu) {
                ("controller", "plant" | "reference") => {
                    let vr = real(controller, to_name, Causality::Input, link)?;
                    if c.controller_in.contains(&vr) {
                        bail!("wiring: {} is connected twice", link.to);
                    }
                    let src = if from_fmu == "plant" {
                        let p = real(plant, from_name, Causality::Output, link)?;
                        let idx = match c.plant_read.iter().position(|&x| x == p) {
                            Some(i) => i,
                            None => {
                                c.plant_read.push(p);
                                c.plant_read.len() - 1
                            }
                        };
                        Source::Plant(idx)
                    } else {
                        c.uses_reference = true;
                        let (s, j) = reference(from_name, link)?;
                        Source::Reference(s, j)
                    };
                    c.controller_in.push(vr);
                    c.controller_src.push((src, conv));
                }
                ("plant", "controller") => {
                    let vr = real(plant, to_name, Causality::Input, link)?;
                    let slot = c.plant_in.iter().position(|&x| x == vr).with_context(|| {
                        format!(
                            "wiring: {} ← {}: the plant's inputs are tau[1..6]",
                            link.to, link.from
                        )
                    })?;
                    if c.plant_src[slot].0 != usize::MAX {
                        bail!("wiring: {} is connected twice", link.to);
                    }
                    let o = real(controller, from_name, Causality::Output, link)?;
                    let idx = match c.controller_read.iter().position(|&x| x == o) {
                        Some(i) => i,
                        None => {
                            c.controller_read.push(o);
                            c.controller_read.len() - 1
                        }
                    };
                    c.plant_src[slot] = (idx, conv);
                }
                _ => bail!(
                    "wiring: {} ← {}: a controller input takes a plant output or the reference, a plant input a controller output",
                    link.to,
                    link.from
                ),
            }
        }
        for (k, (src, _)) in c.plant_src.iter().enumerate() {
            if *src == usize::MAX {
                bail!(
                    "wiring: plant.tau[{}] is not connected to a controller output",
                    k + 1
                );
            }
        }
        for v in controller
            .vars
            .iter()
            .filter(|v| v.causality == Causality::Input && v.kind == Kind::Real)
        {
            if !c.controller_in.contains(&v.vr) {
                bail!(
                    "wiring: the controller input {} ({}) is not connected",
                    v.name,
                    controller.model
                );
            }
        }
        c.labels = [
            label(plant, &c.plant_read),
            label(controller, &c.controller_in),
            label(controller, &c.controller_read),
        ];
        Ok(c)
    }
}
