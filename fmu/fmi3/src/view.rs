//! The FMI 3.0 view of a model's variable table: one value reference per variable (an array
//! group is one variable with a `<Dimension>`), FMI 3.0's types, and the two variables FMI
//! 3.0 adds to the table:
//!
//! - value reference 0: `time`, the one `independent` variable;
//! - value reference k (1 …): group k − 1 of the table, in declaration order, so a group
//!   appended to a table gets the next reference and nothing else changes;
//! - the last one, for a model with event indicators: `event_indicators`, the array
//!   `<EventIndicator>` refers to (FMI 3.0 names event indicators by a variable).

use fmi2_export::{Group, GroupId, Layout, Model, VarType};

/// The value reference of `time`.
pub const TIME: u32 = 0;

/// A variable of the FMI 3.0 view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Var {
    /// The independent variable.
    Time,
    /// A group of the table.
    Group(GroupId),
    /// The event indicators of model exchange.
    EventIndicators,
}

/// The FMI 3.0 variable types (the typed getters and setters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    /// fmi3Float32.
    Float32,
    /// fmi3Float64: Real groups, `time`, `event_indicators`.
    Float64,
    /// fmi3Int8.
    Int8,
    /// fmi3UInt8.
    UInt8,
    /// fmi3Int16.
    Int16,
    /// fmi3UInt16.
    UInt16,
    /// fmi3Int32: Integer groups.
    Int32,
    /// fmi3UInt32.
    UInt32,
    /// fmi3Int64: Enumeration groups (FMI 3.0 exchanges enumerations as Int64).
    Int64,
    /// fmi3UInt64.
    UInt64,
    /// fmi3Boolean.
    Boolean,
    /// fmi3String.
    String,
    /// fmi3Binary.
    Binary,
    /// fmi3Clock.
    Clock,
}

impl Ty {
    /// The type's name in calls and messages.
    pub fn name(self) -> &'static str {
        match self {
            Ty::Float32 => "Float32",
            Ty::Float64 => "Float64",
            Ty::Int8 => "Int8",
            Ty::UInt8 => "UInt8",
            Ty::Int16 => "Int16",
            Ty::UInt16 => "UInt16",
            Ty::Int32 => "Int32",
            Ty::UInt32 => "UInt32",
            Ty::Int64 => "Int64",
            Ty::UInt64 => "UInt64",
            Ty::Boolean => "Boolean",
            Ty::String => "String",
            Ty::Binary => "Binary",
            Ty::Clock => "Clock",
        }
    }
}

/// The FMI 3.0 type of a group, and its name in the XML and in messages.
pub fn group_ty(g: &Group) -> (Ty, &'static str) {
    match g.ty {
        VarType::Real => (Ty::Float64, "Float64"),
        VarType::Integer => (Ty::Int32, "Int32"),
        VarType::Enumeration(_) => (Ty::Int64, "Enumeration"),
        VarType::Boolean => (Ty::Boolean, "Boolean"),
        VarType::String => (Ty::String, "String"),
    }
}

/// The variables of model `M` as FMI 3.0 has them.
#[derive(Debug, Clone, Copy)]
pub struct View {
    groups: &'static [Group],
    indicators: usize,
}

impl View {
    /// The view of model `M`.
    pub fn of<M: Model>() -> View {
        View {
            groups: M::variables(),
            indicators: M::INFO.model_exchange.map_or(0, |m| m.event_indicators),
        }
    }

    /// The table.
    pub fn groups(&self) -> &'static [Group] {
        self.groups
    }

    /// The value reference of a group.
    pub fn vr(&self, g: GroupId) -> u32 {
        g.0 as u32 + 1
    }

    /// The value reference of `event_indicators`, if the model has event indicators.
    pub fn indicators_vr(&self) -> Option<u32> {
        (self.indicators > 0).then_some(self.groups.len() as u32 + 1)
    }

    /// The number of event indicators.
    pub fn indicators(&self) -> usize {
        self.indicators
    }

    /// The variable behind a value reference.
    pub fn var(&self, vr: u32) -> Option<Var> {
        match vr {
            TIME => Some(Var::Time),
            _ if Some(vr) == self.indicators_vr() => Some(Var::EventIndicators),
            _ => {
                let g = vr as usize - 1;
                (g < self.groups.len()).then_some(Var::Group(GroupId(g)))
            }
        }
    }

    /// The number of values a variable holds.
    pub fn len(&self, v: Var) -> usize {
        match v {
            Var::Time => 1,
            Var::Group(g) => self.groups[g.0].len,
            Var::EventIndicators => self.indicators,
        }
    }

    /// The FMI 3.0 type of a variable.
    pub fn ty(&self, v: Var) -> Ty {
        match v {
            Var::Time | Var::EventIndicators => Ty::Float64,
            Var::Group(g) => group_ty(&self.groups[g.0]).0,
        }
    }

    /// The name of a variable in the XML (arrays without brackets, `der(q)` for a
    /// derivative).
    pub fn name(&self, v: Var) -> String {
        match v {
            Var::Time => "time".into(),
            Var::EventIndicators => "event_indicators".into(),
            Var::Group(g) => {
                let g = &self.groups[g.0];
                if g.derivative_of.is_some() {
                    format!("der({})", g.name)
                } else {
                    g.name.to_string()
                }
            }
        }
    }

    /// The value reference of the variable holding a scalar of the table (1-based scalar
    /// index), and the element's 1-based index in it (0 for a scalar variable).
    pub fn of_scalar(&self, layout: &Layout, scalar: u32) -> (u32, usize) {
        let slot = layout.slot(scalar).expect("a scalar of the table");
        let g = &self.groups[slot.group.0];
        let element = if g.len == 1 { 0 } else { slot.element + 1 };
        (self.vr(slot.group), element)
    }
}
