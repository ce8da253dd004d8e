//! Criterion benchmarks of the co-simulation master:
//! `cargo bench -p puma-cosim -- --output-format bencher`.
//!
//! (a) One communication step of each FMU through the `fmi` crate (plant fmi2DoStep at
//!     1 ms, controller fmi2DoStep, the data exchange of one communication point), next to
//!     the core's own `Plant::step` (1 ms, one RK4 step), `Controller::update` and four
//!     `forward_dynamics` calls (the reference cost of one RK4 step);
//! (b) the whole paper run (6 s at 1 ms, tuned PID, fault case 1) through the Rust master
//!     (instantiation, initialization, 6000 steps, every output read at every point), and
//!     natively;
//! (c) the same Rust-master run with the FMUs' telemetry on: into a receiver that only
//!     decodes and acknowledges (the FMUs' own cost), and into the `puma-logger` sidecar
//!     recording an .rrd (when `target/release/puma-logger` is built);
//! (d) after criterion's lines, a summary of telemetry's cost to the Rust master measured in
//!     interleaved pairs of runs (off, into the decode-only receiver), which is what the
//!     README reports: criterion's groups run minutes apart, and on a shared VM that drifts
//!     by ±20 % a ratio of a few per cent needs runs made side by side.
//!
//! The FMUs must exist: `bash fmu/build.sh`.

use std::hint::black_box;
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group};
use puma::dynamics::{forward_dynamics, gravity_torque};
use puma::{Data, Model, Vec6};
use puma_cosim::fmu::{Fmu, Master};
use puma_cosim::native::Native;
use puma_cosim::{Assignment, BUILD_HINT, Causality, Experiment};
use puma_telemetry::discard;

const H: f64 = 1e-3;

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"))
}

fn fmu_paths() -> (PathBuf, PathBuf) {
    let dir = target_dir().join("fmu");
    let p = dir.join("PumaPlant.fmu");
    let c = dir.join("PumaController.fmu");
    for f in [&p, &c] {
        if !f.is_file() {
            eprintln!(
                "error: the benchmark needs {}, which does not exist: {BUILD_HINT}",
                f.display()
            );
            std::process::exit(1);
        }
    }
    (p, c)
}

fn fault_case_1() -> (Vec<Assignment>, Vec<Assignment>) {
    let a = |s: &str| Assignment::parse(s).unwrap();
    (
        vec![a("fault.kind=constant"), a("fault.joint=2")],
        vec![a("preset=tuned"), a("mode=pid")],
    )
}

fn steps(c: &mut Criterion) {
    let (plant_path, controller_path) = fmu_paths();
    let plant_fmu = Fmu::load(&plant_path).unwrap();
    let controller_fmu = Fmu::load(&controller_path).unwrap();

    // The plant FMU holding the gravity torque of its start (1 rad on every joint): it
    // stays near rest however long criterion steps it.
    let model = Model::puma560();
    let mut data = Data::new(&model);
    let q0 = Vec6::repeat(1.0);
    let g0 = gravity_torque(&model, &mut data, &q0);
    let mut plant = plant_fmu.instantiate("plant").unwrap();
    plant.setup_experiment(0.0, None).unwrap();
    plant.enter_initialization_mode().unwrap();
    plant.exit_initialization_mode().unwrap();
    let tau_vrs = plant_fmu
        .table()
        .require_array("tau", 6, Causality::Input)
        .unwrap();
    plant.set_real(&tau_vrs, g0.as_slice(), "tau").unwrap();
    let mut t = 0.0;
    c.bench_function("fmi/plant_do_step_1ms", |b| {
        b.iter(|| {
            plant.do_step(t, H).unwrap();
            t += H;
        })
    });

    let mut controller = controller_fmu.instantiate("controller").unwrap();
    controller.setup_experiment(0.0, None).unwrap();
    controller.enter_initialization_mode().unwrap();
    controller.exit_initialization_mode().unwrap();
    let mut tc = 0.0;
    c.bench_function("fmi/controller_do_step", |b| {
        b.iter(|| {
            controller.do_step(tc, H).unwrap();
            tc += H;
        })
    });

    // The data exchange of one communication point: plant q, qd → controller; tau → plant.
    let pt = plant_fmu.table();
    let ct = controller_fmu.table();
    let mut from = pt.require_array("q", 6, Causality::Output).unwrap();
    from.extend(pt.require_array("qd", 6, Causality::Output).unwrap());
    let mut to = ct.require_array("q", 6, Causality::Input).unwrap();
    to.extend(ct.require_array("qd", 6, Causality::Input).unwrap());
    let tau_out = ct.require_array("tau", 6, Causality::Output).unwrap();
    let mut state = [0.0; 12];
    let mut tau = [0.0; 6];
    c.bench_function("fmi/exchange_q_qd_tau", |b| {
        b.iter(|| {
            plant.get_real(&from, &mut state, "q, qd").unwrap();
            controller
                .set_real(&to, black_box(&state), "q, qd")
                .unwrap();
            controller.get_real(&tau_out, &mut tau, "tau").unwrap();
            plant.set_real(&tau_vrs, black_box(&tau), "tau").unwrap();
        })
    });
    // Its parts: one fmi2GetReal and one fmi2SetReal of 12 values.
    c.bench_function("fmi/get_real_12", |b| {
        b.iter(|| {
            plant
                .get_real(&from, black_box(&mut state), "q, qd")
                .unwrap()
        })
    });
    c.bench_function("fmi/set_real_12", |b| {
        b.iter(|| {
            controller
                .set_real(&to, black_box(&state), "q, qd")
                .unwrap()
        })
    });
    // Leave the plant holding gravity again.
    plant.set_real(&tau_vrs, g0.as_slice(), "tau").unwrap();

    // The core, on the same models as the FMUs build (native instances, same parameters).
    let exp = Experiment::new(6.0, H).unwrap();
    let (ps, cs) = fault_case_1();
    let (mut p, mut ctl) = Native::new().build(&exp, &ps, &cs).unwrap();
    let mut tp = 0.0;
    c.bench_function("core/plant_step_1ms", |b| {
        b.iter(|| {
            p.step(tp, H, black_box(&g0)).unwrap();
            tp += H;
        })
    });
    let mut tu = 0.0;
    let qd0 = Vec6::zeros();
    c.bench_function("core/controller_update", |b| {
        b.iter(|| {
            black_box(ctl.update(tu, black_box(&q0), &qd0).unwrap());
            tu += H;
        })
    });
    let qs: Vec<Vec6> = (0..64).map(|k| q0.add_scalar(1e-3 * k as f64)).collect();
    let v = Vec6::repeat(0.1);
    let mut i = 0usize;
    c.bench_function("core/forward_dynamics_x4", |b| {
        b.iter(|| {
            for _ in 0..4 {
                i = (i + 1) & 63;
                black_box(forward_dynamics(
                    &model,
                    &mut data,
                    black_box(&qs[i]),
                    &v,
                    &g0,
                ));
            }
        })
    });
}

fn whole_run(c: &mut Criterion) {
    let (plant_path, controller_path) = fmu_paths();
    let master = Master::load(&plant_path, &controller_path).unwrap();
    let exp = Experiment::new(6.0, H).unwrap();
    let (ps, cs) = fault_case_1();
    let mut g = c.benchmark_group("run");
    g.sample_size(10).measurement_time(Duration::from_secs(15));
    g.bench_function("fmu_master_paper_fault1_6s", |b| {
        b.iter(|| {
            let mut last = 0.0;
            master
                .run(&exp, &ps, &cs, |row| {
                    last = row[1];
                    Ok(())
                })
                .unwrap();
            black_box(last)
        })
    });
    let native = Native::new();
    g.bench_function("native_paper_fault1_6s", |b| {
        b.iter(|| {
            let mut last = 0.0;
            native
                .run(&exp, &ps, &cs, |row| {
                    last = row[1];
                    Ok(())
                })
                .unwrap();
            black_box(last)
        })
    });
    g.bench_function("fmu_load_both", |b| {
        b.iter(|| black_box(Master::load(&plant_path, &controller_path).unwrap()))
    });
    g.finish();
}

/// `puma-logger serve` on a free port, recording into `rrd`; returns the process and its
/// address (read from its "listening on" line). None when the sidecar is not built.
fn sidecar(rrd: &std::path::Path) -> Option<(std::process::Child, String)> {
    let bin = target_dir().join("release").join("puma-logger");
    if !bin.is_file() {
        return None;
    }
    let mut child = Command::new(bin)
        .args(["serve", "--listen", "127.0.0.1:0", "--save"])
        .arg(rrd)
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let found = lines.by_ref().map_while(Result::ok).find_map(|l| {
        l.split_once("listening on ")
            .map(|(_, a)| a.split(',').next().unwrap_or(a).trim().to_string())
    });
    let Some(addr) = found else {
        let _ = child.kill();
        let _ = child.wait();
        return None;
    };
    // Keep draining stderr so the sidecar never blocks on a full pipe.
    std::thread::spawn(move || lines.for_each(drop));
    Some((child, addr))
}

fn with_telemetry(list: &[Assignment], addr: &str) -> Vec<Assignment> {
    let mut v = list.to_vec();
    v.push(Assignment::parse(&format!("telemetry={addr}")).unwrap());
    v
}

fn telemetry_run(c: &mut Criterion) {
    let (plant_path, controller_path) = fmu_paths();
    let master = Master::load(&plant_path, &controller_path).unwrap();
    let exp = Experiment::new(6.0, H).unwrap();
    let (ps, cs) = fault_case_1();
    let run = |ps: &[Assignment], cs: &[Assignment]| {
        master.run(&exp, ps, cs, |_| Ok(())).unwrap();
    };
    let mut g = c.benchmark_group("run");
    g.sample_size(10).measurement_time(Duration::from_secs(15));
    g.bench_function("fmu_master_telemetry_discard", |b| {
        b.iter_custom(|n| {
            (0..n)
                .map(|_| {
                    let (addr, server) = discard::spawn(2).unwrap();
                    let t0 = Instant::now();
                    run(&with_telemetry(&ps, &addr), &with_telemetry(&cs, &addr));
                    let dt = t0.elapsed();
                    assert_eq!(server.join().unwrap(), Ok(vec![6001, 6001]));
                    dt
                })
                .sum()
        })
    });
    let rrd = target_dir().join("bench-telemetry.rrd");
    let probe = sidecar(&rrd).map(|(mut c, _)| {
        let _ = c.kill();
        c.wait()
    });
    if probe.is_some() {
        g.bench_function("fmu_master_telemetry_sidecar", |b| {
            b.iter_custom(|n| {
                (0..n)
                    .map(|_| {
                        let (mut child, addr) = sidecar(&rrd).unwrap();
                        let t0 = Instant::now();
                        run(&with_telemetry(&ps, &addr), &with_telemetry(&cs, &addr));
                        let dt = t0.elapsed();
                        child.wait().unwrap();
                        dt
                    })
                    .sum()
            })
        });
    } else {
        eprintln!(
            "run/fmu_master_telemetry_sidecar skipped: build the sidecar (cargo build --release -p puma-logger)"
        );
    }
    g.finish();
    let _ = std::fs::remove_file(rrd);
}

/// Telemetry's cost to the Rust master, measured in pairs: each round runs the paper run
/// without telemetry and into the decode-only receiver back to back (in alternating
/// order), and the summary is the median of the rounds' ratios. On a shared VM whose speed
/// drifts by ±20 % within minutes, separate criterion groups minutes apart compare two
/// different machines; a pair compares two runs under the same conditions.
fn paired_summary() {
    let (plant_path, controller_path) = fmu_paths();
    let master = Master::load(&plant_path, &controller_path).unwrap();
    let exp = Experiment::new(6.0, H).unwrap();
    let (ps, cs) = fault_case_1();
    let off = || {
        let t0 = Instant::now();
        master.run(&exp, &ps, &cs, |_| Ok(())).unwrap();
        t0.elapsed()
    };
    let on = || {
        let (addr, server) = discard::spawn(2).unwrap();
        let (p, c) = (with_telemetry(&ps, &addr), with_telemetry(&cs, &addr));
        let t0 = Instant::now();
        master.run(&exp, &p, &c, |_| Ok(())).unwrap();
        let dt = t0.elapsed();
        assert_eq!(server.join().unwrap(), Ok(vec![6001, 6001]));
        dt
    };
    const ROUNDS: usize = 101;
    let (mut offs, mut ons, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..ROUNDS + 1 {
        let (a, b) = if k % 2 == 0 {
            let a = off();
            (a, on())
        } else {
            let b = on();
            (off(), b)
        };
        if k > 0 {
            // Round 0 warms the caches and the receiver's code paths.
            offs.push(a.as_secs_f64());
            ons.push(b.as_secs_f64());
            ratios.push(b.as_secs_f64() / a.as_secs_f64());
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!();
    println!(
        "summary ({ROUNDS} interleaved pairs): Rust master {:.1} ms without telemetry, {:.1} ms into a receiver that only decodes; telemetry cost (median of the pairs' ratios) {:+.1} % (quartiles {:+.1} % … {:+.1} %)",
        1e3 * median(&mut offs),
        1e3 * median(&mut ons),
        100.0 * (median(&mut ratios) - 1.0),
        100.0 * (ratios[ROUNDS / 4] - 1.0),
        100.0 * (ratios[3 * ROUNDS / 4] - 1.0),
    );
}

criterion_group!(benches, steps, whole_run, telemetry_run);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    paired_summary();
}
