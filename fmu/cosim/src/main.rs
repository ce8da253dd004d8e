//! `puma-cosim`: run PumaPlant.fmu and PumaController.fmu in closed loop (`fmu`), or the
//! same scenario on the linked Rust models (`native`). See `puma-cosim --help`.

use std::io::Write;
#[cfg(feature = "fmi")]
use std::path::{Path, PathBuf};
#[cfg(feature = "fmi")]
use std::time::Instant;

use anyhow::{Context, Result, bail};
use puma_cosim::batch;
use puma_cosim::{Assignment, Experiment};
#[cfg(feature = "fmi")]
use puma_cosim::{
    Column,
    batch::Backend,
    fmu::{Fmu, Master},
    native::Native,
    output::{CsvWriter, Summary},
    wiring::Wiring,
};

const USAGE: &str = "\
puma-cosim — closed loop of the PUMA 560 plant and controller

USAGE:
    puma-cosim fmu [--plant FILE] [--controller FILE] [OPTIONS]
    puma-cosim native [OPTIONS]
    puma-cosim batch [--native | --plant FILE --controller FILE [--wiring FILE]]
                                                                   < runs.jsonl > results.jsonl
    puma-cosim metrics                                             < header + rows
    puma-cosim reference --t-end T --step H [traj.NAME=VALUE ...]  > rows
    puma-cosim hold --time T --payload KG [traj.NAME=VALUE ...]    > JSON tau

MODES:
    fmu       co-simulation of the two FMI 2.0 FMUs through the `fmi` crate
    native    the same scenario on the linked Rust models (no FMUs)
    batch     measured runs, one JSON object per line in and out (the campaign's runner;
              the format is in the puma_cosim::batch docs)
    metrics   the metrics of a run recorded elsewhere (the study's fmpy runs)
    reference the bench's reference trajectory at every communication point: rows of 19
              little-endian f64 (t, q[1..6], qd[1..6], qdd[1..6]), for the fmpy master
    hold      the torque that tracks the bench's reference at time T (inverse dynamics of
              the plant's model with the payload): the centre of a stuck-value search

OPTIONS:
    --plant FILE              PumaPlant.fmu (default target/fmu/PumaPlant.fmu)
    --controller FILE         PumaController.fmu (default target/fmu/PumaController.fmu), or
                              any FMI 2.0 co-simulation controller with --wiring
    --wiring FILE             how the controller is connected (JSON, see the puma_cosim::wiring
                              docs; pumaftc writes it from a [wiring] table); default:
                              PumaController's q, qd <- plant q, qd; plant tau <- tau
    --t-end SECONDS           stop time (default 6)
    --step SECONDS            communication step (default 0.001)
    --set-plant NAME=VALUE ...
    --set-controller NAME=VALUE ...
    --set-reference traj.NAME=VALUE ...
                              the bench's reference trajectory (the paper's by default; given
                              to PumaController's traj.*, to a wired controller's reference
                              inputs)
                              parameters by variable name; may be repeated. Enumerations
                              take the item name or its number (mode=hybrid,
                              fault.kind=constant); arrays by element (Kp[2]=1200) or whole
                              (Kp=450,1200,200,120,120,120, or one value for all)
    --csv FILE                write every communication point (t = 0 … t_end) to FILE
                              ('-': standard output)
    -h, --help                this text

`fmu`, `native` and `batch` need the build's default feature `fmi` (`cargo build --release -p
puma-cosim`); the main job's build leaves it out (`--no-default-features`: `metrics`,
`reference` and `hold` only). Build the FMUs with `bash fmu/build.sh`. The variables are listed in
modelDescription/PumaPlant.xml and modelDescription/PumaController.xml.

EXAMPLE (the paper's fault case 1 with the tuned hybrid controller):
    puma-cosim fmu --set-plant fault.kind=constant --set-controller mode=hybrid --csv run.csv
";

#[cfg(feature = "fmi")]
#[derive(Debug)]
enum Mode {
    Fmu,
    Native,
}

#[cfg(feature = "fmi")]
#[derive(Debug)]
struct Args {
    mode: Mode,
    plant: PathBuf,
    controller: PathBuf,
    t_end: f64,
    step: f64,
    set_plant: Vec<Assignment>,
    set_controller: Vec<Assignment>,
    set_reference: Vec<Assignment>,
    csv: Option<PathBuf>,
    wiring: Option<PathBuf>,
}

fn number(flag: &str, text: Option<String>) -> Result<f64> {
    let text = text.with_context(|| format!("{flag} needs a value in seconds"))?;
    text.parse()
        .with_context(|| format!("{flag} {text:?} is not a number"))
}

#[cfg(feature = "fmi")]
fn parse_args(raw: Vec<String>) -> Result<Option<Args>> {
    // `--flag=value` is the same as `--flag value`.
    let mut items: Vec<String> = Vec::new();
    for a in raw {
        match a.split_once('=') {
            Some((flag, value)) if flag.starts_with("--") => {
                items.push(flag.to_string());
                items.push(value.to_string());
            }
            _ => items.push(a),
        }
    }
    let mut it = items.into_iter().peekable();
    let mode = match it.next().as_deref() {
        None | Some("-h" | "--help" | "help") => return Ok(None),
        Some("fmu") => Mode::Fmu,
        Some("native") => Mode::Native,
        Some(other) => bail!(
            "unknown mode {other:?}: use `puma-cosim fmu` or `puma-cosim native` (see --help)"
        ),
    };
    let mut args = Args {
        mode,
        plant: PathBuf::from("target/fmu/PumaPlant.fmu"),
        controller: PathBuf::from("target/fmu/PumaController.fmu"),
        t_end: 6.0,
        step: 1e-3,
        set_plant: Vec::new(),
        set_controller: Vec::new(),
        set_reference: Vec::new(),
        csv: None,
        wiring: None,
    };
    while let Some(flag) = it.next() {
        match flag.as_str() {
            "-h" | "--help" => return Ok(None),
            "--plant" | "--controller" | "--csv" | "--wiring" => {
                let v = it
                    .next()
                    .with_context(|| format!("{flag} needs a file name"))?;
                let p = PathBuf::from(v);
                match flag.as_str() {
                    "--plant" => args.plant = p,
                    "--controller" => args.controller = p,
                    "--wiring" => args.wiring = Some(p),
                    _ => args.csv = Some(p),
                }
            }
            "--t-end" => args.t_end = number("--t-end", it.next())?,
            "--step" => args.step = number("--step", it.next())?,
            "--set-plant" | "--set-controller" | "--set-reference" => {
                let mut got = 0;
                while let Some(v) = it.next_if(|v| !v.starts_with("--")) {
                    let a = Assignment::parse(&v).with_context(|| format!("in {flag}"))?;
                    match flag.as_str() {
                        "--set-plant" => args.set_plant.push(a),
                        "--set-controller" => args.set_controller.push(a),
                        _ => args.set_reference.push(a),
                    }
                    got += 1;
                }
                if got == 0 {
                    bail!("{flag} needs at least one NAME=VALUE");
                }
            }
            other => bail!(
                "unknown option {other:?}; the options are --plant, --controller, --wiring, --t-end, --step, --set-plant, --set-controller, --set-reference, --csv (see --help)"
            ),
        }
    }
    if matches!(args.mode, Mode::Native) {
        // --plant/--controller are accepted but meaningless without FMUs: say so.
        let default_plant = PathBuf::from("target/fmu/PumaPlant.fmu");
        let default_controller = PathBuf::from("target/fmu/PumaController.fmu");
        if args.plant != default_plant
            || args.controller != default_controller
            || args.wiring.is_some()
        {
            bail!(
                "--plant, --controller and --wiring are for `puma-cosim fmu`; `native` runs the linked models"
            );
        }
    }
    Ok(Some(args))
}

#[cfg(feature = "fmi")]
enum Runner {
    Fmu(Box<Master>),
    Native(Box<Native>),
}

#[cfg(feature = "fmi")]
fn run(args: Args) -> Result<()> {
    let exp = Experiment::new(args.t_end, args.step)?;
    let started = Instant::now();
    let runner = match args.mode {
        Mode::Fmu => Runner::Fmu(Box::new(load(
            &args.plant,
            &args.controller,
            args.wiring.as_deref(),
        )?)),
        Mode::Native => Runner::Native(Box::new(Native::new())),
    };
    let (label, columns): (&str, &[Column]) = match &runner {
        Runner::Fmu(m) => ("fmu", m.columns()),
        Runner::Native(n) => ("native", n.columns()),
    };
    let mut csv = match &args.csv {
        Some(p) => Some(CsvWriter::create(p, columns)?),
        None => None,
    };
    let mut summary = Summary::new(columns);
    let observe = |row: &[f64]| -> Result<()> {
        summary.push(row);
        if let Some(w) = csv.as_mut() {
            w.write(row)?;
        }
        Ok(())
    };
    match &runner {
        Runner::Fmu(m) => m.run_with(
            &exp,
            &args.set_reference,
            &args.set_plant,
            &args.set_controller,
            observe,
        )?,
        Runner::Native(n) => {
            // PumaController carries the bench's reference as its traj.* parameters.
            let mut c = args.set_reference.clone();
            c.extend_from_slice(&args.set_controller);
            n.run(&exp, &args.set_plant, &c, observe)?
        }
    }
    let rows = match csv {
        Some(w) => Some(w.finish()?),
        None => None,
    };
    let wall = started.elapsed().as_secs_f64();
    let mut report = format!(
        "puma-cosim {label}: {} steps of {} s in {wall:.3} s\n{}",
        exp.steps(),
        exp.step(),
        summary.report()
    );
    if let (Some(p), Some(n)) = (&args.csv, rows) {
        report.push_str(&format!(
            "\nCSV: {} ({n} rows, {} columns)",
            p.display(),
            columns.len()
        ));
    }
    if args.csv.as_deref() == Some(std::path::Path::new("-")) {
        eprintln!("{report}");
    } else {
        println!("{report}");
    }
    Ok(())
}

/// `puma-cosim metrics`: a header and binary rows in, one JSON line out.
fn run_metrics(rest: &[String]) -> Result<()> {
    if let Some(extra) = rest.first() {
        bail!("`puma-cosim metrics` takes no options, got {extra:?}");
    }
    let m = batch::metrics_of(std::io::stdin().lock())?;
    writeln!(std::io::stdout().lock(), "{m}")?;
    Ok(())
}

/// `puma-cosim batch`: JSON lines on standard input and output.
#[cfg(feature = "fmi")]
fn run_batch(rest: &[String]) -> Result<()> {
    let stdin = std::io::stdin().lock();
    let stdout = std::io::stdout().lock();
    let mut native = false;
    let mut wiring: Option<PathBuf> = None;
    let mut plant = PathBuf::from("target/fmu/PumaPlant.fmu");
    let mut controller = PathBuf::from("target/fmu/PumaController.fmu");
    let mut it = rest.iter();
    while let Some(flag) = it.next() {
        match flag.as_str() {
            "--native" => native = true,
            "--plant" | "--controller" | "--wiring" => {
                let v = it
                    .next()
                    .with_context(|| format!("{flag} needs a file name"))?;
                match flag.as_str() {
                    "--plant" => plant = PathBuf::from(v),
                    "--controller" => controller = PathBuf::from(v),
                    _ => wiring = Some(PathBuf::from(v)),
                }
            }
            other => bail!(
                "unknown option {other:?} of `puma-cosim batch`; the options are --native, --plant FILE, --controller FILE, --wiring FILE"
            ),
        }
    }
    let backend = if native {
        Backend::Native(Box::new(Native::new()))
    } else {
        Backend::Fmu(Box::new(load(&plant, &controller, wiring.as_deref())?))
    };
    batch::serve(&backend, stdin, stdout)?;
    Ok(())
}

#[cfg(feature = "fmi")]
/// Loads both FMUs, coupled by the wiring file if one is given.
fn load(plant: &Path, controller: &Path, wiring: Option<&Path>) -> Result<Master> {
    match wiring {
        None => Master::load(plant, controller),
        Some(w) => {
            let wiring = Wiring::load(w)?;
            let plant = Fmu::load(plant).context("loading the plant FMU (--plant)")?;
            let controller =
                Fmu::load(controller).context("loading the controller FMU (--controller)")?;
            Master::wired(plant, controller, &wiring)
        }
    }
}

/// `puma-cosim reference`: the bench's reference at every point of the grid, binary rows.
fn run_reference(rest: &[String]) -> Result<()> {
    let (mut t_end, mut step) = (6.0, 1e-3);
    let mut settings = Vec::new();
    let mut it = rest.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--t-end" => t_end = number("--t-end", it.next().cloned())?,
            "--step" => step = number("--step", it.next().cloned())?,
            other => settings.push(Assignment::parse(other).context("in `puma-cosim reference`")?),
        }
    }
    let exp = Experiment::new(t_end, step)?;
    let reference = puma_cosim::reference::Reference::from_settings(&settings)?;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for k in 0..=exp.steps() {
        let t = exp.time(k);
        let sp = reference.at(t);
        out.write_all(&t.to_le_bytes())?;
        for v in [sp.q, sp.qd, sp.qdd] {
            for x in v.iter() {
                out.write_all(&x.to_le_bytes())?;
            }
        }
    }
    out.flush()?;
    Ok(())
}

/// `puma-cosim hold`: τ = RNEA(q_ref(T), q̇_ref(T), q̈_ref(T)) of the plant's model with the
/// payload, as JSON.
fn run_hold(rest: &[String]) -> Result<()> {
    let (mut time, mut payload) = (None, 2.5);
    let mut settings = Vec::new();
    let mut it = rest.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--time" => time = Some(number("--time", it.next().cloned())?),
            "--payload" => payload = number("--payload", it.next().cloned())?,
            other => settings.push(Assignment::parse(other).context("in `puma-cosim hold`")?),
        }
    }
    let time = time.context("`puma-cosim hold` needs --time SECONDS")?;
    let reference = puma_cosim::reference::Reference::from_settings(&settings)?;
    let model = puma::Model::puma560()
        .with_payload(payload)
        .map_err(|e| anyhow::anyhow!("--payload: {e}"))?;
    let mut data = puma::Data::new(&model);
    let sp = reference.at(time);
    let tau = puma::dynamics::rnea(&model, &mut data, &sp.q, &sp.qd, &sp.qdd);
    println!("{}", serde_json::json!({"tau": tau.as_slice()}));
    Ok(())
}

fn main() {
    let raw: Vec<String> = std::env::args().skip(1).collect();
    if raw.first().map(String::as_str) == Some("hold") {
        if let Err(e) = run_hold(&raw[1..]) {
            eprintln!("error: {e:#}");
            std::process::exit(1);
        }
        return;
    }
    if raw.first().map(String::as_str) == Some("reference") {
        if let Err(e) = run_reference(&raw[1..]) {
            eprintln!("error: {e:#}");
            std::process::exit(1);
        }
        return;
    }
    if raw.first().map(String::as_str) == Some("metrics") {
        if let Err(e) = run_metrics(&raw[1..]) {
            eprintln!("error: {e:#}");
            std::process::exit(1);
        }
        return;
    }
    let result = runs(raw);
    if let Err(e) = result {
        eprintln!("error: {e}");
        for cause in e.chain().skip(1) {
            eprintln!("  caused by: {cause}");
        }
        std::process::exit(1);
    }
}

/// The closed-loop runs: `fmu`, `native`, `batch`.
#[cfg(feature = "fmi")]
fn runs(raw: Vec<String>) -> Result<()> {
    if raw.first().map(String::as_str) == Some("batch") {
        return run_batch(&raw[1..]).map_err(|e| anyhow::anyhow!("{e:#}"));
    }
    match parse_args(raw)? {
        None => {
            print!("{USAGE}");
            Ok(())
        }
        Some(a) => run(a),
    }
}

/// Without the feature `fmi` there are no runs: say how to build them.
#[cfg(not(feature = "fmi"))]
fn runs(raw: Vec<String>) -> Result<()> {
    match raw.first().map(String::as_str) {
        None | Some("-h" | "--help" | "help") => {
            print!("{USAGE}");
            Ok(())
        }
        Some(mode @ ("fmu" | "native" | "batch")) => bail!(
            "`puma-cosim {mode}` is not in this build (built without its default feature `fmi`, as the main job builds it): `cargo build --release -p puma-cosim` builds the whole master"
        ),
        Some(other) => bail!("unknown mode {other:?} (see --help)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The main job's build (no feature `fmi`) refuses the runs, saying how to build them.
    #[cfg(not(feature = "fmi"))]
    #[test]
    fn without_the_master_every_run_says_how_to_build_it() {
        for mode in ["fmu", "native", "batch"] {
            let e = runs(vec![mode.to_string(), "--t-end".into(), "1".into()]).unwrap_err();
            let text = e.to_string();
            assert!(
                text.contains(&format!("`puma-cosim {mode}` is not in this build"))
                    && text.contains("`cargo build --release -p puma-cosim`"),
                "{text}"
            );
        }
        assert!(runs(vec!["--help".into()]).is_ok());
        assert!(runs(vec!["fmi".into()]).is_err());
    }

    /// With the feature `fmi` an unknown mode names the modes.
    #[cfg(feature = "fmi")]
    #[test]
    fn an_unknown_mode_names_the_modes() {
        let e = runs(vec!["fmi".into()]).unwrap_err().to_string();
        assert!(
            e.contains("use `puma-cosim fmu` or `puma-cosim native`"),
            "{e}"
        );
    }
}
