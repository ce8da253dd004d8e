//! One source of truth for FMI 3.0 too: the committed modelDescription/fmi3/*.xml (and the
//! terminals) are the renderings of the same variable tables as the FMI 2.0 ones, and an
//! independent reading of the XML finds every variable of the table with its value
//! reference, dimension, causality, variability and start values, and ModelStructure lists
//! exactly the outputs, the state derivatives and the event indicators.

use fmi2_export::{Causality, Group, Initial, Model, Start, VarType};

fn committed(file: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../modelDescription/fmi3")
        .join(file);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn attr<'a>(line: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = line.find(&key)? + key.len();
    Some(&line[start..start + line[start..].find('"')?])
}

/// The value references of the ModelStructure elements of one kind, in order.
fn structure(xml: &str, element: &str) -> Vec<u32> {
    xml.lines()
        .filter(|l| l.trim_start().starts_with(&format!("<{element} ")))
        .map(|l| attr(l, "valueReference").unwrap().parse().unwrap())
        .collect()
}

fn check<M: Model>() {
    let name = M::INFO.name;
    let xml = committed(&format!("{name}.xml"));
    assert!(
        xml == fmi3_export::xml::model_description::<M>(),
        "modelDescription/fmi3/{name}.xml is stale: run `cargo run -p fmu-pack -- --xml-only` and commit it"
    );
    assert!(xml.contains(r#"fmiVersion="3.0""#));
    assert!(xml.contains(&format!(r#"instantiationToken="{}""#, M::INFO.guid)));
    let variables: Vec<&str> = xml
        .lines()
        .filter(|l| {
            l.contains(" valueReference=\"")
                && !l.trim_start().starts_with("<Output")
                && !l.trim_start().starts_with("<ContinuousStateDerivative")
                && !l.trim_start().starts_with("<InitialUnknown")
                && !l.trim_start().starts_with("<EventIndicator")
        })
        .collect();
    let groups: &[Group] = M::variables();
    let indicators = M::INFO.model_exchange.map_or(0, |m| m.event_indicators);
    assert_eq!(
        variables.len(),
        1 + groups.len() + (indicators > 0) as usize
    );
    // time at value reference 0, the one independent variable.
    assert_eq!(attr(variables[0], "name"), Some("time"));
    assert_eq!(attr(variables[0], "valueReference"), Some("0"));
    assert_eq!(xml.matches(r#"causality="independent""#).count(), 1);
    for (k, g) in groups.iter().enumerate() {
        let whole = variables[k + 1];
        // The attributes of the opening tag (a child <Dimension> has a start too).
        let line = &whole[..whole.find('>').unwrap()];
        let vr = (k + 1) as u32;
        assert_eq!(
            attr(line, "valueReference"),
            Some(vr.to_string().as_str()),
            "{line}"
        );
        let want = if g.derivative_of.is_some() {
            format!("der({})", g.name)
        } else {
            g.name.to_string()
        };
        assert_eq!(attr(line, "name"), Some(want.as_str()), "{line}");
        assert_eq!(attr(line, "causality"), Some(g.causality.xml()), "{line}");
        assert_eq!(
            attr(line, "variability"),
            Some(g.variability.xml()),
            "{line}"
        );
        let element = match g.ty {
            VarType::Real => "Float64",
            VarType::Integer => "Int32",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration(_) => "Enumeration",
        };
        assert!(
            line.trim_start().starts_with(&format!("<{element} ")),
            "{line}"
        );
        // Arrays are one variable of their length.
        let dim = format!(r#"<Dimension start="{}"/>"#, g.len);
        assert_eq!(whole.contains(&dim), g.len > 1, "{whole}");
        if let VarType::Enumeration(e) = g.ty {
            assert_eq!(attr(line, "declaredType"), Some(e.name));
            assert!(xml.contains(&format!(r#"<EnumerationType name="{}">"#, e.name)));
            for (i, (item, _)) in e.items.iter().enumerate() {
                assert!(xml.contains(&format!(r#"<Item name="{item}" value="{}""#, i + 1)));
            }
        }
        let start = if g.ty == VarType::String {
            whole
                .split("<Start value=\"")
                .nth(1)
                .map(|s| &s[..s.find('"').unwrap()])
        } else {
            attr(line, "start")
        };
        match (g.start, g.initial) {
            (_, Some(Initial::Calculated)) | (Start::None, _) => assert_eq!(start, None, "{line}"),
            (Start::Real(v), _) => {
                let got: Vec<f64> = start
                    .unwrap()
                    .split(' ')
                    .map(|x| x.parse().unwrap())
                    .collect();
                let want: Vec<f64> = (0..g.len).map(|e| v[e.min(v.len() - 1)]).collect();
                if got.len() == 1 {
                    assert!(want.iter().all(|w| *w == got[0]), "{line}");
                } else {
                    assert_eq!(got, want, "{line}");
                }
            }
            (Start::Integer(v), _) => assert_eq!(start.unwrap().parse::<i32>().unwrap(), v[0]),
            (Start::Boolean(v), _) => assert_eq!(start.unwrap() == "true", v[0]),
            (Start::String(v), _) => assert_eq!(start.unwrap(), v),
        }
        if let Some(of) = g.derivative_of {
            assert_eq!(
                attr(line, "derivative"),
                Some((of.0 + 1).to_string().as_str())
            );
        }
    }
    let outputs: Vec<u32> = groups
        .iter()
        .enumerate()
        .filter(|(_, g)| g.causality == Causality::Output)
        .map(|(k, _)| k as u32 + 1)
        .collect();
    let derivatives: Vec<u32> = groups
        .iter()
        .enumerate()
        .filter(|(_, g)| g.derivative_of.is_some())
        .map(|(k, _)| k as u32 + 1)
        .collect();
    assert_eq!(structure(&xml, "Output"), outputs);
    assert_eq!(structure(&xml, "ContinuousStateDerivative"), derivatives);
    let mut initial = [outputs, derivatives].concat();
    initial.sort_unstable();
    assert_eq!(structure(&xml, "InitialUnknown"), initial);
    if indicators > 0 {
        let vr = groups.len() as u32 + 1;
        assert_eq!(structure(&xml, "EventIndicator"), vec![vr]);
        let line = variables.last().unwrap();
        assert_eq!(attr(line, "name"), Some("event_indicators"));
        assert!(line.contains(&format!(r#"<Dimension start="{indicators}"/>"#)));
    } else {
        assert!(structure(&xml, "EventIndicator").is_empty());
    }
    // The joints terminal: q, qd, tau of this model.
    let terminals = committed(&format!("{name}.terminalsAndIcons.xml"));
    assert_eq!(
        Some(terminals.clone()),
        fmi3_export::xml::terminals_and_icons::<M>(),
        "modelDescription/fmi3/{name}.terminalsAndIcons.xml is stale"
    );
    let members: Vec<&str> = terminals
        .lines()
        .filter_map(|l| attr(l, "variableName"))
        .collect();
    assert_eq!(members, ["q", "qd", "tau"]);
    assert!(terminals.contains(r#"<Terminal name="joints" matchingRule="plug""#));
}

#[test]
fn plant_fmi3_model_description_is_the_variable_table() {
    check::<puma_plant::PumaPlant>();
}

#[test]
fn controller_fmi3_model_description_is_the_variable_table() {
    check::<puma_controller::PumaController>();
}
