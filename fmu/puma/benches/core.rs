//! Criterion benchmarks of the core algorithms, named as the Pinocchio comparison expects:
//! `cargo bench -p puma -- --output-format bencher`.
//!
//! Inputs mirror ../shared/bench/bench.cpp: q = (0.1 … 0.6) shifted by 1e-3·k for k in
//! 0..64 (so nothing is hoisted), v = −q, a = 2q, tau = rnea(q, v, a), 2.5 kg payload.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use puma::control::{DesignSpec, LinearSource, TUNED_POLE_PAIRS, poles_from_pairs};
use puma::derivatives::linearize;
use puma::dynamics::{forward_dynamics, mass_matrix, rnea};
use puma::integrate::rk4_step;
use puma::place::place_poles;
use puma::{Data, Model, Vec6};

fn inputs() -> (Vec<Vec6>, Vec6, Vec6, Vec6) {
    let q = Vec6::new(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
    let qs = (0..64).map(|k| q.add_scalar(1e-3 * k as f64)).collect();
    let model = Model::puma560();
    let mut data = Data::new(&model);
    let tau = rnea(&model, &mut data, &q, &(-q), &(q * 2.0));
    (qs, -q, q * 2.0, tau)
}

fn bench(c: &mut Criterion) {
    let model = Model::puma560();
    let mut data = Data::new(&model);
    let (qs, v, a, tau) = inputs();
    let mut i = 0usize;
    let mut next = move || {
        i = (i + 1) & 63;
        i
    };
    c.bench_function("rnea", |b| {
        b.iter(|| rnea(&model, &mut data, black_box(&qs[next()]), &v, &a))
    });
    c.bench_function("forward_dynamics", |b| {
        b.iter(|| forward_dynamics(&model, &mut data, black_box(&qs[next()]), &v, &tau))
    });
    c.bench_function("mass_matrix", |b| {
        b.iter(|| mass_matrix(&model, &mut data, black_box(&qs[next()])))
    });
    c.bench_function("linearize", |b| {
        b.iter(|| linearize(&model, &mut data, black_box(&qs[next()]), &v, &a))
    });
    let ss = DesignSpec::paper_point(2.5, LinearSource::Rne, poles_from_pairs(&TUNED_POLE_PAIRS))
        .linear_model(&model)
        .unwrap()
        .state_space()
        .unwrap();
    let poles = poles_from_pairs(&TUNED_POLE_PAIRS);
    c.bench_function("place_poles", |b| {
        b.iter(|| place_poles(black_box(&ss.a), &ss.b, &poles).unwrap())
    });
    c.bench_function("rk4_step", |b| {
        b.iter(|| {
            let q = &qs[next()];
            rk4_step(0.0, 1e-3, black_box(q), &v, |_, q, v| {
                forward_dynamics(&model, &mut data, q, v, &tau)
            })
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
