//! `NAME=VALUE` parameter assignments and their resolution against a [`VariableTable`].

use anyhow::{Result, bail};

use crate::table::{Kind, Variable, VariableTable};

/// One `NAME=VALUE` as given on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Assignment {
    /// Variable name: a scalar (`payload`, `Kp[2]`) or an array (`Kp`).
    pub name: String,
    /// Value text: one value, or comma-separated values for an array.
    pub value: String,
}

impl Assignment {
    /// Splits `NAME=VALUE` at the first `=`.
    pub fn parse(text: &str) -> Result<Assignment> {
        let Some((name, value)) = text.split_once('=') else {
            bail!(
                "expected NAME=VALUE, got {text:?} (for example fault.kind=constant or Kp=450,1200,200,120,120,120)"
            );
        };
        let name = name.trim();
        if name.is_empty() {
            bail!("{text:?} has no variable name before '='");
        }
        Ok(Assignment {
            name: name.to_string(),
            value: value.trim().to_string(),
        })
    }
}

/// A typed value for one scalar.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// fmi2Real.
    Real(f64),
    /// fmi2Integer, and the value of an enumeration item.
    Integer(i32),
    /// fmi2Boolean.
    Boolean(bool),
    /// fmi2String.
    String(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x:?}"),
            Value::Integer(x) => write!(f, "{x}"),
            Value::Boolean(x) => write!(f, "{x}"),
            Value::String(x) => write!(f, "{x:?}"),
        }
    }
}

/// One resolved scalar assignment.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The scalar's name.
    pub name: String,
    /// Its value reference.
    pub vr: u32,
    /// The value.
    pub value: Value,
}

fn parse_one(var: &Variable, text: &str, model: &str) -> Result<Value> {
    let name = &var.name;
    Ok(match &var.kind {
        Kind::Real => match text.parse::<f64>() {
            Ok(x) => Value::Real(x),
            Err(_) => bail!("{model}: {name} is a Real; {text:?} is not a number"),
        },
        Kind::Integer => match text.parse::<i32>() {
            Ok(x) => Value::Integer(x),
            Err(_) => bail!("{model}: {name} is an Integer; {text:?} is not a whole number"),
        },
        Kind::Boolean => match text.to_ascii_lowercase().as_str() {
            "true" | "1" => Value::Boolean(true),
            "false" | "0" => Value::Boolean(false),
            _ => bail!("{model}: {name} is a Boolean; use true, false, 1 or 0, not {text:?}"),
        },
        Kind::String => {
            if text.contains('\0') {
                bail!("{model}: {name}: a String value cannot contain NUL");
            }
            Value::String(text.to_string())
        }
        Kind::Unsupported(what) => bail!(
            "{model}: {name} is an FMI 3.0 {what} variable, which this master does not set (it exchanges Float64, Int32, Boolean, String and Enumeration scalars)"
        ),
        Kind::Enumeration { type_name, items } => {
            let type_name = match type_name {
                Some(t) => format!(" (type {t})"),
                None => String::new(),
            };
            if let Some((_, v)) = items.iter().find(|(n, _)| n == text) {
                Value::Integer(*v)
            } else if let Ok(v) = text.parse::<i32>() {
                if !items.iter().any(|(_, x)| *x == v) {
                    bail!(
                        "{model}: {name} = {v} is not an item of {name}{type_name}; use one of {}",
                        list_items(items)
                    );
                }
                Value::Integer(v)
            } else {
                let close: Vec<&str> = items
                    .iter()
                    .filter(|(n, _)| {
                        crate::table::levenshtein(&n.to_lowercase(), &text.to_lowercase()) <= 2
                    })
                    .map(|(n, _)| n.as_str())
                    .collect();
                let hint = if close.is_empty() {
                    String::new()
                } else {
                    format!(" (did you mean {}?)", close.join(" or "))
                };
                bail!(
                    "{model}: {text:?} is not an item of {name}{type_name}{hint}; use one of {} — the item name or its number",
                    list_items(items)
                );
            }
        }
    })
}

fn list_items(items: &[(String, i32)]) -> String {
    items
        .iter()
        .map(|(n, v)| format!("{n} ({v})"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn check_settable(var: &Variable, model: &str) -> Result<()> {
    if let Kind::Unsupported(_) = var.kind {
        return parse_one(var, "", model).map(|_| ());
    }
    if !var.settable() {
        bail!(
            "{model}: {} is {} ({}); only parameters and inputs can be set",
            var.name,
            if var.constant {
                "a constant".to_string()
            } else {
                format!("an {}", var.causality.name())
            },
            var.kind.name()
        );
    }
    Ok(())
}

impl VariableTable {
    /// Resolves one assignment into typed scalar settings: an exact scalar name, or an
    /// array name with one value per element (`Kp=1,2,3,4,5,6`) or one value for all
    /// (`q0=0.5`). Unknown names are rejected with the closest names of this table.
    pub fn resolve(&self, a: &Assignment) -> Result<Vec<Setting>> {
        let model = &self.model;
        if let Some(var) = self.get(&a.name) {
            check_settable(var, model)?;
            if var.kind != Kind::String && a.value.contains(',') {
                bail!(
                    "{model}: {} is a single {} value; {:?} has several",
                    var.name,
                    var.kind.name(),
                    a.value
                );
            }
            return Ok(vec![Setting {
                name: var.name.clone(),
                vr: var.vr,
                value: parse_one(var, &a.value, model)?,
            }]);
        }
        let elems = self.array(&a.name);
        if !elems.is_empty() {
            let parts: Vec<&str> = a.value.split(',').map(str::trim).collect();
            let n = elems.len();
            if parts.len() != n && parts.len() != 1 {
                bail!(
                    "{model}: {} has {n} elements ({}[1] … {}[{n}]); give {n} comma-separated values or one for all, not {}",
                    a.name,
                    a.name,
                    a.name,
                    parts.len()
                );
            }
            return elems
                .iter()
                .enumerate()
                .map(|(k, var)| {
                    check_settable(var, model)?;
                    let text = parts[if parts.len() == 1 { 0 } else { k }];
                    Ok(Setting {
                        name: var.name.clone(),
                        vr: var.vr,
                        value: parse_one(var, text, model)?,
                    })
                })
                .collect();
        }
        let close = self.suggestions(&a.name, 6);
        let hint = if close.is_empty() {
            let all: Vec<String> = self.settable_names().into_iter().map(|(l, _)| l).collect();
            format!("; its parameters and inputs are: {}", all.join(", "))
        } else {
            format!("; did you mean {}?", close.join(", "))
        };
        bail!(
            "{model} has no variable named {:?}{hint} (all variables: modelDescription/{model}.xml)",
            a.name
        )
    }

    /// Resolves a list of assignments in order (a later one overrides an earlier one).
    pub fn resolve_all(&self, list: &[Assignment]) -> Result<Vec<Setting>> {
        let mut out = Vec::new();
        for a in list {
            out.extend(self.resolve(a)?);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn controller() -> VariableTable {
        VariableTable::from_groups("PumaController", puma_controller::variables::VARIABLES)
    }

    fn plant() -> VariableTable {
        VariableTable::from_groups("PumaPlant", puma_plant::variables::VARIABLES)
    }

    #[test]
    fn parses_name_value() {
        let a = Assignment::parse(" Kp = 1,2 ").unwrap();
        assert_eq!((a.name.as_str(), a.value.as_str()), ("Kp", "1,2"));
        assert!(Assignment::parse("Kp").is_err());
        assert!(Assignment::parse("=3").is_err());
    }

    #[test]
    fn arrays_scalars_enums_booleans() {
        let c = controller();
        let s = c
            .resolve(&Assignment::parse("Kp=1,2,3,4,5,6").unwrap())
            .unwrap();
        assert_eq!(s.len(), 6);
        assert_eq!(s[5].name, "Kp[6]");
        assert_eq!(s[5].value, Value::Real(6.0));
        let s = c.resolve(&Assignment::parse("Kp[2]=7").unwrap()).unwrap();
        assert_eq!(s[0].vr, c.get("Kp[2]").unwrap().vr);
        let s = c.resolve(&Assignment::parse("Kd=3").unwrap()).unwrap();
        assert!(s.iter().all(|x| x.value == Value::Real(3.0)));
        let s = c
            .resolve(&Assignment::parse("mode=hybrid").unwrap())
            .unwrap();
        assert_eq!(s[0].value, Value::Integer(3));
        let s = c.resolve(&Assignment::parse("mode=2").unwrap()).unwrap();
        assert_eq!(s[0].value, Value::Integer(2));
        let s = c
            .resolve(&Assignment::parse("anti_windup=false").unwrap())
            .unwrap();
        assert_eq!(s[0].value, Value::Boolean(false));
        let s = c
            .resolve(&Assignment::parse("telemetry=127.0.0.1:9000").unwrap())
            .unwrap();
        assert_eq!(s[0].value, Value::String("127.0.0.1:9000".into()));
        let p = plant();
        let s = p
            .resolve(&Assignment::parse("fault.kind=constant").unwrap())
            .unwrap();
        assert_eq!(s[0].value, Value::Integer(2));
        let s = p
            .resolve(&Assignment::parse("fault.joint=3").unwrap())
            .unwrap();
        assert_eq!(s[0].value, Value::Integer(3));
    }

    #[test]
    fn clear_errors() {
        let c = controller();
        let e = c
            .resolve(&Assignment::parse("Kpp=1").unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"Kpp\"") && e.contains("Kp[1..6]"), "{e}");
        let e = c
            .resolve(&Assignment::parse("mode=hybird").unwrap())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("hybird") && e.contains("did you mean hybrid") && e.contains("pid (1)"),
            "{e}"
        );
        let e = c
            .resolve(&Assignment::parse("mode=9").unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("not an item"), "{e}");
        let e = c
            .resolve(&Assignment::parse("Kp=1,2").unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("6 elements"), "{e}");
        let e = c
            .resolve(&Assignment::parse("tau[1]=1").unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("output"), "{e}");
        let e = c
            .resolve(&Assignment::parse("payload=heavy").unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a number"), "{e}");
        let e = c
            .resolve(&Assignment::parse("payload=1,2").unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("single"), "{e}");
        let e = c
            .resolve(&Assignment::parse("anti_windup=yes").unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("Boolean"), "{e}");
    }
}
