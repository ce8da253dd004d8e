//! `cargo run -p fmu-pack -- [--xml-only | --check | --win64 DIR]`
//!
//! Renders modelDescription/<Model>.xml from each FMU's variable table, and zips
//! target/fmu/<Model>.fmu from the committed XML, the release cdylib of `puma-plant-fmu` or
//! `puma-controller-fmu` (`binaries/linux64/<Model>.so`) and `documentation/index.html`. Build the libraries first
//! (`bash fmu/build.sh` does both). With `--win64 DIR` the archives also carry
//! `binaries/win64/<Model>.dll`, the DLLs of the `x86_64-pc-windows-gnu` build in DIR.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use fmi2_export::Model;
use fmi2_export::xml::{documentation, markdown, model_description};

struct Fmu {
    name: &'static str,
    lib: &'static str,
    dll: &'static str,
    xml: String,
    html: String,
    markdown: String,
}

fn fmus() -> Vec<Fmu> {
    vec![
        Fmu {
            name: puma_plant::PumaPlant::INFO.name,
            lib: "libpuma_plant_fmu.so",
            dll: "puma_plant_fmu.dll",
            xml: model_description::<puma_plant::PumaPlant>(),
            html: documentation::<puma_plant::PumaPlant>(),
            markdown: markdown::<puma_plant::PumaPlant>(),
        },
        Fmu {
            name: puma_controller::PumaController::INFO.name,
            lib: "libpuma_controller_fmu.so",
            dll: "puma_controller_fmu.dll",
            xml: model_description::<puma_controller::PumaController>(),
            html: documentation::<puma_controller::PumaController>(),
            markdown: markdown::<puma_controller::PumaController>(),
        },
    ]
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn zip_fmu(f: &Fmu, release: &Path, win64: Option<&Path>, out: &Path) -> Result<()> {
    let xml_path = root()
        .join("modelDescription")
        .join(format!("{}.xml", f.name));
    let xml =
        fs::read_to_string(&xml_path).with_context(|| format!("reading {}", xml_path.display()))?;
    if xml != f.xml {
        bail!(
            "{} is not the rendering of the variable table; run `cargo run -p fmu-pack -- --xml-only`",
            xml_path.display()
        );
    }
    let lib_path = release.join(f.lib);
    let lib = fs::read(&lib_path).with_context(|| {
        format!(
            "reading {} (run `cargo build --release -p puma-plant-fmu -p puma-controller-fmu` first)",
            lib_path.display()
        )
    })?;
    let dll = match win64 {
        Some(dir) => {
            let p = dir.join(f.dll);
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
    z.start_file("modelDescription.xml", opts)?;
    z.write_all(xml.as_bytes())?;
    z.start_file(format!("binaries/linux64/{}.so", f.name), opts)?;
    z.write_all(&lib)?;
    if let Some(dll) = dll {
        z.start_file(format!("binaries/win64/{}.dll", f.name), opts)?;
        z.write_all(&dll)?;
    }
    z.start_file("documentation/index.html", opts)?;
    z.write_all(f.html.as_bytes())?;
    z.finish()?;
    Ok(())
}

/// Replaces the text between `<!-- BEGIN <name> variables -->` and `<!-- END <name> variables -->`.
pub fn replace_section(text: &str, name: &str, body: &str) -> Result<String> {
    let begin = format!("<!-- BEGIN {name} variables -->");
    let end = format!("<!-- END {name} variables -->");
    let (Some(a), Some(b)) = (text.find(&begin), text.find(&end)) else {
        bail!("README.md has no `{begin}` … `{end}` markers");
    };
    Ok(format!("{}{begin}\n{body}{}", &text[..a], &text[b..]))
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let xml_dir = root().join("modelDescription");
    if args.iter().any(|a| a == "--xml-only") {
        fs::create_dir_all(&xml_dir)?;
        let readme_path = root().join("README.md");
        let mut readme = fs::read_to_string(&readme_path)?;
        for f in fmus() {
            let p = xml_dir.join(format!("{}.xml", f.name));
            fs::write(&p, &f.xml)?;
            println!("wrote {}", p.display());
            readme = replace_section(&readme, f.name, &f.markdown)?;
        }
        fs::write(&readme_path, readme)?;
        println!("updated the variable tables in {}", readme_path.display());
        return Ok(());
    }
    if args.iter().any(|a| a == "--check") {
        for f in fmus() {
            let p = xml_dir.join(format!("{}.xml", f.name));
            if fs::read_to_string(&p).ok().as_deref() != Some(f.xml.as_str()) {
                bail!(
                    "{} is stale; run `cargo run -p fmu-pack -- --xml-only`",
                    p.display()
                );
            }
        }
        println!("modelDescription/*.xml agree with the variable tables");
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
    let out_dir = target.join("fmu");
    fs::create_dir_all(&out_dir)?;
    for f in fmus() {
        let out = out_dir.join(format!("{}.fmu", f.name));
        zip_fmu(&f, &target.join("release"), win64.as_deref(), &out)?;
        let platforms = if win64.is_some() {
            "linux64, win64"
        } else {
            "linux64"
        };
        println!("built {} ({platforms})", out.display());
    }
    Ok(())
}
