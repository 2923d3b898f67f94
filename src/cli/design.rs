//! `dss-nn design`: the LQR/Kalman design of a scenario, `bode.csv`, `design.json` and
//! (unless `--no-plots`) the Bode plots of `K_y`, `K_d` (`bode-K.png`, `bode-K.svg`, Fig. 6)
//! on a dense log grid of 400 points over the requested frequency span; with
//! `scenario.resolved.toml`, `run.json` ([`super::provenance`]) and the folder's
//! `manifest.txt`, committed together through the one write path ([`super::write`]).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use nalgebra::Complex;

use dss_nn::sim::Setup;
use dss_nn::sim::files::{self, BodeEntry};

use super::provenance;
use super::scenario::{Overrides, load};
use super::write::Outputs;

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// Designs the controller and writes `bode.csv`, `design.json`, the Bode plots (if
/// `plots`), the exported controllers (if `export`, see `dss_nn::export`) and, unless
/// `quiet`, a summary on stdout.
pub fn cmd_design(
    path: &Path,
    overrides: &Overrides,
    out: Option<PathBuf>,
    freq_hz: Option<Vec<f64>>,
    quiet: bool,
    plots: bool,
    export: Option<PathBuf>,
) -> Result<()> {
    let freqs = match freq_hz {
        Some(f) => {
            if f.is_empty() || f.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                bail!("--freq-hz: frequencies must be finite and > 0, got {f:?}");
            }
            f
        }
        None => log_grid(0.1, 100.0, 61),
    };
    let (sc, setup) = load(path, overrides)?;
    let omega: Vec<f64> = freqs
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    let resp = |name: &str, sys: &dss_nn::lti::StateSpace| {
        sys.freq_response(&omega)
            .with_context(|| format!("frequency response of {name}"))
    };
    let ky = resp("K_y", &setup.design().k_y())?;
    let kd = resp("K_d", &setup.design().k_d())?;
    let g1 = resp("G1", setup.plant().g1())?;
    let gu = resp("Gu", &setup.plant().gu()?)?;
    let bode = files::bode_csv(
        &freqs,
        &[
            BodeEntry {
                system: "K_y",
                response: &ky,
            },
            BodeEntry {
                system: "K_d",
                response: &kd,
            },
            BodeEntry {
                system: "G1",
                response: &g1,
            },
            BodeEntry {
                system: "Gu",
                response: &gu,
            },
        ],
    )?;
    let margins = dss_nn::design::LoopMargins::new(setup.plant(), setup.design())
        .context("stability margins of the design")?;
    let discrete_margins = match &setup.discrete() {
        Some(dd) => Some(
            dss_nn::design::LoopMargins::of_discrete(dd)
                .context("stability margins of the discrete design")?,
        ),
        None => None,
    };
    let comparison = match &setup.discrete() {
        Some(dd) => Some(sampled_comparison(&setup, dd)?),
        None => None,
    };
    let json = design_json(
        &setup,
        &margins,
        discrete_margins.as_ref(),
        comparison.as_ref(),
    )?;
    let dir = out.unwrap_or_else(|| sc.output_dir().join("design"));
    let mut out = Outputs::open(&dir)?;
    out.put("bode.csv", bode)?;
    out.put("design.json", json)?;
    if plots {
        let (lo, hi) = freqs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
                (a.min(*f), b.max(*f))
            });
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            (lo / 10.0, lo * 10.0)
        };
        let dense = log_grid(lo, hi, 400);
        let omega: Vec<f64> = dense
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        let ky = setup
            .design()
            .k_y()
            .freq_response(&omega)
            .context("frequency response of K_y")?;
        let kd = setup
            .design()
            .k_d()
            .freq_response(&omega)
            .context("frequency response of K_d")?;
        let fig = dss_nn::plot::bode_figure(&dense, &ky, &kd)?;
        out.put("bode-K.png", fig.render_png().context("plot bode-K")?)?;
        out.put("bode-K.svg", fig.render_svg().context("plot bode-K")?)?;
    }
    out.put(provenance::RESOLVED, provenance::resolved_text(&sc)?)?;
    out.put(
        provenance::RUN_JSON,
        provenance::run_json("design", Some((path, &sc)))?,
    )?;
    out.commit()?;
    if let Some(export) = &export {
        // the controllers that run and a component plant's numerical substructure
        // (src/export: JSON + CSVs, read back by from_export and the C API); the rows a
        // target cannot run are named, not fatal
        let report = dss_nn::export::write_export_rows(&setup, &sc.controllers, export)
            .with_context(|| format!("exporting the controllers to {}", export.display()))?;
        for (kind, why) in &report.skipped {
            eprintln!(
                "note: `{}` not exported ({why}); choose the exported rows with --controllers",
                kind.id()
            );
        }
        if !quiet {
            let ids: Vec<&str> = report.exported.iter().map(|k| k.id()).collect();
            println!(
                "exported {}{} -> {}",
                ids.join(", "),
                if report.substructure {
                    " and the numerical substructure"
                } else {
                    ""
                },
                export.display()
            );
        }
    }
    if quiet {
        return Ok(());
    }

    let cl = &setup.closed_loop();
    let poles = cl.poles();
    let slow = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
    let fast = poles.iter().map(|p| p.re).fold(f64::INFINITY, f64::min);
    let aug = setup.design().augmented();
    println!("scenario {} -> {}", sc.name, dir.display());
    println!(
        "augmented system (36): {} states (x0 {}, x1 {}, x2 {}); closed loop (12): {} states",
        aug.n_states(),
        aug.block_sizes[0],
        aug.block_sizes[1],
        aug.block_sizes[2],
        cl.n_states()
    );
    match &setup.discrete() {
        None => println!(
            "closed-loop poles: slowest real part {slow:.4} rad/s, fastest {fast:.4} rad/s (Assumption 1 holds)"
        ),
        Some(dd) => {
            let largest = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
            println!(
                "discrete, delay-aware design at {} s with {} samples of input delay: closed loop (12) discrete, largest pole modulus {largest:.6} (Assumption 1 holds); K_y, K_d, bode.csv and the poles below are those of the continuous reference design",
                dss_nn::config::human(dd.ts()),
                dd.delay_samples()
            );
        }
    }
    println!(
        "matching condition P B_u = C^T F^T: relative residual {:.3e}{}",
        setup.f().residual,
        if setup.f().residual > 0.1 {
            " (large: the condition is not met; F only sets the gradient direction of (18))"
        } else {
            ""
        }
    );
    match &discrete_margins {
        None => print!("{}", files::margins_summary(&margins)),
        Some(m) => {
            println!("continuous reference design:");
            print!("{}", files::margins_summary(&margins));
            println!("discrete, delay-aware design (the loop that runs, up to Nyquist):");
            print!("{}", files::margins_summary(m));
        }
    }
    if let (Some(c), Some(dd)) = (&comparison, &setup.discrete()) {
        print!("{}", comparison_summary(c));
        // y[k + 1] = C Φ^k Γ_d d[0] for k <= delay: before any control reaches the plant
        let pb = dd.lq_problem();
        let mut m = pb.gamma_d.clone();
        let mut fixed = Vec::new();
        for _ in 0..=dd.delay_samples() {
            fixed.push(format!("{:.4}", (&pb.c * &m).singular_values().max()));
            m = &pb.phi * m;
        }
        println!(
            "  d -> y pulse response, first {} samples (the same for every causal controller), sigma_max: {}",
            fixed.len(),
            fixed.join(" ")
        );
    }
    Ok(())
}

/// Frequencies (Hz) at which the summary gives the largest singular value of `d -> y`.
const GAIN_FREQS_HZ: [f64; 6] = [0.0, 2.0, 10.0, 20.0, 50.0, 100.0];

/// One controller on the discrete design's sampled problem (`design::SampledLqProblem`).
struct Evaluated {
    name: &'static str,
    cost: f64,
    pulse_cost: f64,
    h2: f64,
    gains: Vec<f64>,
}

/// The discrete design's controller and the ZOH-discretized continuous one, both on the
/// discrete design's sampled model with its delay: the design's own cost (noise), its cost
/// of `d` pulses, the H2 norm of `d -> y` and the largest singular value of `d -> y` at
/// [`GAIN_FREQS_HZ`].
fn sampled_comparison(
    setup: &Setup,
    dd: &dss_nn::design::DiscreteLqgDesign,
) -> Result<Vec<Evaluated>> {
    let pb = dd.lq_problem();
    let cont = setup
        .design()
        .discretize(dd.ts())
        .context("ZOH of the continuous design")?;
    let omega: Vec<f64> = GAIN_FREQS_HZ
        .iter()
        .map(|f| 2.0 * std::f64::consts::PI * f)
        .collect();
    [
        ("discrete, delay-aware", dd.controller()),
        ("continuous, ZOH", cont),
    ]
    .into_iter()
    .map(|(name, ctrl)| {
        let what = || format!("{name} controller on the sampled design problem");
        let gains = pb
            .g_yd(&ctrl)
            .with_context(what)?
            .freq_response(&omega)
            .with_context(what)?
            .into_iter()
            .map(|g| g.singular_values().max())
            .collect();
        Ok(Evaluated {
            name,
            cost: pb.lq_cost(&ctrl).with_context(what)?.total,
            pulse_cost: pb.d_pulse_cost(&ctrl).with_context(what)?.total,
            h2: pb.h2_d_to_y(&ctrl).with_context(what)?,
            gains,
        })
    })
    .collect()
}

fn comparison_summary(c: &[Evaluated]) -> String {
    let mut s = String::from(
        "on the discrete design's sampled model (its delay, noise and exact sampled cost):\n",
    );
    for e in c {
        let gains: Vec<String> = e.gains.iter().map(|g| format!("{g:.4}")).collect();
        s += &format!(
            "  {}: own cost {:.6e} per sample, d-pulse cost {:.6e}, H2 d->y {:.6}, sigma_max(d->y) at {:?} Hz: {}\n",
            e.name,
            e.cost,
            e.pulse_cost,
            e.h2,
            GAIN_FREQS_HZ,
            gains.join(" ")
        );
    }
    s
}

fn cplx(v: &[Complex<f64>]) -> serde_json::Value {
    serde_json::Value::Array(v.iter().map(|c| serde_json::json!([c.re, c.im])).collect())
}

fn mat(m: &nalgebra::DMatrix<f64>) -> serde_json::Value {
    serde_json::Value::Array(
        (0..m.nrows())
            .map(|i| serde_json::json!((0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<_>>()))
            .collect(),
    )
}

fn design_json(
    setup: &Setup,
    margins: &dss_nn::design::LoopMargins,
    discrete_margins: Option<&dss_nn::design::LoopMargins>,
    comparison: Option<&Vec<Evaluated>>,
) -> Result<String> {
    let aug = setup.design().augmented();
    let cl = &setup.closed_loop();
    let mut poles = cl.poles().to_vec();
    poles.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    let v = serde_json::json!({
        "scenario": setup.scenario().name,
        "sample_time_s": setup.scenario().sample_time,
        "dimensions": {
            "augmented_states": aug.n_states(),
            "block_states": {"x0": aug.block_sizes[0], "x1": aug.block_sizes[1], "x2": aug.block_sizes[2]},
            "closed_loop_states": cl.n_states(),
            "inputs_u": aug.n_inputs(), "excitations_d": aug.n_excitations(), "outputs_y": aug.n_outputs(),
        },
        "closed_loop_poles": cplx(&poles),
        "lqr_poles": cplx(setup.design().lqr_poles()),
        "kalman_poles": cplx(setup.design().kalman_poles()),
        "matching_residual": setup.f().residual,
        "realization_dependent": {
            "note": "K, L and F depend on the state coordinates of the blocks; the frequency responses of K_y, K_d and the poles do not",
            "K": mat(setup.design().k()),
            "L": mat(setup.design().l()),
            "F": mat(&setup.f().f),
        },
    });
    let mut v = v;
    if let Some(dd) = &setup.discrete() {
        // the design that runs; the keys above stay those of the continuous reference
        // design, except `closed_loop_poles`, which are the z-plane poles of the loop that runs
        v["discrete_design"] = serde_json::json!({
            "note": "[design] method = \"discrete\": the controller that runs; closed_loop_poles above are its z-plane poles",
            "sample_time_s": dd.ts(),
            "delay_samples": dd.delay_samples(),
            "lqr_poles_z": cplx(dd.lqr_poles()),
            "kalman_poles_z": cplx(dd.kalman_poles()),
            "K": mat(dd.k()),
            "L_predictor": mat(dd.l()),
        });
    }
    if let Some(c) = comparison {
        v["discrete_design"]["sampled_comparison"] = serde_json::json!({
            "note": "both controllers on the discrete design's sampled model with its delay: cost = stationary E[x'Qx + 2x'Nu + u'Ru] per sample under the design's noise; d_pulse_cost = that cost summed over unit pulses of each d channel; h2_d_to_y with unit-variance white d per channel; sigma_max_d_to_y at freq_hz",
            "freq_hz": GAIN_FREQS_HZ,
            "controllers": c.iter().map(|e| serde_json::json!({
                "controller": e.name,
                "cost": e.cost,
                "d_pulse_cost": e.pulse_cost,
                "h2_d_to_y": e.h2,
                "sigma_max_d_to_y": e.gains,
            })).collect::<Vec<_>>(),
        });
    }
    if serde_json::to_string(&v)?.contains("null") {
        bail!("design.json would contain a non-finite value (serialized as null)");
    }
    // `margins` writes infinities as null on purpose (and refuses NaN itself).
    v["margins"] = files::margins_json(margins)?;
    if let Some(m) = discrete_margins {
        v["discrete_design"]["margins"] = files::margins_json(m)?;
    }
    Ok(serde_json::to_string_pretty(&v)? + "\n")
}
