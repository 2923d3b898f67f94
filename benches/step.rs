use std::hint::black_box;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};


#[inline]
fn mv(y: &mut [f64], a: &[f64], x: &[f64], acc: bool) {
    let m = y.len();
    let mut cols = a.chunks_exact(m).zip(x);
    if !acc {
        if let Some((col, &v)) = cols.next() {
            for (yi, ai) in y.iter_mut().zip(col) { *yi = ai * v; }
        }
    }
    for (col, &v) in cols {
        for (yi, ai) in y.iter_mut().zip(col) { *yi = ai * v + *yi; }
    }
}

/// Column-axpy order, 4 columns per pass (same per-entry operation order as one at a time).
#[inline]
fn mv4(y: &mut [f64], a: &[f64], x: &[f64], acc: bool) {
    let m = y.len();
    let n = x.len();
    let mut j = 0;
    if !acc {
        if n == 0 { y.fill(0.0); return; }
        let col = &a[..m];
        let v = x[0];
        for (yi, ai) in y.iter_mut().zip(col) { *yi = ai * v; }
        j = 1;
    }
    while j + 4 <= n {
        let (c0, c1, c2, c3) = (&a[j*m..(j+1)*m], &a[(j+1)*m..(j+2)*m], &a[(j+2)*m..(j+3)*m], &a[(j+3)*m..(j+4)*m]);
        let (v0, v1, v2, v3) = (x[j], x[j+1], x[j+2], x[j+3]);
        for i in 0..m {
            let mut t = y[i];
            t = c0[i] * v0 + t;
            t = c1[i] * v1 + t;
            t = c2[i] * v2 + t;
            t = c3[i] * v3 + t;
            y[i] = t;
        }
        j += 4;
    }
    while j < n {
        let col = &a[j*m..(j+1)*m];
        let v = x[j];
        for (yi, ai) in y.iter_mut().zip(col) { *yi = ai * v + *yi; }
        j += 1;
    }
}

fn bench(c: &mut Criterion) {
    let f = |i: usize, j: usize| ((i * 7 + j * 3) % 11) as f64 * 0.01 - 0.05;
    // controller 16
    let a = DMatrix::from_fn(16, 16, f);
    let bd = DMatrix::from_fn(16, 2, f);
    let by = DMatrix::from_fn(16, 2, f);
    let cc = DMatrix::from_fn(2, 16, f);
    let mut x = DVector::from_fn(16, |i, _| i as f64 * 0.1);
    let mut xn = DVector::zeros(16);
    let mut u = DVector::zeros(2);
    let d = DVector::from_element(2, 0.1);
    let y = DVector::from_element(2, 0.2);
    c.bench_function("kernel/ctrl16/dmatrix", |b| b.iter(|| {
        u.gemv(1.0, &cc, &x, 0.0);
        xn.gemv(1.0, &a, &x, 0.0);
        xn.gemv(1.0, &bd, black_box(&d), 1.0);
        xn.gemv(1.0, &by, black_box(&y), 1.0);
        std::mem::swap(&mut x, &mut xn);
        black_box(&u);
    }));
    let sa = SMatrix::<f64, 16, 16>::from_fn(f);
    let sbd = SMatrix::<f64, 16, 2>::from_fn(f);
    let sby = SMatrix::<f64, 16, 2>::from_fn(f);
    let scc = SMatrix::<f64, 2, 16>::from_fn(f);
    let mut sx = SVector::<f64, 16>::from_fn(|i, _| i as f64 * 0.1);
    let mut sxn = SVector::<f64, 16>::zeros();
    let mut su = SVector::<f64, 2>::zeros();
    let sd = SVector::<f64, 2>::from_element(0.1);
    let sy = SVector::<f64, 2>::from_element(0.2);
    c.bench_function("kernel/ctrl16/smatrix", |b| b.iter(|| {
        su.gemv(1.0, &scc, &sx, 0.0);
        sxn.gemv(1.0, &sa, &sx, 0.0);
        sxn.gemv(1.0, &sbd, black_box(&sd), 1.0);
        sxn.gemv(1.0, &sby, black_box(&sy), 1.0);
        std::mem::swap(&mut sx, &mut sxn);
        black_box(&su);
    }));
    let oa = DMatrix::from_fn(32, 32, f);
    let ob = DMatrix::from_fn(32, 6, f);
    let mut ox = DVector::from_fn(32, |i, _| i as f64 * 0.1);
    let mut oxn = DVector::zeros(32);
    let oi = DVector::from_element(6, 0.1);
    c.bench_function("kernel/obs32/dmatrix", |b| b.iter(|| {
        oxn.gemv(1.0, &oa, &ox, 0.0);
        oxn.gemv(1.0, &ob, black_box(&oi), 1.0);
        std::mem::swap(&mut ox, &mut oxn);
    }));
    let soa = SMatrix::<f64, 32, 32>::from_fn(f);
    let sob = SMatrix::<f64, 32, 6>::from_fn(f);
    let mut sox = SVector::<f64, 32>::from_fn(|i, _| i as f64 * 0.1);
    let mut soxn = SVector::<f64, 32>::zeros();
    let soi = SVector::<f64, 6>::from_element(0.1);
    c.bench_function("kernel/obs32/smatrix", |b| b.iter(|| {
        soxn.gemv(1.0, &soa, &sox, 0.0);
        soxn.gemv(1.0, &sob, black_box(&soi), 1.0);
        std::mem::swap(&mut sox, &mut soxn);
    }));

    c.bench_function("kernel/ctrl16/slice", |b| b.iter(|| {
        mv(u.as_mut_slice(), cc.as_slice(), x.as_slice(), false);
        mv(xn.as_mut_slice(), a.as_slice(), x.as_slice(), false);
        mv(xn.as_mut_slice(), bd.as_slice(), black_box(d.as_slice()), true);
        mv(xn.as_mut_slice(), by.as_slice(), black_box(y.as_slice()), true);
        std::mem::swap(&mut x, &mut xn);
        black_box(&u);
    }));
    c.bench_function("kernel/obs32/slice", |b| b.iter(|| {
        mv(oxn.as_mut_slice(), oa.as_slice(), ox.as_slice(), false);
        mv(oxn.as_mut_slice(), ob.as_slice(), black_box(oi.as_slice()), true);
        std::mem::swap(&mut ox, &mut oxn);
    }));

    c.bench_function("kernel/ctrl16/slice4", |b| b.iter(|| {
        mv4(u.as_mut_slice(), cc.as_slice(), x.as_slice(), false);
        mv4(xn.as_mut_slice(), a.as_slice(), x.as_slice(), false);
        mv4(xn.as_mut_slice(), bd.as_slice(), black_box(d.as_slice()), true);
        mv4(xn.as_mut_slice(), by.as_slice(), black_box(y.as_slice()), true);
        std::mem::swap(&mut x, &mut xn);
        black_box(&u);
    }));
    c.bench_function("kernel/obs32/slice4", |b| b.iter(|| {
        mv4(oxn.as_mut_slice(), oa.as_slice(), ox.as_slice(), false);
        mv4(oxn.as_mut_slice(), ob.as_slice(), black_box(oi.as_slice()), true);
        std::mem::swap(&mut ox, &mut oxn);
    }));
}
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
