//! The shared prefix of a batch: runs whose inputs agree up to their fault's onset are the
//! same run up to there, so that stretch runs once and every run goes on from a copy.
//!
//! The caller (the campaign) groups runs by a prefix key — every input except those that
//! act only after `fault.t_on` — and lists for each run those it sets after the copy
//! (`tune`: the plant's tunable fault parameters). The prefix ends at the last
//! communication point before t_on, t_k < t_on: no RK4 stage of the steps before it reaches
//! the fault window, and the metrics of its points do not use the window either.
//!
//! - On the FMU archives the state at t_k is kept with fmi2GetFMUstate (both instances)
//!   and each run starts from fmi2SetFMUstate, then sets its `tune` values (tunable
//!   parameters, fmi2SetReal/Integer between steps). With `export` the result carries the
//!   state serialized (fmi2SerializeFMUstate of both FMUs, the meter's sums and the residual
//!   the master holds for the next point, base64), and
//!   a later batch given it as `state` starts from fmi2DeSerializeFMUstate: the prefix runs
//!   once per campaign, not once per batch.
//! - The native loop keeps a copy of its plant, controller and loop cursor at t_k (within
//!   one batch) and gives each run its own fault.
//!
//! A prefix whose run fails or is decided before t_on is not shared: each of its runs then
//! runs whole. So does every run of a master whose FMUs it cannot keep states of (an FMI 3.0
//! controller: the `fmi` crate 0.8 has no FMI 3.0 FMU-state calls), with that reason in its
//! result's `prefix_note`; the campaign does not ask for a prefix there
//! (`pumaftc.campaign.prefix.can_share`).

use std::collections::HashMap;

use anyhow::{Context, Result, bail};
use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use fmi::fmi2::instance::FmuState;
use puma::metrics::Accumulator;
use serde::Deserialize;

use puma::Vec6;

use crate::assign::Assignment;
use crate::batch::Backend;
use crate::experiment::Experiment;
use crate::fmu::{Master, Progress, Slave};
use crate::measure::{Loop, RunInputs};
use crate::native::{Native, NativeRun, fault_window};
use crate::points::{Measured, Meter};
use crate::reference::Residual;
use crate::{CONTROLLER, PLANT};

/// A run's prefix, as the batch line gives it.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrefixSpec {
    /// The runs of one key share their prefix.
    pub key: String,
    /// The fault's onset (s): the prefix ends at the last communication point before it.
    pub t_on: f64,
    /// Plant parameters (`NAME=VALUE`) set after the copy: those acting only after t_on.
    #[serde(default)]
    pub tune: Vec<String>,
    /// The serialized prefix an earlier batch exported (FMU backend).
    #[serde(default)]
    pub state: Option<String>,
    /// Whether to return the serialized prefix when this batch computes it.
    #[serde(default)]
    pub export: bool,
}

/// How a run used its prefix (the `prefix` of its result).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Use {
    /// This run computed it (and the other runs of its key in the batch share it).
    Computed,
    /// A copy of a prefix this batch computed or loaded before.
    Shared,
    /// A copy of the prefix given serialized.
    Loaded,
    /// Not shared (why).
    Whole(String),
}

impl Use {
    /// The name in the result.
    pub fn name(&self) -> &'static str {
        match self {
            Use::Computed => "computed",
            Use::Shared => "shared",
            Use::Loaded => "loaded",
            Use::Whole(_) => "whole",
        }
    }
}

/// The last point before t_on: the largest k with t_k < t_on (0: there is no prefix).
pub fn points_before(exp: &Experiment, t_on: f64) -> usize {
    if t_on.is_nan() || t_on <= 0.0 {
        return 0;
    }
    let mut k = ((t_on / exp.step()).ceil() as usize).min(exp.steps());
    while k > 0 && exp.time(k) >= t_on {
        k -= 1;
    }
    while k < exp.steps() && exp.time(k + 1) < t_on {
        k += 1;
    }
    k
}

/// A prefix on the FMU archives: both instances (every run of the key restores into them),
/// their states at point k and the master's progress there (the meter's sums of points
/// 0 … k − 1, the residual it holds).
struct FmuPrefix {
    plant: Slave,
    controller: Slave,
    plant_state: FmuState,
    controller_state: FmuState,
    progress: Progress,
}

enum Entry {
    Fmu(Box<FmuPrefix>),
    Native(Box<NativeRun>),
    Whole(String),
}

/// The prefixes of one batch process, by key.
#[derive(Default)]
pub struct Prefixes {
    map: HashMap<String, Entry>,
}

/// What a serialized prefix carries besides the two FMU states.
#[derive(Debug)]
struct Saved {
    k: usize,
    sums: [f64; Accumulator::SAVED],
    held: Option<Vec6>,
}

fn encode(plant: &[u8], controller: &[u8], saved: &Saved) -> String {
    let mut b = Vec::with_capacity(80 + plant.len() + controller.len() + 8 * saved.sums.len());
    b.extend_from_slice(&(saved.k as u64).to_le_bytes());
    for part in [plant, controller] {
        b.extend_from_slice(&(part.len() as u64).to_le_bytes());
        b.extend_from_slice(part);
    }
    let held = saved.held.map(|v| [v[0], v[1], v[2], v[3], v[4], v[5]]);
    b.push(held.is_some() as u8);
    for x in saved.sums.iter().chain(held.iter().flatten()) {
        b.extend_from_slice(&x.to_bits().to_le_bytes());
    }
    BASE64.encode(b)
}

type Decoded = (Vec<u8>, Vec<u8>, Saved);

fn decode(text: &str) -> Result<Decoded> {
    let b = BASE64
        .decode(text)
        .context("the prefix state is not base64")?;
    let mut at = 0usize;
    let mut take = |n: usize| -> Result<&[u8]> {
        if b.len() < at + n {
            bail!("the prefix state is truncated");
        }
        at += n;
        Ok(&b[at - n..at])
    };
    let u64_of = |s: &[u8]| u64::from_le_bytes(s.try_into().unwrap());
    let k = u64_of(take(8)?) as usize;
    let n = u64_of(take(8)?) as usize;
    let plant = take(n)?.to_vec();
    let n = u64_of(take(8)?) as usize;
    let controller = take(n)?.to_vec();
    let has_held = match take(1)?[0] {
        0 => false,
        1 => true,
        x => bail!("the prefix state is damaged (flag {x})"),
    };
    let mut sums = [0.0; Accumulator::SAVED];
    for x in &mut sums {
        *x = f64::from_bits(u64_of(take(8)?));
    }
    let held = if has_held {
        let mut v = Vec6::zeros();
        for x in v.iter_mut() {
            *x = f64::from_bits(u64_of(take(8)?));
        }
        Some(v)
    } else {
        None
    };
    if at != b.len() {
        bail!("the prefix state has {} bytes too many", b.len() - at);
    }
    Ok((plant, controller, Saved { k, sums, held }))
}

fn parse_all(list: &[String]) -> Result<Vec<Assignment>> {
    list.iter().map(|s| Assignment::parse(s)).collect()
}

/// What one run of a prefix group gives: its measurement, how it used the prefix and, if
/// it computed it and the spec asked, the serialized prefix.
pub type Outcome = (Result<Measured>, Use, Option<String>);

impl Prefixes {
    /// Measures one run from the shared prefix of `spec.key` on either backend.
    pub fn measure(&mut self, backend: &Backend, r: &RunInputs, spec: &PrefixSpec) -> Outcome {
        match backend {
            Backend::Fmu(m) => self.measure_fmu(m, r, spec),
            Backend::Native(n) => self.measure_native(n, r, spec),
        }
    }

    /// Measures one run on the FMU archives from the shared prefix of `spec.key`.
    pub fn measure_fmu(&mut self, master: &Master, r: &RunInputs, spec: &PrefixSpec) -> Outcome {
        if let Some(why) = master.without_states() {
            return (master.measure_run(r), Use::Whole(why), None);
        }
        let mut how = Use::Shared;
        let mut exported = None;
        if !self.map.contains_key(&spec.key) {
            let made = match &spec.state {
                Some(text) => {
                    how = Use::Loaded;
                    load_fmu(master, r, text)
                }
                None => {
                    how = Use::Computed;
                    compute_fmu(master, r, spec.t_on, spec.export).map(|(entry, text)| {
                        exported = text;
                        entry
                    })
                }
            };
            let entry = match made {
                Ok(e) => e,
                Err(e) => return (Err(e), Use::Whole("the prefix failed".into()), None),
            };
            self.map.insert(spec.key.clone(), entry);
        }
        let entry = self.map.get_mut(&spec.key).expect("inserted");
        let Entry::Fmu(fp) = entry else {
            let why = match entry {
                Entry::Whole(why) => why.clone(),
                _ => "the prefix belongs to the other backend".into(),
            };
            return (master.measure_run(r), Use::Whole(why), None);
        };
        let FmuPrefix {
            plant,
            controller,
            plant_state,
            controller_state,
            progress,
        } = &mut **fp;
        let run = (|| -> Result<Progress> {
            plant.set_state(plant_state)?;
            controller.set_state(controller_state)?;
            let tune = master
                .plant()
                .table()
                .resolve_all(&parse_all(&spec.tune)?)
                .context("in the prefix's tune")?;
            plant.apply(&tune)?;
            let fault = r.judged.or(master.fault_window(plant)?);
            let mut p = progress.clone();
            p.meter = Meter::load(r.criterion, fault, &progress.meter.save());
            Ok(p)
        })();
        let mut p = match run {
            Ok(p) => p,
            Err(e) => return (Err(e), how, exported),
        };
        let outcome = master.advance_parts(
            &r.exp,
            plant,
            controller,
            &mut p,
            r.exp.steps() + 1,
            r.stop_at_verdict,
        );
        (p.meter.finish(outcome), how, exported)
    }

    /// Measures one native run from the shared prefix of `spec.key` (kept within the batch).
    pub fn measure_native(&mut self, native: &Native, r: &RunInputs, spec: &PrefixSpec) -> Outcome {
        let mut how = Use::Shared;
        if !self.map.contains_key(&spec.key) {
            how = Use::Computed;
            let entry = native.prefix(r, spec.t_on).map(|run| match run {
                Ok(run) => Entry::Native(Box::new(run)),
                Err(why) => Entry::Whole(why.into()),
            });
            match entry {
                Ok(e) => self.map.insert(spec.key.clone(), e),
                Err(e) => return (Err(e), Use::Whole("the prefix failed".into()), None),
            };
        }
        let from = match self.map.get(&spec.key).expect("inserted") {
            Entry::Native(run) => run,
            Entry::Whole(why) => {
                let why = why.clone();
                return (native.measure_run(r), Use::Whole(why), None);
            }
            Entry::Fmu(_) => {
                return (
                    Err(anyhow::anyhow!(
                        "the prefix {} belongs to the FMU backend",
                        spec.key
                    )),
                    Use::Whole("another backend".into()),
                    None,
                );
            }
        };
        // The run's own models (its fault), then the prefix's dynamic state.
        let own = native.build(&r.exp, &r.plant, &r.controller);
        let mut run = match own {
            Ok((plant, _)) => {
                let mut run = (**from).clone();
                run.plant.set_fault(*plant.fault());
                let fault = r.judged.or(fault_window(&plant));
                run.meter = Meter::load(r.criterion, fault, &from.meter.save());
                run
            }
            Err(e) => return (Err(e), how, None),
        };
        let outcome = native.advance(&r.exp, &mut run, r.exp.steps() + 1, r.stop_at_verdict);
        (Native::finish(run, outcome), how, None)
    }
}

fn compute_fmu(
    master: &Master,
    r: &RunInputs,
    t_on: f64,
    export: bool,
) -> Result<(Entry, Option<String>)> {
    let mut run = match master.prefix(r, t_on)? {
        Ok(run) => run,
        Err(why) => return Ok((Entry::Whole(why.into()), None)),
    };
    let plant_state = run.plant.get_state()?;
    let controller_state = run.controller.get_state()?;
    let text = if export {
        let p = run.plant.serialize_state(&plant_state)?;
        let c = run.controller.serialize_state(&controller_state)?;
        let saved = Saved {
            k: run.progress.k,
            sums: run.progress.meter.save(),
            held: run.progress.residual.held(),
        };
        Some(encode(&p, &c, &saved))
    } else {
        None
    };
    Ok((
        Entry::Fmu(Box::new(FmuPrefix {
            plant: run.plant,
            controller: run.controller,
            plant_state,
            controller_state,
            progress: run.progress,
        })),
        text,
    ))
}

/// A serialized prefix, into two new instances; the master's progress is rebuilt from the
/// run's inputs (its reference, its buffers) and the saved sums, point and residual.
fn load_fmu(master: &Master, r: &RunInputs, text: &str) -> Result<Entry> {
    let (p, c, saved) = decode(text)?;
    let mut plant = master.plant().instantiate(PLANT)?;
    let mut controller = master.controller().instantiate(CONTROLLER)?;
    let plant_state = plant.deserialize_state(&p)?;
    let controller_state = controller.deserialize_state(&c)?;
    let mut progress = master.progress(&r.bench, &r.controller, r.criterion)?;
    progress.k = saved.k;
    progress.meter = Meter::load(r.criterion, r.judged, &saved.sums);
    progress.residual = Residual::holding(saved.held);
    Ok(Entry::Fmu(Box::new(FmuPrefix {
        plant,
        controller,
        plant_state,
        controller_state,
        progress,
    })))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prefix_ends_before_the_onset() {
        let exp = Experiment::new(6.0, 1e-3).unwrap();
        // 1.5 s is point 1500 (to round-off): the prefix ends at 1499.
        assert_eq!(points_before(&exp, 1.5), 1499);
        assert!(exp.time(1499) < 1.5 && exp.time(1500) >= 1.5);
        assert_eq!(points_before(&exp, 1.5004), 1500);
        assert_eq!(points_before(&exp, 0.0), 0);
        assert_eq!(points_before(&exp, 1e-4), 0);
        assert_eq!(points_before(&exp, 100.0), 6000);
    }

    #[test]
    fn the_state_text_round_trips_and_refuses_damage() {
        let sums = core::array::from_fn(|i| i as f64 * 0.1);
        let held = Some(Vec6::new(1.0, -2.0, 3.5, f64::MIN_POSITIVE, -0.0, 1e300));
        let saved = Saved { k: 42, sums, held };
        let text = encode(b"plant", b"ctrl", &saved);
        let (p, c, s) = decode(&text).unwrap();
        assert_eq!(
            (p.as_slice(), c.as_slice(), s.k),
            (&b"plant"[..], &b"ctrl"[..], 42)
        );
        assert_eq!(s.sums.map(f64::to_bits), sums.map(f64::to_bits));
        let bits = |v: Option<Vec6>| v.map(|v| v.map(f64::to_bits));
        assert_eq!(bits(s.held), bits(held));
        let none = Saved {
            k: 1,
            sums,
            held: None,
        };
        assert!(decode(&encode(b"", b"", &none)).unwrap().2.held.is_none());
        let cut = BASE64.encode(&BASE64.decode(&text).unwrap()[..30]);
        assert!(decode(&cut).unwrap_err().to_string().contains("truncated"));
        assert!(decode("not base64!").is_err());
    }
}
