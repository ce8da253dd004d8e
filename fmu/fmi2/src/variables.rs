//! Declaring an FMU's variables once: names, types, causality, variability, units, start
//! values, ranges, descriptions and dependencies. The XML, the HTML documentation, the value
//! store and the checks of every fmi2Set/Get call are all derived from this table.
//!
//! A variable *group* is a scalar (`payload`) or a 1-based array (`q[1]` … `q[6]`). Value
//! references are assigned in declaration order, starting at 1, one per scalar, and equal
//! the scalar's index in `ModelVariables` (which the ModelStructure refers to).

/// Index of a group in its model's table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct GroupId(pub usize);

/// A dependency of an unknown on a known group (ModelStructure).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dep {
    /// Every element depends on every element of the group.
    All(GroupId),
    /// Element k depends on element k of the group (same length).
    Each(GroupId),
    /// Element k depends on the elements `lists[k]` (0-based) of the group, and on no other;
    /// the last list also applies to the elements after it: `Elements(Q0, &[&[0, 1, 2]])`
    /// is `q0[1]`, `q0[2]`, `q0[3]` for every element, `Elements(P, &[&[0], &[]])` makes only
    /// element 1 depend on the scalar `P`.
    Elements(GroupId, &'static [&'static [usize]]),
}

/// An enumeration type: item names (values 1, 2, …) and their descriptions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnumType {
    /// Type name in TypeDefinitions.
    pub name: &'static str,
    /// Items as (name, description); item k has value k + 1.
    pub items: &'static [(&'static str, &'static str)],
}

impl EnumType {
    /// The value of an item name.
    pub fn value_of(&self, item: &str) -> Option<i32> {
        self.items
            .iter()
            .position(|(n, _)| *n == item)
            .map(|i| i as i32 + 1)
    }
    /// The name of a value.
    pub fn name_of(&self, value: i32) -> Option<&'static str> {
        usize::try_from(value - 1)
            .ok()
            .and_then(|i| self.items.get(i))
            .map(|(n, _)| *n)
    }
}

/// Base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VarType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
    /// An enumeration (stored and exchanged as fmi2Integer).
    Enumeration(&'static EnumType),
}

impl VarType {
    /// The storage class the value lives in.
    pub fn store(self) -> StoreKind {
        match self {
            VarType::Real => StoreKind::Real,
            VarType::Integer | VarType::Enumeration(_) => StoreKind::Integer,
            VarType::Boolean => StoreKind::Boolean,
            VarType::String => StoreKind::String,
        }
    }
}

/// Which typed array holds a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StoreKind {
    /// Real values.
    Real,
    /// Integer and enumeration values.
    Integer,
    /// Boolean values.
    Boolean,
    /// String values.
    String,
}

impl StoreKind {
    /// Lower-case name for messages (`fmi2GetReal` on a Boolean …).
    pub fn name(self) -> &'static str {
        match self {
            StoreKind::Real => "Real",
            StoreKind::Integer => "Integer",
            StoreKind::Boolean => "Boolean",
            StoreKind::String => "String",
        }
    }
}

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set before initialization.
    Parameter,
    /// Computed from parameters.
    CalculatedParameter,
    /// Set by the master during the simulation.
    Input,
    /// Read by the master.
    Output,
    /// Visible for inspection only.
    Local,
}

impl Causality {
    /// The XML spelling.
    pub fn xml(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialization.
    Fixed,
    /// Changeable between steps (parameters only).
    Tunable,
    /// Changes only at communication points.
    Discrete,
    /// Changes continuously.
    Continuous,
}

impl Variability {
    /// The XML spelling.
    pub fn xml(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI 2.0 initial attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// The start value is the value.
    Exact,
    /// The start value is a guess.
    Approx,
    /// Computed by the FMU; no start value.
    Calculated,
}

impl Initial {
    /// The XML spelling.
    pub fn xml(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// Start values of a group: one per element, or one broadcast to all.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// No start value (calculated variables).
    None,
    /// Real start values.
    Real(&'static [f64]),
    /// Integer (or enumeration) start values.
    Integer(&'static [i32]),
    /// Boolean start values.
    Boolean(&'static [bool]),
    /// String start value.
    String(&'static str),
}

/// One scalar or array variable as declared.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Group {
    /// Name (`q`, `fault.kind`); arrays expand to `q[1]` …
    pub name: &'static str,
    /// Number of elements (1: a scalar without brackets).
    pub len: usize,
    /// Type.
    pub ty: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Initial attribute (None: the FMI default for the combination).
    pub initial: Option<Initial>,
    /// Start values.
    pub start: Start,
    /// Unit (Real only).
    pub unit: Option<&'static str>,
    /// Minimum (Real and Integer).
    pub min: Option<f64>,
    /// Maximum (Real and Integer).
    pub max: Option<f64>,
    /// Description.
    pub description: &'static str,
    /// Inputs this output depends on directly (ModelStructure/Outputs); empty: none.
    pub output_deps: &'static [Dep],
    /// Knowns this unknown depends on at initialization (ModelStructure/InitialUnknowns).
    pub initial_deps: &'static [Dep],
    /// Whether the initialization dependencies are listed (`false`: the unknown may depend
    /// on every known, the attribute is left out).
    pub initial_deps_listed: bool,
    /// The state group whose element k this group's element k is the derivative of (a
    /// state derivative `der(q[k])`, listed in ModelStructure/Derivatives).
    pub derivative_of: Option<GroupId>,
    /// States and inputs a derivative depends on (ModelStructure/Derivatives).
    pub derivative_deps: &'static [Dep],
    /// A continuous state that events may change (`reinit="true"`).
    pub reinit: bool,
    /// An output that co-simulation computes only when it is read ([`crate::Model::on_demand`]),
    /// not at every step: what few masters read and costs a step's share to compute.
    pub on_demand: bool,
}

impl Group {
    const fn base(
        name: &'static str,
        len: usize,
        ty: VarType,
        causality: Causality,
        variability: Variability,
    ) -> Group {
        Group {
            name,
            len,
            ty,
            causality,
            variability,
            initial: None,
            start: Start::None,
            unit: None,
            min: None,
            max: None,
            description: "",
            output_deps: &[],
            initial_deps: &[],
            initial_deps_listed: true,
            derivative_of: None,
            derivative_deps: &[],
            reinit: false,
            on_demand: false,
        }
    }

    /// A fixed Real parameter with start values (one per element or one for all).
    pub const fn real_parameter(name: &'static str, len: usize, start: &'static [f64]) -> Group {
        let mut g = Self::base(
            name,
            len,
            VarType::Real,
            Causality::Parameter,
            Variability::Fixed,
        );
        g.start = Start::Real(start);
        g
    }
    /// A fixed Integer parameter.
    pub const fn integer_parameter(name: &'static str, start: &'static [i32]) -> Group {
        let mut g = Self::base(
            name,
            1,
            VarType::Integer,
            Causality::Parameter,
            Variability::Fixed,
        );
        g.start = Start::Integer(start);
        g
    }

    /// A fixed Boolean parameter.
    pub const fn boolean_parameter(name: &'static str, start: bool) -> Group {
        let mut g = Self::base(
            name,
            1,
            VarType::Boolean,
            Causality::Parameter,
            Variability::Fixed,
        );
        g.start = Start::Boolean(if start { &[true] } else { &[false] });
        g
    }
    /// A fixed String parameter.
    pub const fn string_parameter(name: &'static str, start: &'static str) -> Group {
        let mut g = Self::base(
            name,
            1,
            VarType::String,
            Causality::Parameter,
            Variability::Fixed,
        );
        g.start = Start::String(start);
        g
    }
    /// A fixed enumeration parameter; `start` is the item value (1-based).
    pub const fn enum_parameter(
        name: &'static str,
        ty: &'static EnumType,
        start: &'static [i32],
    ) -> Group {
        let mut g = Self::base(
            name,
            1,
            VarType::Enumeration(ty),
            Causality::Parameter,
            Variability::Fixed,
        );
        g.start = Start::Integer(start);
        g
    }
    /// A continuous Real input with start values.
    pub const fn real_input(name: &'static str, len: usize, start: &'static [f64]) -> Group {
        let mut g = Self::base(
            name,
            len,
            VarType::Real,
            Causality::Input,
            Variability::Continuous,
        );
        g.start = Start::Real(start);
        g
    }
    /// A Real output (initial = calculated).
    pub const fn real_output(name: &'static str, len: usize, variability: Variability) -> Group {
        let mut g = Self::base(name, len, VarType::Real, Causality::Output, variability);
        g.initial = Some(Initial::Calculated);
        g
    }
    /// A discrete Boolean output (initial = calculated).
    pub const fn boolean_output(name: &'static str, len: usize) -> Group {
        let mut g = Self::base(
            name,
            len,
            VarType::Boolean,
            Causality::Output,
            Variability::Discrete,
        );
        g.initial = Some(Initial::Calculated);
        g
    }
    /// A discrete Integer output (initial = calculated).
    pub const fn integer_output(name: &'static str, len: usize) -> Group {
        let mut g = Self::base(
            name,
            len,
            VarType::Integer,
            Causality::Output,
            Variability::Discrete,
        );
        g.initial = Some(Initial::Calculated);
        g
    }
    /// The derivative of the state group `of` (same length), a calculated continuous local:
    /// `der(q[1])` … for `name` = "q"; `deps` are the states and inputs it depends on.
    pub const fn real_derivative(
        name: &'static str,
        len: usize,
        of: GroupId,
        deps: &'static [Dep],
    ) -> Group {
        let mut g = Self::base(
            name,
            len,
            VarType::Real,
            Causality::Local,
            Variability::Continuous,
        );
        g.initial = Some(Initial::Calculated);
        g.derivative_of = Some(of);
        g.derivative_deps = deps;
        g.initial_deps_listed = false;
        g
    }
    /// Marks a continuous state that events change (`reinit="true"`).
    pub const fn reinit(mut self) -> Group {
        self.reinit = true;
        self
    }
    /// Marks an output that co-simulation computes when it is read, not at every step
    /// ([`crate::Model::on_demand`]).
    pub const fn on_demand(mut self) -> Group {
        self.on_demand = true;
        self
    }
    /// Leaves the initialization dependencies unlisted: the unknown may depend on every known.
    pub const fn initial_deps_all(mut self) -> Group {
        self.initial_deps_listed = false;
        self
    }
    /// Sets the unit.
    pub const fn unit(mut self, unit: &'static str) -> Group {
        self.unit = Some(unit);
        self
    }
    /// Sets the admissible range.
    pub const fn range(mut self, min: f64, max: f64) -> Group {
        self.min = Some(min);
        self.max = Some(max);
        self
    }
    /// Sets the minimum.
    pub const fn min(mut self, min: f64) -> Group {
        self.min = Some(min);
        self
    }
    /// Sets the description.
    pub const fn describe(mut self, text: &'static str) -> Group {
        self.description = text;
        self
    }
    /// Declares the initialization dependencies of an unknown.
    pub const fn initial_deps(mut self, deps: &'static [Dep]) -> Group {
        self.initial_deps = deps;
        self
    }
    /// Declares the direct-feedthrough inputs of an output.
    pub const fn output_deps(mut self, deps: &'static [Dep]) -> Group {
        self.output_deps = deps;
        self
    }
    /// Makes a parameter tunable (settable between steps).
    pub const fn tunable(mut self) -> Group {
        self.variability = Variability::Tunable;
        self
    }

    /// Name of element k (0-based): `q[2]`, or `der(q[2])` for a derivative.
    pub fn element_name(&self, k: usize) -> String {
        let plain = if self.len == 1 {
            self.name.to_string()
        } else {
            format!("{}[{}]", self.name, k + 1)
        };
        if self.derivative_of.is_some() {
            format!("der({plain})")
        } else {
            plain
        }
    }

    /// The group's name in tables: `q[1…6]`, `der(q[1…6])`.
    pub fn display_name(&self) -> String {
        let plain = if self.len == 1 {
            self.name.to_string()
        } else {
            format!("{}[1…{}]", self.name, self.len)
        };
        if self.derivative_of.is_some() {
            format!("der({plain})")
        } else {
            plain
        }
    }

    /// Whether the master may set it in the given phase.
    #[inline]
    pub fn settable(&self, phase: Phase) -> bool {
        matches!(
            (self.causality, self.variability, phase),
            (Causality::Input, _, _)
                | (
                    Causality::Parameter,
                    Variability::Fixed,
                    Phase::BeforeInitialization | Phase::Initialization
                )
                | (Causality::Parameter, Variability::Tunable, _)
        )
    }
}

/// Phases that decide what may be set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Instantiated, not yet in initialization mode.
    BeforeInitialization,
    /// Initialization mode.
    Initialization,
    /// Stepping.
    Simulation,
}

/// Declares a model's variable table and a `GroupId` constant per group:
///
/// ```
/// use fmi2_export::{groups, Group};
/// groups! {
///     /// The variables of a toy model.
///     pub VARIABLES;
///     PAYLOAD = Group::real_parameter("payload", 1, &[2.5]).unit("kg");
///     Q = Group::real_input("q", 6, &[0.0]).unit("rad");
/// }
/// assert_eq!(VARIABLES[Q.0].name, "q");
/// ```
#[macro_export]
macro_rules! groups {
    ($(#[$meta:meta])* $vis:vis $table:ident; $($id:ident = $group:expr;)*) => {
        $crate::groups!(@ids 0usize; $($id)*);
        $(#[$meta])*
        $vis static $table: &[$crate::Group] = &[$($group),*];
    };
    (@ids $n:expr; $head:ident $($tail:ident)*) => {
        #[allow(missing_docs)]
        pub const $head: $crate::GroupId = $crate::GroupId($n);
        $crate::groups!(@ids $n + 1usize; $($tail)*);
    };
    (@ids $n:expr;) => {};
}
