//! One source of truth: the committed modelDescription/*.xml are the renderings of the FMUs'
//! variable tables, and an independent reading of the XML finds every name, value reference,
//! causality, variability and start value of the tables.

use fmi2_export::xml::model_description;
use fmi2_export::{Group, Initial, Layout, Model, Start};

fn committed(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../modelDescription")
        .join(format!("{name}.xml"));
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn attr<'a>(line: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = line.find(&key)? + key.len();
    Some(&line[start..start + line[start..].find('"')?])
}

fn check<M: Model>() {
    let xml = committed(M::INFO.name);
    assert!(
        xml == model_description::<M>(),
        "modelDescription/{}.xml is stale: run `cargo run -p fmu-pack -- --xml-only` and commit it",
        M::INFO.name
    );
    assert!(xml.contains(&format!("guid=\"{}\"", M::INFO.guid)));
    let lines: Vec<&str> = xml
        .lines()
        .filter(|l| l.contains("<ScalarVariable "))
        .collect();
    let groups: &[Group] = M::variables();
    let layout = Layout::new(groups);
    assert_eq!(lines.len(), layout.len());
    for (k, line) in lines.iter().enumerate() {
        let vr = k as u32 + 1;
        let slot = layout.slot(vr).unwrap();
        let g = &groups[slot.group.0];
        assert_eq!(attr(line, "valueReference"), Some(vr.to_string().as_str()));
        assert_eq!(
            attr(line, "name"),
            Some(g.element_name(slot.element).as_str())
        );
        assert_eq!(attr(line, "causality"), Some(g.causality.xml()));
        assert_eq!(attr(line, "variability"), Some(g.variability.xml()));
        let start = attr(line, "start");
        let e = slot.element;
        match (g.start, g.initial) {
            (_, Some(Initial::Calculated)) | (Start::None, _) => assert_eq!(start, None, "{line}"),
            (Start::Real(v), _) => assert_eq!(
                start.unwrap().parse::<f64>().unwrap(),
                v[e.min(v.len() - 1)],
                "{line}"
            ),
            (Start::Integer(v), _) => assert_eq!(
                start.unwrap().parse::<i32>().unwrap(),
                v[e.min(v.len() - 1)]
            ),
            (Start::Boolean(v), _) => assert_eq!(start.unwrap() == "true", v[e.min(v.len() - 1)]),
            (Start::String(v), _) => assert_eq!(start.unwrap(), v),
        }
    }
    // Every output is in ModelStructure/Outputs and InitialUnknowns, in index order.
    let outputs: Vec<u32> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| attr(l, "causality") == Some("output"))
        .map(|(k, _)| k as u32 + 1)
        .collect();
    let section = |tag: &str| -> Vec<u32> {
        // A section without entries (the controller's Derivatives) is left out.
        let Some(body) = xml.split(&format!("<{tag}>")).nth(1) else {
            return Vec::new();
        };
        let body = body.split(&format!("</{tag}>")).next().unwrap();
        body.lines()
            .filter_map(|l| attr(l, "index"))
            .map(|i| i.parse().unwrap())
            .collect()
    };
    assert_eq!(section("Outputs"), outputs);
    // InitialUnknowns: the outputs and, for model exchange, the state derivatives (FMI 2.0
    // section 2.2.8), in index order.
    let derivatives: Vec<u32> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| attr(l, "derivative").is_some())
        .map(|(k, _)| k as u32 + 1)
        .collect();
    assert_eq!(section("Derivatives"), derivatives);
    let mut initial = [outputs, derivatives].concat();
    initial.sort_unstable();
    assert_eq!(section("InitialUnknowns"), initial);
}

#[test]
fn plant_model_description_is_the_variable_table() {
    check::<puma_plant::PumaPlant>();
}

#[test]
fn controller_model_description_is_the_variable_table() {
    check::<puma_controller::PumaController>();
}

#[test]
fn readme_variable_tables_are_the_variable_tables() {
    let readme = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../README.md"),
    )
    .unwrap();
    for (name, table) in [
        (
            "PumaPlant",
            fmi2_export::xml::markdown::<puma_plant::PumaPlant>(),
        ),
        (
            "PumaController",
            fmi2_export::xml::markdown::<puma_controller::PumaController>(),
        ),
    ] {
        let begin = format!("<!-- BEGIN {name} variables -->\n");
        let section = readme
            .split(&begin)
            .nth(1)
            .and_then(|s| s.split(&format!("<!-- END {name} variables -->")).next());
        assert_eq!(
            section,
            Some(table.as_str()),
            "fmu/README.md's {name} table is stale: run `cargo run -p fmu-pack -- --xml-only`"
        );
    }
}
