//! `cargo run -p fmu-pack -- [--xml-only | --check | --win64 DIR]`
//!
//! Renders modelDescription/<Model>.xml (FMI 2.0) and modelDescription/fmi3/<Model>.xml
//! (FMI 3.0) from each FMU's variable table, and zips from the committed XML, the release
//! cdylib of `puma-plant-fmu` or `puma-controller-fmu` (one binary exports both standards'
//! functions) and the documentation:
//!
//! - target/fmu/<Model>.fmu, FMI 2.0: `binaries/linux64/<Model>.so`,
//!   `documentation/index.html`;
//! - target/fmu/fmi3/<Model>.fmu, FMI 3.0: `binaries/x86_64-linux/<Model>.so`,
//!   `terminalsAndIcons/terminalsAndIcons.xml` (committed as
//!   modelDescription/fmi3/<Model>.terminalsAndIcons.xml), `documentation/index.html`.
//!
//! Build the libraries first (`bash fmu/build.sh` does both). With `--win64 DIR` the
//! archives also carry the DLLs of the `x86_64-pc-windows-gnu` build in DIR
//! (`binaries/win64/<Model>.dll`, FMI 3.0: `binaries/x86_64-windows/<Model>.dll`).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use fmi2_export::Model;
use fmi2_export::xml::{documentation, markdown, model_description};

/// One archive's standard: where its XML is committed, where its binaries go.
#[derive(Clone, Copy)]
struct Standard {
    /// The committed XML's directory under the repository root.
    xml_dir: &'static str,
    /// The archive's directory under target/.
    out_dir: &'static str,
    /// The binaries' platform folders (linux, windows).
    platforms: (&'static str, &'static str),
    label: &'static str,
}

const FMI2: Standard = Standard {
    xml_dir: "modelDescription",
    out_dir: "fmu",
    platforms: ("linux64", "win64"),
    label: "FMI 2.0",
};
const FMI3: Standard = Standard {
    xml_dir: "modelDescription/fmi3",
    out_dir: "fmu/fmi3",
    platforms: ("x86_64-linux", "x86_64-windows"),
    label: "FMI 3.0",
};

/// One archive: an FMU of one standard.
struct Archive {
    standard: Standard,
    name: &'static str,
    lib: &'static str,
    dll: &'static str,
    /// The committed XML files: (path in the archive, path under the standard's XML
    /// directory, the rendering they must equal).
    xml: Vec<(&'static str, String, String)>,
    /// Files generated at packing (path in the archive, content).
    files: Vec<(&'static str, String)>,
    /// The variable table of fmu/README.md (FMI 2.0 only).
    markdown: Option<String>,
}

fn archives_of<M: Model>(lib: &'static str, dll: &'static str) -> [Archive; 2] {
    let name = M::INFO.name;
    let mut fmi3_xml = vec![(
        "modelDescription.xml",
        format!("{name}.xml"),
        fmi3_export::xml::model_description::<M>(),
    )];
    if let Some(t) = fmi3_export::xml::terminals_and_icons::<M>() {
        fmi3_xml.push((
            "terminalsAndIcons/terminalsAndIcons.xml",
            format!("{name}.terminalsAndIcons.xml"),
            t,
        ));
    }
    [
        Archive {
            standard: FMI2,
            name,
            lib,
            dll,
            xml: vec![(
                "modelDescription.xml",
                format!("{name}.xml"),
                model_description::<M>(),
            )],
            files: vec![("documentation/index.html", documentation::<M>())],
            markdown: Some(markdown::<M>()),
        },
        Archive {
            standard: FMI3,
            name,
            lib,
            dll,
            xml: fmi3_xml,
            files: vec![(
                "documentation/index.html",
                fmi3_export::xml::documentation::<M>(),
            )],
            markdown: None,
        },
    ]
}

fn archives() -> Vec<Archive> {
    let mut v = Vec::new();
    v.extend(archives_of::<puma_plant::PumaPlant>(
        "libpuma_plant_fmu.so",
        "puma_plant_fmu.dll",
    ));
    v.extend(archives_of::<puma_controller::PumaController>(
        "libpuma_controller_fmu.so",
        "puma_controller_fmu.dll",
    ));
    v
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn committed_path(a: &Archive, file: &str) -> PathBuf {
    root().join(a.standard.xml_dir).join(file)
}

fn zip_fmu(a: &Archive, release: &Path, win64: Option<&Path>, out: &Path) -> Result<()> {
    let mut xml = Vec::new();
    for (inside, file, rendered) in &a.xml {
        let path = committed_path(a, file);
        let text =
            fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
        if text != *rendered {
            bail!(
                "{} is not the rendering of the variable table; run `cargo run -p fmu-pack -- --xml-only`",
                path.display()
            );
        }
        xml.push((*inside, text));
    }
    let lib_path = release.join(a.lib);
    let lib = fs::read(&lib_path).with_context(|| {
        format!(
            "reading {} (run `cargo build --release -p puma-plant-fmu -p puma-controller-fmu` first)",
            lib_path.display()
        )
    })?;
    let dll = match win64 {
        Some(dir) => {
            let p = dir.join(a.dll);
            Some(fs::read(&p).with_context(|| {
                format!("reading {} (the win64 build of fmu/build.sh)", p.display())
            })?)
        }
        None => None,
    };
    let file = fs::File::create(out).with_context(|| format!("creating {}", out.display()))?;
    let mut z = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let (linux, windows) = a.standard.platforms;
    let (first, rest) = xml.split_first().expect("a modelDescription.xml");
    z.start_file(first.0, opts)?;
    z.write_all(first.1.as_bytes())?;
    z.start_file(format!("binaries/{linux}/{}.so", a.name), opts)?;
    z.write_all(&lib)?;
    if let Some(dll) = dll {
        z.start_file(format!("binaries/{windows}/{}.dll", a.name), opts)?;
        z.write_all(&dll)?;
    }
    for (name, content) in rest
        .iter()
        .map(|(n, c)| (*n, c))
        .chain(a.files.iter().map(|(n, c)| (*n, c)))
    {
        z.start_file(name, opts)?;
        z.write_all(content.as_bytes())?;
    }
    z.finish()?;
    Ok(())
}

/// Replaces the text between `<!-- BEGIN <name> variables -->` and `<!-- END <name> variables -->`.
pub fn replace_section(text: &str, name: &str, body: &str) -> Result<String> {
    let begin = format!("<!-- BEGIN {name} variables -->");
    let end = format!("<!-- END {name} variables -->");
    let (Some(a), Some(b)) = (text.find(&begin), text.find(&end)) else {
        bail!("fmu/README.md has no `{begin}` … `{end}` markers");
    };
    Ok(format!("{}{begin}\n{body}{}", &text[..a], &text[b..]))
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--xml-only") {
        let readme_path = root().join("fmu/README.md");
        let mut readme = fs::read_to_string(&readme_path)?;
        for a in archives() {
            for (_, file, rendered) in &a.xml {
                let p = committed_path(&a, file);
                fs::create_dir_all(p.parent().expect("a directory"))?;
                fs::write(&p, rendered)?;
                println!("wrote {}", p.display());
            }
            if let Some(m) = &a.markdown {
                readme = replace_section(&readme, a.name, m)?;
            }
        }
        fs::write(&readme_path, readme)?;
        println!("updated the variable tables in {}", readme_path.display());
        return Ok(());
    }
    if args.iter().any(|a| a == "--check") {
        for a in archives() {
            for (_, file, rendered) in &a.xml {
                let p = committed_path(&a, file);
                if fs::read_to_string(&p).ok().as_deref() != Some(rendered.as_str()) {
                    bail!(
                        "{} is stale; run `cargo run -p fmu-pack -- --xml-only`",
                        p.display()
                    );
                }
            }
        }
        println!(
            "modelDescription/ (FMI 2.0) and modelDescription/fmi3/ agree with the variable tables"
        );
        return Ok(());
    }
    let win64 = match args.iter().position(|a| a == "--win64") {
        Some(i) => match args.get(i + 1) {
            Some(dir) => Some(PathBuf::from(dir)),
            None => bail!("--win64 needs the directory of the win64 DLLs"),
        },
        None => None,
    };
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"));
    for a in archives() {
        let out_dir = target.join(a.standard.out_dir);
        fs::create_dir_all(&out_dir)?;
        let out = out_dir.join(format!("{}.fmu", a.name));
        zip_fmu(&a, &target.join("release"), win64.as_deref(), &out)?;
        let (linux, windows) = a.standard.platforms;
        let platforms = if win64.is_some() {
            format!("{linux}, {windows}")
        } else {
            linux.to_string()
        };
        println!(
            "built {} ({}: {platforms})",
            out.display(),
            a.standard.label
        );
    }
    Ok(())
}
