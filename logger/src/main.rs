//! `puma-logger`: the Rerun sidecar of PumaPlant.fmu and PumaController.fmu.

use std::net::TcpListener;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use puma_logger::record::{RecordOptions, Recorder, Sinks};
use puma_logger::{import, meshes, serve};

/// The viewer URL `--connect` uses when none is given (a viewer started with `rerun`).
const DEFAULT_VIEWER: &str = "rerun+http://127.0.0.1:9876/proxy";

#[derive(Parser, Debug)]
#[command(
    name = "puma-logger",
    version,
    about = "Rerun sidecar of the PUMA FMUs: records their telemetry as a Rerun recording (.rrd) or streams it to a live viewer",
    long_about = "Rerun sidecar of the PUMA FMUs (PumaPlant.fmu, PumaController.fmu).\n\n\
Start `puma-logger serve --save run.rrd`, then run the FMUs with their String parameter \
`telemetry` set to the sidecar's address (e.g. telemetry=127.0.0.1:9870, or \
127.0.0.1:9870/NAME to name the run). Every FMU instance is one producer; the plant's and \
the controller's data land in one recording on the `sim_time` timeline. Open the file with \
`rerun run.rrd` (the default layout shows the arm in 3D, the joint angles, torques, residual, \
flags, poles and events).\n\n\
`puma-logger import run.csv --save run.rrd` turns a result CSV (puma-fmpy --csv, \
or fmpy's result file of one FMU) into the same recording.",
    after_help = "Examples:\n  \
puma-logger serve --save run.rrd\n  \
.venv/bin/puma-fmpy --plant fault.kind=constant telemetry=127.0.0.1:9870 --controller mode=hybrid telemetry=127.0.0.1:9870\n  \
rerun run.rrd\n\n  \
rerun &   # a live viewer\n  \
puma-logger serve --connect --stay"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Debug)]
struct Output {
    /// Write the recording to this .rrd file (created or replaced).
    #[arg(long, value_name = "FILE.rrd")]
    save: Option<PathBuf>,
    /// Stream to a running Rerun viewer (start one with `rerun`); without URL:
    /// rerun+http://127.0.0.1:9876/proxy.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = DEFAULT_VIEWER)]
    connect: Option<String>,
    /// Name of the recording (default: the run name the first producer sends).
    #[arg(long, value_name = "NAME")]
    run: Option<String>,
    /// Simulation time between two poses of the 3D arm, in seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = 0.02)]
    arm_period: f64,
    /// The PUMA 560 link meshes (link0.stl … link6.stl of roboticstoolbox's rtb-data);
    /// default: rtbdata/meshes/UNIMATE/puma560 in $VIRTUAL_ENV or the checkout's .venv.
    /// Without them the arm is drawn as a stick figure.
    #[arg(long, value_name = "DIR")]
    meshes: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Listen for producers (the FMUs' telemetry) and record what they send.
    ///
    /// Ends when every producer has closed (after the first one connected), unless --stay,
    /// or on SIGINT/SIGTERM; the recording it leaves is complete either way. A producer whose
    /// stream is malformed, truncated or of another protocol version is closed with an error
    /// line on stderr; the others and the recording are not affected.
    Serve {
        /// Address to listen on (loopback; port 0 picks a free port, printed on stderr).
        #[arg(long, value_name = "HOST:PORT", default_value = serve::DEFAULT_ADDR)]
        listen: String,
        /// Keep listening after every producer has closed (until SIGINT/SIGTERM).
        #[arg(long)]
        stay: bool,
        #[command(flatten)]
        output: Output,
    },
    /// Turn a result CSV into a recording.
    ///
    /// Accepted: a result of both FMUs (header `time,plant.q[1],…,controller.tau[1],…`, from
    /// `puma-fmpy --csv` or the Rust master) or a result of one FMU with plain
    /// variable names (`fmpy simulate PumaPlant.fmu --output-file x.csv`: `"time","q[1]",…`,
    /// Booleans as True/False). Unprefixed columns go to the FMU that has them as outputs,
    /// or to the one --model names.
    Import {
        /// The CSV file.
        csv: PathBuf,
        /// The FMU that wrote the file (its columns are that FMU's variables, unprefixed):
        /// plant or controller. Without it, unprefixed columns are matched by output name.
        #[arg(long, value_name = "plant|controller")]
        model: Option<import::Model>,
        #[command(flatten)]
        output: Output,
    },
}

fn recorder(o: &Output) -> Result<Arc<Recorder>> {
    if o.save.is_none() && o.connect.is_none() {
        bail!("nowhere to record: give --save FILE.rrd, --connect [URL], or both (see --help)");
    }
    if !(o.arm_period > 0.0 && o.arm_period.is_finite()) {
        bail!(
            "--arm-period must be a positive number of seconds, got {}",
            o.arm_period
        );
    }
    let sinks = Sinks {
        save: o.save.clone(),
        connect: o.connect.clone(),
    };
    let opts = RecordOptions {
        arm_period: o.arm_period,
        ..RecordOptions::default()
    };
    let hint = match (&o.save, &o.connect) {
        (Some(p), None) => format!(
            "cannot start the recording (can {} be created?)",
            p.display()
        ),
        (None, _) => "cannot start the recording (is the --connect URL right?)".to_string(),
        (Some(p), Some(_)) => format!(
            "cannot start the recording (can {} be created? is the --connect URL right?)",
            p.display()
        ),
    };
    let meshes = match &o.meshes {
        Some(dir) => Some(meshes::load(dir).context("--meshes")?),
        None => match meshes::find_dir().map(|d| meshes::load(&d)) {
            Some(Ok(m)) => Some(m),
            Some(Err(e)) => {
                eprintln!("puma-logger: the arm is a stick figure: {e}");
                None
            }
            None => {
                eprintln!(
                    "puma-logger: the arm is a stick figure: no PUMA 560 meshes ({} of roboticstoolbox's rtb-data) in $VIRTUAL_ENV or .venv; give --meshes DIR",
                    meshes::RTB_DATA_SUBDIR
                );
                None
            }
        },
    };
    let mut r = Recorder::new(&sinks, o.run.as_deref(), opts).context(hint)?;
    if let Some(m) = meshes {
        r = r.with_meshes(m);
    }
    Ok(Arc::new(r))
}

fn close(r: Arc<Recorder>) -> Result<()> {
    let r = Arc::try_unwrap(r)
        .map_err(|_| anyhow::anyhow!("internal: the recording is still in use"))?;
    r.close().context("the recording could not be completed")
}

fn where_to(o: &Output) -> String {
    let mut parts = Vec::new();
    if let Some(p) = &o.save {
        parts.push(p.display().to_string());
    }
    if let Some(u) = &o.connect {
        parts.push(format!("viewer {u}"));
    }
    parts.join(" and ")
}

fn main() -> std::process::ExitCode {
    match run(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // The whole chain of causes on one line, without a backtrace.
            eprintln!("puma-logger: error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Serve {
            listen,
            stay,
            output,
        } => {
            let rec = recorder(&output)?;
            let listener = TcpListener::bind(&listen).with_context(|| {
                format!("cannot listen on {listen}: is another puma-logger running there? choose another with --listen HOST:PORT (port 0 picks a free one)")
            })?;
            let addr = listener.local_addr().context("reading the bound address")?;
            let stop = Arc::new(AtomicBool::new(false));
            {
                let stop = stop.clone();
                let signals = AtomicUsize::new(0);
                ctrlc::set_handler(move || {
                    if signals.fetch_add(1, Ordering::AcqRel) > 0 {
                        eprintln!("puma-logger: second signal, exiting now (the recording may be incomplete)");
                        std::process::exit(130);
                    }
                    eprintln!("puma-logger: signal received, closing the recording");
                    stop.store(true, Ordering::Release);
                })
                .context("cannot install the SIGINT/SIGTERM handler")?;
            }
            eprintln!(
                "puma-logger: listening on {addr}, recording to {}{}",
                where_to(&output),
                if stay { " (until SIGINT/SIGTERM)" } else { "" }
            );
            let summary =
                serve::serve(listener, rec.clone(), stop, stay).context("the server failed")?;
            close(rec)?;
            eprintln!(
                "puma-logger: done: {} producers, {} frames, {} connections with errors; recorded to {}",
                summary.connections,
                summary.frames,
                summary.failed,
                where_to(&output)
            );
            Ok(())
        }
        Command::Import { csv, model, output } => {
            let rec = recorder(&output)?;
            let n = import::import_csv(&csv, &rec, output.run.as_deref(), model)
                .with_context(|| format!("cannot import {}", csv.display()))?;
            close(rec)?;
            eprintln!(
                "puma-logger: imported {} rows of {} producers from {} to {}",
                n.rows,
                n.producers,
                csv.display(),
                where_to(&output)
            );
            Ok(())
        }
    }
}
