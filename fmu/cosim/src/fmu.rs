//! The co-simulation master on the `fmi` crate: [`Fmu`] (an imported archive and its
//! variable table), [`Slave`] (one co-simulation instance, every call checked) and
//! [`Master`] (plant + controller, coupled and stepped).
//!
//! An archive is FMI 2.0 or FMI 3.0 (the controller; the plant is PumaPlant.fmu, FMI 2.0):
//! [`Fmu`] and [`Slave`] hold either standard's import and instance and give the master one
//! set of calls — parameters, initialization, Real values by value reference, the step,
//! termination, the outputs of a row. FMI 3.0 instances run in step mode (no event mode, no
//! early return), their Float64 are the master's Reals, Int32 its Integers, Enumerations go
//! through fmi3Get/SetInt64; the `fmi` crate (0.8) gives them no FMU-state calls, so
//! [`Fmu::has_states`] is false and a shared prefix runs such a controller whole. The
//! crate's FMI 3.0 schema is not used for the variables (it refuses a Float64's `unit` and
//! drops Enumerations): the master reads the archive's XML itself.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, FmuState, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{Fmi3Error, Fmi3Model, Fmi3Res};
use fmi::schema::traits::FmiModelDescription;
use fmi::traits::{FmiImport, FmiStatus};

use puma::Vec6;
use puma::metrics::{Criterion, FaultWindow};

use crate::assign::{Assignment, Setting, Value};
use crate::experiment::Experiment;
use crate::measure::{Loop, RunInputs};
use crate::messages;
use crate::output::{Column, ColumnKind};
use crate::points::{FaultParameters, Measured, Meter, Point};
use crate::reference::{Reference, Residual};
use crate::table::{Causality, Fmi3Interface, Kind, VariableTable};
use crate::wiring::{Coupling, ReferenceSignal, Source, Wiring};
use crate::{BUILD_HINT, CONTROLLER, PLANT};

/// The `fmi` crate's import of one standard.
enum Import {
    V2(Fmi2Import),
    V3(Fmi3Import),
}

/// An imported FMU: the extracted archive (kept until drop) and its variables.
pub struct Fmu {
    path: PathBuf,
    import: Import,
    table: VariableTable,
    /// Value references of the Enumeration variables (FMI 3.0: exchanged as Int64), sorted.
    enumerations: Vec<u32>,
    /// The FMU's shared library, opened once for the archive's lifetime: the `fmi` crate
    /// opens it at every instantiation and closes it with the instance, and without this
    /// handle each run would load it anew (mapping, relocations, initializers: most of a
    /// run's start in the campaign's batches).
    _library: Option<libloading::Library>,
}

/// Opens the archive's shared library for this platform (None if it has none: the
/// instantiation reports that).
fn keep_loaded(dir: &Path, platform: &str, identifier: &str) -> Option<libloading::Library> {
    let lib = dir
        .join("binaries")
        .join(platform)
        .join(format!("{identifier}{}", std::env::consts::DLL_SUFFIX));
    // SAFETY: the library is the FMU's own, which the instantiation loads anyway; it runs
    // no code of ours and is only kept open (the instances take their own handles).
    unsafe { libloading::Library::new(lib) }.ok()
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Fmu({}, FMI {}, {})",
            self.table.model,
            self.fmi_version(),
            self.path.display()
        )
    }
}

/// Extracts what an import of the archive needs into a new temporary folder: its
/// modelDescription.xml (returned), the binaries of this platform (`binaries/<platform>/`)
/// and its resources. Other platforms' binaries, documentation and sources stay packed: a
/// batch loads both FMUs, and inflating the win64 DLLs was most of its start.
fn extract(path: &Path, platform: &str) -> Result<(tempfile::TempDir, String)> {
    let file = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut archive = zip::ZipArchive::new(file)
        .with_context(|| format!("{} is not a zip archive", path.display()))?;
    let dir = tempfile::Builder::new()
        .prefix("fmi-rs")
        .tempdir()
        .context("creating a temporary directory for the FMU")?;
    let binaries = format!("binaries/{platform}/");
    for i in 0..archive.len() {
        let mut entry = archive
            .by_index(i)
            .with_context(|| format!("reading {}", path.display()))?;
        // enclosed_name: no absolute paths, no `..` out of the folder.
        let Some(name) = entry.enclosed_name() else {
            continue;
        };
        let text = name.to_string_lossy().replace('\\', "/");
        if !(text == "modelDescription.xml"
            || text.starts_with(&binaries)
            || text.starts_with("resources/"))
        {
            continue;
        }
        let out = dir.path().join(&name);
        if entry.is_dir() {
            std::fs::create_dir_all(&out)?;
            continue;
        }
        if let Some(parent) = out.parent() {
            std::fs::create_dir_all(parent)?;
        }
        let mut file = std::fs::File::create(&out)
            .with_context(|| format!("extracting {text} of {}", path.display()))?;
        std::io::copy(&mut entry, &mut file)
            .with_context(|| format!("extracting {text} of {}", path.display()))?;
    }
    let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml"))
        .with_context(|| format!("reading modelDescription.xml of {}", path.display()))?;
    Ok((dir, xml))
}

impl Fmu {
    /// Extracts and parses an FMI 2.0 or FMI 3.0 co-simulation FMU.
    pub fn load(path: impl AsRef<Path>) -> Result<Fmu> {
        messages::install();
        let path = path.as_ref();
        if !path.is_file() {
            bail!(
                "the FMU {} does not exist; {BUILD_HINT}, or give the right path",
                path.display()
            );
        }
        let peek = fmi::import::peek_descr_path(path).with_context(|| {
            format!(
                "reading the modelDescription.xml of {} (is it a .fmu archive? rebuild with `bash fmu/build.sh`)",
                path.display()
            )
        })?;
        let version = peek.version_string().to_string();
        if version.starts_with("3.") {
            return Fmu::load3(path);
        }
        if !version.starts_with("2.") {
            bail!(
                "{} is an FMI {version} FMU; this master runs FMI 2.0 and FMI 3.0 co-simulation FMUs",
                path.display()
            );
        }
        // FMI 2.0's platform folders: linux64, win64, darwin64.
        let platform = format!(
            "{}{}",
            match std::env::consts::OS {
                "windows" => "win",
                "macos" => "darwin",
                os => os,
            },
            usize::BITS
        );
        let (dir, xml) = extract(path, &platform)?;
        let import = <Fmi2Import as FmiImport>::new(dir, &xml).with_context(|| {
            format!(
                "importing {} as an FMI 2.0 FMU (is it a .fmu archive? rebuild with `bash fmu/build.sh`)",
                path.display()
            )
        })?;
        let desc = import.model_description();
        if desc.co_simulation.is_none() {
            bail!(
                "{} ({}) has no CoSimulation interface; this master runs FMI 2.0 and FMI 3.0 co-simulation FMUs",
                path.display(),
                desc.model_name
            );
        }
        let table = VariableTable::from_model_description(desc, &xml)
            .with_context(|| format!("reading the variables of {}", path.display()))?;
        let library = desc
            .co_simulation
            .as_ref()
            .and_then(|cs| keep_loaded(import.archive_path(), &platform, &cs.model_identifier));
        Ok(Fmu {
            path: path.to_path_buf(),
            import: Import::V2(import),
            table,
            enumerations: Vec::new(),
            _library: library,
        })
    }

    /// An FMI 3.0 archive: extracted here, its variables read from its own XML
    /// ([`VariableTable::from_fmi3_xml`]), the `fmi` crate's import given only what it needs
    /// to instantiate ([`Fmi3Interface::minimal_xml`]: its 0.8 schema refuses valid model
    /// descriptions, e.g. a Float64 with a `unit`, and drops Enumerations).
    fn load3(path: &Path) -> Result<Fmu> {
        let platform = format!(
            "{}-{}",
            std::env::consts::ARCH,
            match std::env::consts::OS {
                "macos" => "darwin",
                os => os,
            }
        );
        let (dir, xml) = extract(path, &platform)?;
        let interface = Fmi3Interface::read(&xml)
            .with_context(|| format!("reading the model description of {}", path.display()))?;
        if interface.co_simulation.is_none() {
            bail!(
                "{} ({}) is an FMI 3.0 FMU without a CoSimulation interface; this master runs FMI 2.0 and FMI 3.0 co-simulation FMUs",
                path.display(),
                interface.model
            );
        }
        let table = VariableTable::from_fmi3_xml(&xml)
            .with_context(|| format!("reading the variables of {}", path.display()))?;
        let import = <Fmi3Import as FmiImport>::new(dir, &interface.minimal_xml())
            .with_context(|| format!("importing {} as an FMI 3.0 FMU", path.display()))?;
        let mut enumerations: Vec<u32> = table
            .vars
            .iter()
            .filter(|v| {
                matches!(
                    v.kind,
                    Kind::Enumeration {
                        type_name: Some(_),
                        ..
                    }
                )
            })
            .map(|v| v.vr)
            .collect();
        enumerations.sort_unstable();
        let library = interface
            .co_simulation
            .as_ref()
            .and_then(|id| keep_loaded(import.archive_path(), &platform, id));
        Ok(Fmu {
            path: path.to_path_buf(),
            import: Import::V3(import),
            table,
            enumerations,
            _library: library,
        })
    }

    /// The archive's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
    /// The variables.
    pub fn table(&self) -> &VariableTable {
        &self.table
    }
    /// The model name (`PumaPlant`).
    pub fn model(&self) -> &str {
        &self.table.model
    }
    /// `"2.0"` or `"3.0"`.
    pub fn fmi_version(&self) -> &'static str {
        match self.import {
            Import::V2(_) => "2.0",
            Import::V3(_) => "3.0",
        }
    }
    /// Whether this master can get, set and serialize the instances' FMU states (what a
    /// shared prefix needs): the FMI 2.0 calls; the `fmi` crate 0.8 has none for FMI 3.0.
    /// (Whether the FMU itself supports them is the caller's check, from its XML.)
    pub fn has_states(&self) -> bool {
        matches!(self.import, Import::V2(_))
    }

    /// fmi2Instantiate or fmi3InstantiateCoSimulation (not visible, debug logging off; FMI
    /// 3.0: no event mode, no early return). `instance` is the instance name the FMU logs
    /// under ([`PLANT`], [`CONTROLLER`]).
    pub fn instantiate(&self, instance: &str) -> Result<Slave> {
        let (call, store) = match self.import {
            Import::V2(_) => ("fmi2Instantiate", instance),
            Import::V3(_) => ("fmi3InstantiateCoSimulation", messages::FMI3),
        };
        let fail = |e: fmi::Error| {
            let errors = messages::take_errors(store);
            anyhow::anyhow!(
                "{call} of {} as the {instance} failed: {e}{}",
                self.path.display(),
                if errors.is_empty() {
                    String::new()
                } else {
                    format!(": {}", errors.join("; "))
                }
            )
        };
        let inst = match &self.import {
            Import::V2(import) => Inst::V2(
                import
                    .instantiate_cs(instance, false, false)
                    .map_err(fail)?,
            ),
            Import::V3(import) => Inst::V3(Box::new(Inst3 {
                inst: import
                    .instantiate_cs(instance, false, false, false, false, &[])
                    .map_err(fail)?,
                start: 0.0,
                stop: None,
                enumerations: self.enumerations.clone(),
                flags: Vec::new(),
            })),
        };
        Ok(Slave {
            name: instance.to_string(),
            inst,
        })
    }
}

/// An FMI 3.0 co-simulation instance and what the master keeps beside it.
struct Inst3 {
    inst: fmi::fmi3::instance::InstanceCS,
    /// The experiment of [`Slave::setup_experiment`], given to fmi3EnterInitializationMode.
    start: f64,
    stop: Option<f64>,
    /// Value references of its Enumerations (fmi3Get/SetInt64), sorted.
    enumerations: Vec<u32>,
    /// fmi3Boolean values (bool) of the last fmi3GetBoolean; grown once, reused.
    flags: Vec<bool>,
}

impl Inst3 {
    fn is_enumeration(&self, vr: u32) -> bool {
        self.enumerations.binary_search(&vr).is_ok()
    }
}

/// The `fmi` crate's instance of one standard. The FMI 2.0 instance (its binding's table of
/// functions, 1.5 kB) stays inline as before, on the plant's hot path; the FMI 3.0 one is
/// boxed.
#[allow(clippy::large_enum_variant)]
enum Inst {
    V2(InstanceCS),
    V3(Box<Inst3>),
}

/// One co-simulation instance. Every call is checked: an fmi2Discard, fmi2Error or
/// fmi2Fatal (and fmi2Pending, which this master does not use), or an fmi3Discard,
/// fmi3Error or fmi3Fatal, becomes an error naming the call, the instance, the status and
/// what the FMU logged.
pub struct Slave {
    name: String,
    inst: Inst,
}

fn status_name(e: &Fmi2Error) -> String {
    match e {
        Fmi2Error::Discard => "fmi2Discard".into(),
        Fmi2Error::Error => "fmi2Error".into(),
        Fmi2Error::Fatal => "fmi2Fatal".into(),
        other => other.to_string(),
    }
}

fn status3_name(e: &Fmi3Error) -> &'static str {
    match e {
        Fmi3Error::Discard => "fmi3Discard",
        Fmi3Error::Error => "fmi3Error",
        Fmi3Error::Fatal => "fmi3Fatal",
    }
}

#[inline]
fn check2(name: &str, r: Result<Fmi2Res, Fmi2Error>, what: impl FnOnce() -> String) -> Result<()> {
    match r {
        Ok(Fmi2Res::OK | Fmi2Res::Warning) => Ok(()),
        Ok(Fmi2Res::Pending) => Err(anyhow::anyhow!(
            "{} on the {name} returned fmi2Pending; this master runs synchronous steps only",
            what()
        )),
        Err(e) => Err(messages::failure(name, &what(), &status_name(&e))),
    }
}

#[inline]
fn check3(name: &str, r: Result<Fmi3Res, Fmi3Error>, what: impl FnOnce() -> String) -> Result<()> {
    match r {
        Ok(Fmi3Res::OK | Fmi3Res::Warning) => Ok(()),
        Err(e) => Err(messages::failure_logged(
            name,
            messages::FMI3,
            &what(),
            status3_name(&e),
        )),
    }
}

/// Calls `$call` on the FMI 2.0 instance or `$call3` on the FMI 3.0 one, checked.
macro_rules! both {
    ($self:ident, $i2:ident => $call2:expr, $i3:ident => $call3:expr, $what:expr) => {
        match &mut $self.inst {
            Inst::V2($i2) => {
                let r = $call2;
                check2(&$self.name, r, $what)
            }
            Inst::V3($i3) => {
                let r = $call3;
                check3(&$self.name, r, $what)
            }
        }
    };
}

impl Slave {
    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The `fmi` crate's FMI 2.0 instance (for measurements), if it is one.
    pub fn instance(&mut self) -> Option<&mut InstanceCS> {
        match &mut self.inst {
            Inst::V2(i) => Some(i),
            Inst::V3(_) => None,
        }
    }

    /// `"2.0"` or `"3.0"`.
    pub fn fmi_version(&self) -> &'static str {
        match self.inst {
            Inst::V2(_) => "2.0",
            Inst::V3(_) => "3.0",
        }
    }

    /// Sets resolved parameter values, one call per scalar so that a rejected value is
    /// named.
    pub fn apply(&mut self, settings: &[Setting]) -> Result<()> {
        use fmi::fmi3::GetSet;
        for s in settings {
            let vr = [s.vr];
            let call = |v3: bool| {
                let (c2, c3) = match s.value {
                    Value::Real(_) => ("fmi2SetReal", "fmi3SetFloat64"),
                    Value::Integer(_) => ("fmi2SetInteger", "fmi3SetInt32"),
                    Value::Boolean(_) => ("fmi2SetBoolean", "fmi3SetBoolean"),
                    Value::String(_) => ("fmi2SetString", "fmi3SetString"),
                };
                move || format!("{}({} = {})", if v3 { c3 } else { c2 }, s.name, s.value)
            };
            match &mut self.inst {
                Inst::V2(inst) => {
                    let r = match &s.value {
                        Value::Real(x) => inst.set_real(&vr, &[*x]),
                        Value::Integer(x) => inst.set_integer(&vr, &[*x]),
                        Value::Boolean(x) => inst.set_boolean(&vr, &[*x as i32]),
                        Value::String(x) => {
                            let c = std::ffi::CString::new(x.as_str())?;
                            inst.set_string(&vr, &[c]).map(|()| Fmi2Res::OK)
                        }
                    };
                    check2(&self.name, r, call(false))?;
                }
                Inst::V3(i) => {
                    let enumeration = i.is_enumeration(s.vr);
                    let r = match &s.value {
                        Value::Real(x) => i.inst.set_float64(&vr, &[*x]),
                        Value::Integer(x) if enumeration => i.inst.set_int64(&vr, &[*x as i64]),
                        Value::Integer(x) => i.inst.set_int32(&vr, &[*x]),
                        Value::Boolean(x) => i.inst.set_boolean(&vr, &[*x]),
                        Value::String(x) => {
                            let c = std::ffi::CString::new(x.as_str())?;
                            i.inst.set_string(&vr, &[c]).map(|()| Fmi3Res::OK)
                        }
                    };
                    let what = move || {
                        let text = call(true)();
                        if enumeration {
                            text.replace("fmi3SetInt32", "fmi3SetInt64")
                        } else {
                            text
                        }
                    };
                    check3(&self.name, r, what)?;
                }
            }
        }
        Ok(())
    }

    /// fmi2SetupExperiment (no tolerance); for FMI 3.0 the experiment is kept for
    /// fmi3EnterInitializationMode, which takes it.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        match &mut self.inst {
            Inst::V2(inst) => {
                let r = Common::setup_experiment(inst, None, start, stop);
                check2(&self.name, r, || {
                    format!("fmi2SetupExperiment(startTime = {start}, stopTime = {stop:?})")
                })
            }
            Inst::V3(i) => {
                i.start = start;
                i.stop = stop;
                Ok(())
            }
        }
    }
    /// fmi2EnterInitializationMode, or fmi3EnterInitializationMode(no tolerance, the
    /// experiment of [`Slave::setup_experiment`]).
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        use fmi::fmi3::Common as _;
        both!(self,
        inst => Common::enter_initialization_mode(inst),
        i => i.inst.enter_initialization_mode(None, i.start, i.stop),
        || match &self.inst {
            Inst::V3(i) => format!(
                "fmi3EnterInitializationMode(startTime = {}, stopTime = {:?})",
                i.start, i.stop
            ),
            Inst::V2(_) => "fmi2EnterInitializationMode".into(),
        })
    }
    /// fmi2ExitInitializationMode / fmi3ExitInitializationMode (FMI 3.0: into step mode).
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        use fmi::fmi3::Common as _;
        let v3 = matches!(self.inst, Inst::V3(_));
        both!(self,
            inst => Common::exit_initialization_mode(inst),
            i => i.inst.exit_initialization_mode(),
            || if v3 { "fmi3ExitInitializationMode" } else { "fmi2ExitInitializationMode" }.into())
    }
    /// fmi2Terminate / fmi3Terminate.
    pub fn terminate(&mut self) -> Result<()> {
        use fmi::fmi3::Common as _;
        let v3 = matches!(self.inst, Inst::V3(_));
        both!(self,
            inst => Common::terminate(inst),
            i => i.inst.terminate(),
            || if v3 { "fmi3Terminate" } else { "fmi2Terminate" }.into())
    }
    /// fmi2GetReal / fmi3GetFloat64; `label` names the variables in an error.
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64], label: &str) -> Result<()> {
        use fmi::fmi3::GetSet;
        both!(self,
            inst => inst.get_real(vrs, out),
            i => i.inst.get_float64(vrs, out),
            || format!("{}({label})", self.call("fmi2GetReal", "fmi3GetFloat64")))
    }
    /// fmi2SetReal / fmi3SetFloat64; `label` names the variables in an error.
    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64], label: &str) -> Result<()> {
        use fmi::fmi3::GetSet;
        both!(self,
            inst => inst.set_real(vrs, values),
            i => i.inst.set_float64(vrs, values),
            || format!("{}({label})", self.call("fmi2SetReal", "fmi3SetFloat64")))
    }
    /// fmi2GetInteger; FMI 3.0: fmi3GetInt32, and fmi3GetInt64 for Enumerations (one call
    /// per value when the two are mixed).
    #[inline]
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32], label: &str) -> Result<()> {
        use fmi::fmi3::GetSet;
        match &mut self.inst {
            Inst::V2(inst) => {
                let r = inst.get_integer(vrs, out);
                check2(&self.name, r, || format!("fmi2GetInteger({label})"))
            }
            Inst::V3(i) => {
                if !vrs.iter().any(|&vr| i.is_enumeration(vr)) {
                    let r = i.inst.get_int32(vrs, out);
                    return check3(&self.name, r, || format!("fmi3GetInt32({label})"));
                }
                for (vr, o) in vrs.iter().zip(out.iter_mut()) {
                    if i.is_enumeration(*vr) {
                        let mut x = [0i64];
                        let r = i.inst.get_int64(&[*vr], &mut x);
                        check3(&self.name, r, || format!("fmi3GetInt64({label})"))?;
                        *o = i32::try_from(x[0]).with_context(|| {
                            format!(
                                "fmi3GetInt64({label}) on the {}: the enumeration value {} is out of range",
                                self.name, x[0]
                            )
                        })?;
                    } else {
                        let r = i.inst.get_int32(&[*vr], std::slice::from_mut(o));
                        check3(&self.name, r, || format!("fmi3GetInt32({label})"))?;
                    }
                }
                Ok(())
            }
        }
    }
    /// fmi2GetBoolean / fmi3GetBoolean (0 or 1).
    #[inline]
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32], label: &str) -> Result<()> {
        use fmi::fmi3::GetSet;
        match &mut self.inst {
            Inst::V2(inst) => {
                let r = inst.get_boolean(vrs, out);
                check2(&self.name, r, || format!("fmi2GetBoolean({label})"))
            }
            Inst::V3(i) => {
                if i.flags.len() < vrs.len() {
                    i.flags.resize(vrs.len(), false);
                }
                let flags = &mut i.flags[..vrs.len()];
                let r = i.inst.get_boolean(vrs, flags);
                check3(&self.name, r, || format!("fmi3GetBoolean({label})"))?;
                for (o, f) in out.iter_mut().zip(flags.iter()) {
                    *o = *f as i32;
                }
                Ok(())
            }
        }
    }

    fn call(&self, v2: &'static str, v3: &'static str) -> &'static str {
        match self.inst {
            Inst::V2(_) => v2,
            Inst::V3(_) => v3,
        }
    }

    fn fmi2(&mut self, call: &str) -> Result<&mut InstanceCS> {
        match &mut self.inst {
            Inst::V2(i) => Ok(i),
            Inst::V3(_) => bail!(
                "{call} on the {}: it is an FMI 3.0 instance, and this master (the fmi crate 0.8) has no FMI 3.0 FMU-state calls",
                self.name
            ),
        }
    }

    /// fmi2GetFMUstate: a copy of the instance's state, kept by the instance (FMI 2.0 only:
    /// an FMI 3.0 instance is refused, see [`Fmu::has_states`]).
    pub fn get_state(&mut self) -> Result<FmuState> {
        let name = self.name.clone();
        self.fmi2("fmi3GetFMUState")?
            .get_fmu_state()
            .map_err(|e| messages::failure(&name, "fmi2GetFMUstate", &status_name(&e)))
    }
    /// fmi2SetFMUstate.
    pub fn set_state(&mut self, state: &FmuState) -> Result<()> {
        let r = self.fmi2("fmi3SetFMUState")?.set_fmu_state(state).ok();
        check2(&self.name, r, || "fmi2SetFMUstate".into())
    }
    /// fmi2SerializeFMUstate.
    pub fn serialize_state(&mut self, state: &FmuState) -> Result<Vec<u8>> {
        let name = self.name.clone();
        self.fmi2("fmi3SerializeFMUState")?
            .serialize_fmu_state(state)
            .map_err(|e| messages::failure(&name, "fmi2SerializeFMUstate", &status_name(&e)))
    }
    /// fmi2DeSerializeFMUstate.
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<FmuState> {
        let name = self.name.clone();
        self.fmi2("fmi3DeserializeFMUState")?
            .deserialize_fmu_state(bytes)
            .map_err(|e| messages::failure(&name, "fmi2DeSerializeFMUstate", &status_name(&e)))
    }

    /// fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true), or fmi3DoStep with the
    /// same arguments; an FMI 3.0 step that asks to terminate the simulation or returns
    /// early (which this master does not allow) is an error naming the time it reached.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        use fmi::fmi3::CoSimulation as _;
        match &mut self.inst {
            Inst::V2(inst) => {
                let r = CoSimulation::do_step(inst, t, h, true);
                check2(&self.name, r, || {
                    format!(
                        "fmi2DoStep(currentCommunicationPoint = {t}, communicationStepSize = {h})"
                    )
                })
            }
            Inst::V3(i) => {
                let (mut event, mut terminate, mut early, mut reached) = (false, false, false, t);
                let r = i.inst.do_step(
                    t,
                    h,
                    true,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut reached,
                );
                let what = || {
                    format!(
                        "fmi3DoStep(currentCommunicationPoint = {t}, communicationStepSize = {h})"
                    )
                };
                check3(&self.name, r, what)?;
                if terminate || early {
                    bail!(
                        "{} on the {} {} at t = {reached}; this master runs fixed steps to the end",
                        what(),
                        self.name,
                        if terminate {
                            "asked to terminate the simulation"
                        } else {
                            "returned early, which the instance was not allowed to"
                        }
                    );
                }
                Ok(())
            }
        }
    }
}

/// Where each output column of one FMU comes from.
#[derive(Debug, Clone, Default)]
struct Outputs {
    real: Vec<u32>,
    integer: Vec<u32>,
    boolean: Vec<u32>,
    /// Per column: kind and index in its typed buffer.
    order: Vec<(ColumnKind, usize)>,
}

impl Outputs {
    fn of(fmu: &Fmu, prefix: &str, columns: &mut Vec<Column>) -> Outputs {
        let mut o = Outputs::default();
        for v in fmu.table.outputs() {
            let (kind, list) = match v.kind {
                Kind::Real => (ColumnKind::Real, &mut o.real),
                Kind::Integer | Kind::Enumeration { .. } => (ColumnKind::Integer, &mut o.integer),
                Kind::Boolean => (ColumnKind::Boolean, &mut o.boolean),
                // A String output has no place in a numeric CSV; the FMI 3.0 types this
                // master does not exchange are left out too.
                Kind::String | Kind::Unsupported(_) => continue,
            };
            o.order.push((kind, list.len()));
            list.push(v.vr);
            columns.push(Column {
                name: format!("{prefix}.{}", v.name),
                kind,
            });
        }
        o
    }
}

/// Scratch buffers of one FMU's outputs.
#[derive(Debug, Default)]
struct Buffers {
    real: Vec<f64>,
    integer: Vec<i32>,
    boolean: Vec<i32>,
}

impl Buffers {
    fn new(o: &Outputs) -> Buffers {
        Buffers {
            real: vec![0.0; o.real.len()],
            integer: vec![0; o.integer.len()],
            boolean: vec![0; o.boolean.len()],
        }
    }

    fn read(&mut self, s: &mut Slave, o: &Outputs, row: &mut Vec<f64>) -> Result<()> {
        if !o.real.is_empty() {
            s.get_real(&o.real, &mut self.real, "all Real outputs")?;
        }
        if !o.integer.is_empty() {
            s.get_integer(&o.integer, &mut self.integer, "all Integer outputs")?;
        }
        if !o.boolean.is_empty() {
            s.get_boolean(&o.boolean, &mut self.boolean, "all Boolean outputs")?;
        }
        row.extend(o.order.iter().map(|&(k, i)| match k {
            ColumnKind::Real => self.real[i],
            ColumnKind::Integer => self.integer[i] as f64,
            ColumnKind::Boolean => (self.boolean[i] != 0) as i32 as f64,
        }));
        Ok(())
    }
}

/// The value references [`Loop::measure`] reads besides the coupling.
#[derive(Debug, Clone)]
struct Probe {
    /// Plant `saturated[1..6]`, then `at_position_limit[1..6]`.
    flags: Vec<u32>,
    /// The plant's fault parameters.
    fault: FaultParameters,
}

impl Probe {
    fn of(plant: &VariableTable) -> Result<Probe> {
        let mut flags = Vec::new();
        for group in ["saturated", "at_position_limit"] {
            for k in 1..=6 {
                let name = format!("{group}[{k}]");
                match plant.get(&name) {
                    Some(v) if v.kind == Kind::Boolean && v.causality == Causality::Output => {
                        flags.push(v.vr)
                    }
                    _ => bail!("{} has no Boolean output {name}", plant.model),
                }
            }
        }
        Ok(Probe {
            flags,
            fault: FaultParameters::of(plant)?,
        })
    }
}

/// The scratch values of one communication point's exchange (allocated once per run).
#[derive(Debug, Clone)]
struct Exchange {
    plant_out: Vec<f64>,
    controller_in: Vec<f64>,
    controller_out: Vec<f64>,
    plant_in: Vec<f64>,
}

impl Exchange {
    fn new(c: &Coupling) -> Exchange {
        Exchange {
            plant_out: vec![0.0; c.plant_read.len()],
            controller_in: vec![0.0; c.controller_in.len()],
            controller_out: vec![0.0; c.controller_read.len()],
            plant_in: vec![0.0; c.plant_in.len()],
        }
    }
    /// The plant's q at this point.
    fn q(&self) -> Vec6 {
        Vec6::from_column_slice(&self.plant_out[..6])
    }
    /// The command the plant holds over the next step (its tau[1..6]).
    fn tau(&self) -> Vec6 {
        Vec6::from_column_slice(&self.plant_in[..6])
    }
}

/// The master of PumaPlant.fmu and PumaController.fmu.
pub struct Master {
    plant: Fmu,
    controller: Fmu,
    coupling: Coupling,
    /// The controller carries its own trajectory as `traj.*` parameters (PumaController):
    /// the bench's reference settings are given to it, and its `traj.*` settings are the
    /// bench's.
    own_trajectory: bool,
    probe: Probe,
    columns: Vec<Column>,
    plant_out: Outputs,
    controller_out: Outputs,
    /// The controller's inputs are the plant's read outputs, in order and unconverted
    /// (PumaController's q, q̇): they are set from the plant's buffer as read.
    state_direct: bool,
    /// The plant's inputs are the controller's read outputs, in order and unconverted.
    tau_direct: bool,
}

impl Master {
    /// Loads both FMUs.
    pub fn load(plant: impl AsRef<Path>, controller: impl AsRef<Path>) -> Result<Master> {
        let plant = Fmu::load(plant).context("loading the plant FMU (--plant)")?;
        let controller =
            Fmu::load(controller).context("loading the controller FMU (--controller)")?;
        Master::new(plant, controller)
    }

    /// Couples two loaded FMUs with PumaController's own names (plant q, qd → controller
    /// q, qd; controller tau → plant tau).
    pub fn new(plant: Fmu, controller: Fmu) -> Result<Master> {
        Master::wired(plant, controller, &Wiring::ours())
    }

    /// Couples two loaded FMUs as `wiring` says ([`crate::wiring`]).
    pub fn wired(plant: Fmu, controller: Fmu, wiring: &Wiring) -> Result<Master> {
        if plant.fmi_version() != "2.0" {
            bail!(
                "{} ({}) is an FMI {} FMU; the plant must be the FMI 2.0 PumaPlant.fmu (target/fmu/PumaPlant.fmu): FMI 3.0 is for the controller",
                plant.path().display(),
                plant.model(),
                plant.fmi_version()
            );
        }
        let coupling = Coupling::resolve(wiring, plant.table(), controller.table())?;
        let probe = Probe::of(plant.table())?;
        let own_trajectory = !coupling.uses_reference
            && controller
                .table()
                .get("traj.duration")
                .is_some_and(|v| v.causality == Causality::Parameter);
        let mut columns = vec![Column::time()];
        let plant_out = Outputs::of(&plant, PLANT, &mut columns);
        let controller_out = Outputs::of(&controller, CONTROLLER, &mut columns);
        let state_direct = !coupling.uses_reference
            && coupling.controller_src.len() == coupling.plant_read.len()
            && coupling
                .controller_src
                .iter()
                .enumerate()
                .all(|(k, (src, conv))| *src == Source::Plant(k) && conv.is_identity());
        let tau_direct = coupling.plant_src.len() == coupling.controller_read.len()
            && coupling
                .plant_src
                .iter()
                .enumerate()
                .all(|(k, (i, conv))| *i == k && conv.is_identity());
        Ok(Master {
            plant,
            controller,
            coupling,
            own_trajectory,
            probe,
            columns,
            plant_out,
            controller_out,
            state_direct,
            tau_direct,
        })
    }

    /// The bench's reference of a run and the controller settings that go with it: for a
    /// controller that carries its own trajectory, its `traj.*` settings are the bench's and
    /// the bench's are given to it. An invalid trajectory of such a controller is reported
    /// by the controller itself when it is initialized (see [`Master::initialize_with`]).
    pub fn reference(
        &self,
        bench: &[Assignment],
        controller_settings: &[Assignment],
    ) -> (Result<Reference>, Vec<Assignment>) {
        let mut settings = controller_settings.to_vec();
        if !self.own_trajectory {
            return (Reference::from_settings(bench), settings);
        }
        let mut all: Vec<Assignment> = bench.to_vec();
        all.extend(
            controller_settings
                .iter()
                .filter(|a| a.name.starts_with("traj."))
                .cloned(),
        );
        let mut forwarded = bench.to_vec();
        forwarded.append(&mut settings);
        (Reference::from_settings(&all), forwarded)
    }

    /// [`Master::reference`], then [`Master::initialize`]: the FMUs' own errors first (they
    /// name the call and the variable), then the bench's.
    pub fn initialize_with(
        &self,
        exp: &Experiment,
        bench: &[Assignment],
        plant_settings: &[Assignment],
        controller_settings: &[Assignment],
    ) -> Result<(Slave, Slave, Reference)> {
        let (reference, controller_settings) = self.reference(bench, controller_settings);
        let provisional = reference.as_ref().copied().unwrap_or_default();
        let (plant, controller) =
            self.initialize(exp, plant_settings, &controller_settings, &provisional)?;
        Ok((plant, controller, reference?))
    }

    /// Why this master cannot keep the FMU states a shared prefix needs, if it cannot: an
    /// FMU it has no state calls for ([`Fmu::has_states`]).
    pub fn without_states(&self) -> Option<String> {
        [&self.plant, &self.controller]
            .into_iter()
            .find(|f| !f.has_states())
            .map(|f| {
                format!(
                    "{} ({}) is an FMI {} FMU, and this master (the fmi crate 0.8) has no FMI 3.0 FMU-state calls: every run runs whole",
                    f.model(),
                    f.path().display(),
                    f.fmi_version()
                )
            })
    }

    /// The plant FMU.
    pub fn plant(&self) -> &Fmu {
        &self.plant
    }
    /// The controller FMU.
    pub fn controller(&self) -> &Fmu {
        &self.controller
    }
    /// The row layout: `time`, every plant output (`plant.`…), every controller output
    /// (`controller.`…), in model-description order.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// Instantiates both FMUs, sets the parameters, runs fmi2SetupExperiment(0, t_end),
    /// fmi2EnterInitializationMode, copies the plant's q, qd to the controller and leaves
    /// initialization mode (plant first).
    pub fn initialize(
        &self,
        exp: &Experiment,
        plant_settings: &[Assignment],
        controller_settings: &[Assignment],
        reference: &Reference,
    ) -> Result<(Slave, Slave)> {
        let ps = self
            .plant
            .table()
            .resolve_all(plant_settings)
            .context("in --set-plant")?;
        let cs = self
            .controller
            .table()
            .resolve_all(controller_settings)
            .context("in --set-controller")?;
        let mut plant = self.plant.instantiate(PLANT)?;
        let mut controller = self.controller.instantiate(CONTROLLER)?;
        plant.apply(&ps)?;
        controller.apply(&cs)?;
        for s in [&mut plant, &mut controller] {
            s.setup_experiment(0.0, Some(exp.t_end()))?;
            s.enter_initialization_mode()?;
        }
        let mut x = Exchange::new(&self.coupling);
        self.exchange_state(&mut plant, &mut controller, &mut x, reference, 0.0)?;
        plant.exit_initialization_mode()?;
        controller.exit_initialization_mode()?;
        Ok((plant, controller))
    }

    /// Plant outputs → controller inputs (and the bench's reference at t).
    #[inline]
    fn exchange_state(
        &self,
        plant: &mut Slave,
        controller: &mut Slave,
        x: &mut Exchange,
        reference: &Reference,
        t: f64,
    ) -> Result<()> {
        let c = &self.coupling;
        plant.get_real(&c.plant_read, &mut x.plant_out, &c.labels[0])?;
        if self.state_direct {
            x.controller_in.copy_from_slice(&x.plant_out);
            return controller.set_real(&c.controller_in, &x.controller_in, &c.labels[1]);
        }
        let sp = if c.uses_reference {
            Some(reference.at(t))
        } else {
            None
        };
        for (k, (src, conv)) in c.controller_src.iter().enumerate() {
            let v = match *src {
                Source::Plant(i) => x.plant_out[i],
                Source::Reference(s, j) => {
                    // uses_reference is set whenever a Reference source exists.
                    let sp = sp.as_ref().expect("reference evaluated");
                    match s {
                        ReferenceSignal::Q => sp.q[j],
                        ReferenceSignal::Qd => sp.qd[j],
                        ReferenceSignal::Qdd => sp.qdd[j],
                    }
                }
            };
            x.controller_in[k] = conv.apply(v);
        }
        if !c.controller_in.is_empty() {
            controller.set_real(&c.controller_in, &x.controller_in, &c.labels[1])?;
        }
        Ok(())
    }

    /// Controller outputs → plant inputs.
    #[inline]
    fn exchange_tau(
        &self,
        plant: &mut Slave,
        controller: &mut Slave,
        x: &mut Exchange,
    ) -> Result<()> {
        let c = &self.coupling;
        controller.get_real(&c.controller_read, &mut x.controller_out, &c.labels[2])?;
        if self.tau_direct {
            x.plant_in.copy_from_slice(&x.controller_out);
            return plant.set_real(&c.plant_in, &x.plant_in, "tau[1..6]");
        }
        for (k, (i, conv)) in c.plant_src.iter().enumerate() {
            x.plant_in[k] = conv.apply(x.controller_out[*i]);
        }
        plant.set_real(&c.plant_in, &x.plant_in, "tau[1..6]")
    }

    /// Runs the experiment: initializes ([`Master::initialize`]), then for k = 0 … N at
    /// t = k·h exchanges the wired values, calls `observe` with the row (see
    /// [`Master::columns`]) and, for k < N, steps the plant and the controller from t by h.
    /// Both instances are terminated at the end. The bench's reference is the paper's
    /// trajectory (or, for PumaController, its own `traj.*` settings): see
    /// [`Master::run_with`].
    pub fn run<F>(
        &self,
        exp: &Experiment,
        plant_settings: &[Assignment],
        controller_settings: &[Assignment],
        observe: F,
    ) -> Result<()>
    where
        F: FnMut(&[f64]) -> Result<()>,
    {
        self.run_with(exp, &[], plant_settings, controller_settings, observe)
    }

    /// [`Master::run`] with the bench's reference settings `bench` (`traj.*=…`).
    pub fn run_with<F>(
        &self,
        exp: &Experiment,
        bench: &[Assignment],
        plant_settings: &[Assignment],
        controller_settings: &[Assignment],
        mut observe: F,
    ) -> Result<()>
    where
        F: FnMut(&[f64]) -> Result<()>,
    {
        let (mut plant, mut controller, reference) =
            self.initialize_with(exp, bench, plant_settings, controller_settings)?;
        let mut pbuf = Buffers::new(&self.plant_out);
        let mut cbuf = Buffers::new(&self.controller_out);
        let mut row = Vec::with_capacity(self.columns.len());
        let mut x = Exchange::new(&self.coupling);
        let h = exp.step();
        for k in 0..=exp.steps() {
            let t = exp.time(k);
            self.exchange_state(&mut plant, &mut controller, &mut x, &reference, t)?;
            self.exchange_tau(&mut plant, &mut controller, &mut x)?;
            row.clear();
            row.push(t);
            pbuf.read(&mut plant, &self.plant_out, &mut row)?;
            cbuf.read(&mut controller, &self.controller_out, &mut row)?;
            observe(&row)?;
            if k < exp.steps() {
                plant.do_step(t, h)?;
                controller.do_step(t, h)?;
            }
        }
        plant.terminate()?;
        controller.terminate()?;
        Ok(())
    }

    /// A run's [`Progress`] at its first point, without instances: the bench's reference of
    /// `bench` and `controller_settings` ([`Master::reference`]), fresh buffers.
    pub fn progress(
        &self,
        bench: &[Assignment],
        controller_settings: &[Assignment],
        criterion: Criterion,
    ) -> Result<Progress> {
        let reference = self.reference(bench, controller_settings).0?;
        Ok(Progress::first(
            Meter::new(criterion),
            reference,
            &self.coupling,
        ))
    }

    /// The fault window the plant runs with (read from its parameters).
    pub fn fault_window(&self, plant: &mut Slave) -> Result<Option<FaultWindow>> {
        let f = self.probe.fault;
        let mut ints = [0; 2];
        plant.get_integer(&[f.kind, f.joint], &mut ints, "fault.kind, fault.joint")?;
        let mut t_off = [0.0];
        plant.get_real(&[f.t_off], &mut t_off, "fault.t_off")?;
        Ok(FaultParameters::window(ints[0], ints[1], t_off[0]))
    }

    /// [`Loop::advance`] on the parts of a run (instances the caller keeps). The loop
    /// reads and writes only the run's buffers (no allocation).
    pub fn advance_parts(
        &self,
        exp: &Experiment,
        plant: &mut Slave,
        controller: &mut Slave,
        p: &mut Progress,
        until: usize,
        stop_at_verdict: bool,
    ) -> Result<()> {
        let mut flags = [0; 12];
        let h = exp.step();
        for k in p.k..until.min(exp.steps() + 1) {
            let t = exp.time(k);
            self.exchange_state(plant, controller, &mut p.x, &p.reference, t)?;
            self.exchange_tau(plant, controller, &mut p.x)?;
            plant.get_boolean(
                &self.probe.flags,
                &mut flags,
                "saturated[1..6], at_position_limit[1..6]",
            )?;
            p.meter.push(&Point {
                t,
                e: p.residual.push(&p.reference, t, &p.x.q()),
                tau: p.x.tau(),
                saturated: core::array::from_fn(|i| flags[i] != 0),
                at_stop: core::array::from_fn(|i| flags[6 + i] != 0),
            });
            p.k = k + 1;
            if stop_at_verdict && p.meter.decided().is_some() {
                return Ok(());
            }
            if k < exp.steps() {
                plant.do_step(t, h)?;
                controller.do_step(t, h)?;
            }
        }
        Ok(())
    }
}

/// Measured runs on the FMU archives, with the schedule of [`Master::run`], reading at every
/// point only what the coupling and the run metrics need. The metrics come from the plant and
/// the bench, never from the controller's own outputs: the residual of the plant's q against
/// the bench's reference ([`Residual`]), the command the plant received, the plant's
/// `saturated` and `at_position_limit`; the fault window is the one the plant was
/// initialized with (its `fault.kind`, `fault.joint`, `fault.t_off`).
impl Loop for Master {
    type Run = Paused;

    /// Both FMUs initialized ([`Master::initialize_with`]), the meter started.
    fn start(&self, r: &RunInputs) -> Result<Paused> {
        let (mut plant, controller, reference) =
            self.initialize_with(&r.exp, &r.bench, &r.plant, &r.controller)?;
        let mut meter = Meter::new(r.criterion);
        meter.start(r.judged.or(self.fault_window(&mut plant)?));
        Ok(Paused {
            plant,
            controller,
            progress: Progress::first(meter, reference, &self.coupling),
        })
    }

    /// Leaves both FMUs at t_until (or at the point that decided the verdict).
    fn advance(
        &self,
        exp: &Experiment,
        run: &mut Paused,
        until: usize,
        stop_at_verdict: bool,
    ) -> Result<()> {
        let Paused {
            plant,
            controller,
            progress,
        } = run;
        self.advance_parts(exp, plant, controller, progress, until, stop_at_verdict)
    }

    fn point(run: &Paused) -> (usize, &Meter) {
        (run.progress.k, &run.progress.meter)
    }

    /// The instances are terminated when the loop ended normally.
    fn finish(run: Paused, outcome: Result<()>) -> Result<Measured> {
        run.finish(outcome)
    }
}

/// The master's side of a run between two communication points: the metrics of points
/// 0 … k − 1, the next point `k`, the residual's memory (one sample late), the bench's
/// reference and the exchange buffers. A shared prefix keeps one and each run continues
/// from a copy.
#[derive(Debug, Clone)]
pub struct Progress {
    /// The metrics of the points so far.
    pub meter: Meter,
    /// The next communication point.
    pub k: usize,
    /// The residual of the last point, recorded at the next.
    pub residual: Residual,
    reference: Reference,
    x: Exchange,
}

impl Progress {
    /// At the first point, with fresh buffers for `coupling`.
    fn first(meter: Meter, reference: Reference, coupling: &Coupling) -> Progress {
        Progress {
            meter,
            k: 0,
            residual: Residual::default(),
            reference,
            x: Exchange::new(coupling),
        }
    }
}

/// A run between two communication points: both FMU instances and the master's
/// [`Progress`] (see [`Loop::advance`]).
pub struct Paused {
    /// The plant instance.
    pub plant: Slave,
    /// The controller instance.
    pub controller: Slave,
    /// The meter, the next point, the residual's memory.
    pub progress: Progress,
}

impl Paused {
    /// The measured run, given how the loop ended (see [`Meter::finish`]). The instances
    /// are terminated when the loop ended normally.
    pub fn finish(mut self, outcome: Result<()>) -> Result<Measured> {
        let outcome = outcome.and_then(|()| {
            self.plant.terminate()?;
            self.controller.terminate()
        });
        self.progress.meter.finish(outcome)
    }
}
