//! Law (32) (Theorem 2) studied where the README's conclusion needs it (issue 19): the exact
//! sampling of (28), the state sources, the matched DSS `configs/matched.toml` (residuals of
//! Theorem 2's assumptions, laws (18) and (32) with the paper's and with tuned gains, learning
//! speed) and the state coordinates of (12). Every number of README "Reproducing the paper",
//! "Law (32) where Theorem 2's assumptions hold", comes from this program.
//!
//! ```text
//! cargo run --release --example law32_study            # everything (a few minutes on 2 cores)
//! cargo run --release --example law32_study -- filters sources matched coordinates
//! ```
//!
//! Learning time: the first `t` from which the running RMS of `‖y‖` (from t = 0) stays below
//! 10 % of LQR's, and the same over a trailing 1 s window
//! (`dss_nn::sim::metrics::learning_time`).

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use rayon::prelude::*;

use dss_nn::controller::ControllerKind;
use dss_nn::controller::StateEstimate;
use dss_nn::design::{FChoice, Realization};
use dss_nn::nn::{EModLaw, MatrixFilter, ParamErrorLaw};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use dss_nn::sim::metrics::{ise, learning_time};
use dss_nn::sim::{Quiet, RunResult, RunStatus, run_controller};

fn config(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("configs")
        .join(format!("{name}.toml"))
}

fn load(name: &str) -> Result<Scenario> {
    Ok(Scenario::load(&config(name))?)
}

/// One run of `kind` on `sc`.
fn run(sc: &Scenario, kind: ControllerKind) -> Result<RunResult> {
    sc.validate()?;
    let setup = Setup::new(sc)?;
    let signal = setup.signal()?;
    let mut truth = setup.truth()?;
    Ok(run_controller(
        &setup,
        kind,
        truth.as_mut(),
        signal.as_ref(),
        &mut Quiet,
    )?)
}

/// ISE total (m² s), `inf` for a run that stopped early.
fn ise_total(r: &RunResult) -> f64 {
    match r.status {
        RunStatus::Completed => r.trace.y.iter().map(|c| ise(c, r.trace.ts)).sum(),
        RunStatus::Diverged { .. } | RunStatus::LimitExceeded { .. } => f64::INFINITY,
    }
}

/// Learning time against `lqr`: running RMS from t = 0, and over a trailing 1 s window.
fn learn(r: &RunResult, lqr: &RunResult) -> String {
    if r.status != RunStatus::Completed {
        return "diverged | diverged".into();
    }
    let one = |window| match learning_time(&r.trace.y, &lqr.trace.y, r.trace.ts, window, 0.1) {
        Ok(Some(t)) => format!("{t:.3} s"),
        Ok(None) => "not reached".into(),
        Err(e) => format!("({e})"),
    };
    format!("{} | {}", one(None), one(Some(1.0)))
}

fn filters() -> Result<()> {
    println!(
        "\n## Exact (28) against exponential Euler: law (32), paper gains, ISE total (m² s)\n"
    );
    println!("| scenario | `lqr` | exponential Euler | exact | exact / exponential Euler |");
    println!("|---|---|---|---|---|");
    for name in ["paper", "nominal", "matched"] {
        let mut sc = load(name)?;
        let lqr = ise_total(&run(&sc, ControllerKind::Lqr)?);
        let mut out = Vec::new();
        for mf in [MatrixFilter::ExponentialEuler, MatrixFilter::Exact] {
            sc.nn.param_error.matrix_filter = mf;
            out.push(ise_total(&run(&sc, ControllerKind::LqrNnParamError)?));
        }
        println!(
            "| `{name}.toml` | {lqr:.4e} | {:.4e} | {:.4e} | {:.4} |",
            out[0],
            out[1],
            out[1] / out[0]
        );
    }
    Ok(())
}

fn sources() -> Result<()> {
    println!("\n## State sources of law (32): ISE total (m² s), paper gains\n");
    println!(
        "| scenario | `lqr` | `lqr-nn-emod` | (32) `observer` | (32) `model-state` | (32) `true-state` |"
    );
    println!("|---|---|---|---|---|---|");
    for name in ["paper", "nominal", "matched"] {
        let mut sc = load(name)?;
        let lqr = ise_total(&run(&sc, ControllerKind::Lqr)?);
        let emod = ise_total(&run(&sc, ControllerKind::LqrNnEmod)?);
        let mut cells = Vec::new();
        for est in [
            StateEstimate::Observer,
            StateEstimate::ModelState,
            StateEstimate::TrueState,
        ] {
            sc.nn.state_estimate = est;
            cells.push(match sc.check_state_estimate() {
                Ok(()) => format!(
                    "{:.4e}",
                    ise_total(&run(&sc, ControllerKind::LqrNnParamError)?)
                ),
                Err(_) => "refused".into(),
            });
        }
        println!(
            "| `{name}.toml` | {lqr:.4e} | {emod:.4e} | {} | {} | {} |",
            cells[0], cells[1], cells[2]
        );
    }
    let mut sc = load("paper")?;
    sc.nn.state_estimate = StateEstimate::TrueState;
    if let Err(e) = sc.validate() {
        println!("\n`paper.toml` with `true-state`: {e}");
    }
    Ok(())
}

fn residuals(name: &str) -> Result<()> {
    let sc = load(name)?;
    let setup = Setup::new(&sc)?;
    for realization in [Realization::Physical, Realization::Balanced] {
        let lc = setup.closed_loop().law_coordinates(realization)?;
        let (_, f_id) = lc.matching(&FChoice::Identity { gain: 1.0 })?;
        let (_, f_ls) = lc.matching(&FChoice::LeastSquares)?;
        let cond = match &lc.t {
            None => "1 (identity)".to_string(),
            Some(t) => {
                let sv = t.clone().svd(false, false).singular_values;
                format!("{:.2e}", sv.max() / sv.min())
            }
        };
        println!(
            "| `{name}.toml` | {realization:?} | {} | {cond} | {:.4} | {:.4} | {:.4} | {:.3e} |",
            lc.n_states(),
            lc.disturbance_residual(),
            f_id.residual,
            f_ls.residual,
            f_ls.f.norm()
        );
    }
    Ok(())
}

type Cell = (f64, f64, f64, RunResult); // (gamma, sigma, ISE, run)

/// The best run of a grid: ("γ = .., σ = ..", run), after printing the best ISE per `γ`
/// into `per_gamma` (one line per law).
fn best(label: &str, runs: Vec<Cell>, per_gamma: &mut Vec<String>) -> (String, RunResult) {
    let mut line = format!("| {label} |");
    for g in GAMMAS {
        let b = runs
            .iter()
            .filter(|c| c.0 == g)
            .min_by(|a, b| a.2.total_cmp(&b.2))
            .expect("a full grid");
        if b.2.is_finite() {
            line += &format!(" {:.2e} (σ {}) |", b.2, b.1);
        } else {
            line += " diverged |";
        }
    }
    per_gamma.push(line);
    let b = runs
        .into_iter()
        .min_by(|a, b| a.2.total_cmp(&b.2))
        .expect("a non-empty grid");
    (format!("γ = {}, σ = {}", b.0, b.1), b.3)
}

const GAMMAS: [f64; 10] = [1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1e3, 3e3, 1e4, 3e4];
// sigma = 0 (the pure gradient law, the same for both) is in both grids
const SIGMAS_18: [f64; 8] = [0.0, 2e-4, 2e-2, 2.0, 20.0, 200.0, 2e3, 2e4];
const SIGMAS_32: [f64; 8] = [0.0, 0.01, 0.1, 1.0, 10.0, 100.0, 1e3, 1e4];

fn grid18(sc: &Scenario) -> Vec<Cell> {
    let cells: Vec<(f64, f64)> = GAMMAS
        .iter()
        .flat_map(|&g| SIGMAS_18.iter().map(move |&s| (g, s)))
        .collect();
    cells
        .par_iter()
        .map(|&(gamma, sigma)| {
            let mut sc = sc.clone();
            sc.nn.emod = EModLaw { gamma, sigma };
            let r = run(&sc, ControllerKind::LqrNnEmod).expect("a valid grid cell");
            (gamma, sigma, ise_total(&r), r)
        })
        .collect()
}

fn grid32(sc: &Scenario) -> Vec<Cell> {
    let cells: Vec<(f64, f64)> = GAMMAS
        .iter()
        .flat_map(|&g| SIGMAS_32.iter().map(move |&s| (g, s)))
        .collect();
    cells
        .par_iter()
        .map(|&(gamma, sigma)| {
            let mut sc = sc.clone();
            sc.nn.param_error = ParamErrorLaw {
                gamma,
                sigma,
                ..sc.nn.param_error.clone()
            };
            let r = run(&sc, ControllerKind::LqrNnParamError).expect("a valid grid cell");
            (gamma, sigma, ise_total(&r), r)
        })
        .collect()
}

fn matched() -> Result<()> {
    println!("\n## How far (12) is from Theorem 2's assumptions\n");
    println!(
        "r_d = ‖B_d - B_u B_u⁺ B_d‖_F / ‖B_d‖_F; r_F = ‖P B_u - Cᵀ Fᵀ‖_F / ‖P B_u‖_F with Aᵀ P + P A = -I.\n"
    );
    println!(
        "| scenario | coordinates | states | cond(T) | r_d | r_F (F = I) | r_F (least squares) | ‖F_ls‖ |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    residuals("matched")?;
    residuals("paper")?;

    let base = load("matched")?;
    let lqr = run(&base, ControllerKind::Lqr)?;
    let lqr_ise = ise_total(&lqr);
    println!("\n## Laws (18) and (32) on `matched.toml` (LQR alone: ISE {lqr_ise:.4e} m² s)\n");
    println!(
        "Grid for each law: γ ∈ {GAMMAS:?} × σ ∈ {SIGMAS_18:?} (18) / {SIGMAS_32:?} (32); best ISE.\n"
    );
    println!(
        "| law | gains | ISE total (m² s) | vs `lqr` | learning time: running RMS < 10 % of LQR's | same, 1 s window |"
    );
    println!("|---|---|---|---|---|---|");
    let row = |law: &str, gains: &str, r: &RunResult| {
        let v = ise_total(r);
        println!(
            "| {law} | {gains} | {v:.4e} | {:.4} | {} |",
            v / lqr_ise,
            learn(r, &lqr)
        );
    };
    let paper18 = run(&base, ControllerKind::LqrNnEmod)?;
    row("(18)", "paper: γ = 30, σ = 2e-4", &paper18);
    let paper32 = run(&base, ControllerKind::LqrNnParamError)?;
    row("(32)", "paper: γ = 5.5, σ = 1, k = 1 ms, l = 100", &paper32);
    // (32) with (18)'s learning gain: the parameter-error term on top of the same gradient
    let mut same = base.clone();
    same.nn.param_error.gamma = 30.0;
    row(
        "(32)",
        "γ = 30 (as (18)), σ = 1",
        &run(&same, ControllerKind::LqrNnParamError)?,
    );
    let mut per_gamma = Vec::new();
    let cells18 = grid18(&base);
    // sigma = 0 is the gradient term alone, the same law for (18) and (32)
    let grad: Vec<Cell> = cells18.iter().filter(|c| c.1 == 0.0).cloned().collect();
    let (g0, r0) = best("gradient only (σ = 0)", grad, &mut per_gamma);
    row("gradient term only", &format!("tuned: {g0}"), &r0);
    let (g18, r18) = best("(18)", cells18, &mut per_gamma);
    row("(18)", &format!("tuned: {g18}"), &r18);
    for (est, rz) in [
        (StateEstimate::Observer, Realization::Physical),
        (StateEstimate::TrueState, Realization::Physical),
        (StateEstimate::Observer, Realization::Balanced),
        (StateEstimate::TrueState, Realization::Balanced),
    ] {
        let mut sc = base.clone();
        sc.nn.state_estimate = est;
        sc.nn.realization = rz;
        let label = format!("(32) {est:?}, {rz:?}");
        let (g32, r32) = best(&label, grid32(&sc), &mut per_gamma);
        row("(32)", &format!("tuned: {g32} ({est:?}, {rz:?})"), &r32);
    }
    println!("\nBest ISE (m² s) per γ over the σ grid:\n");
    let head: Vec<String> = GAMMAS.iter().map(|g| format!("γ = {g}")).collect();
    println!("| law | {} |", head.join(" | "));
    println!("|---|{}", "---|".repeat(GAMMAS.len()));
    for l in per_gamma {
        println!("{l}");
    }
    Ok(())
}

fn coordinates() -> Result<()> {
    println!(
        "\n## Law (32) in two realizations of (12): ISE total (m² s), paper gains, observer\n"
    );
    println!("| scenario | `lqr` | physical | balanced (minimal part) | balanced / physical |");
    println!("|---|---|---|---|---|");
    for name in ["paper", "nominal", "matched"] {
        let mut sc = load(name)?;
        let lqr = ise_total(&run(&sc, ControllerKind::Lqr)?);
        let mut out = Vec::new();
        for rz in [Realization::Physical, Realization::Balanced] {
            sc.nn.realization = rz;
            out.push(ise_total(&run(&sc, ControllerKind::LqrNnParamError)?));
        }
        println!(
            "| `{name}.toml` | {lqr:.4e} | {:.4e} | {:.4e} | {:.4} |",
            out[0],
            out[1],
            out[1] / out[0]
        );
    }
    // x -> c x (another length unit for every state, cond(T) = 1) is law (32) with
    // sigma -> c^2 sigma (design::coordinates; tests/nn/nn_filters.rs checks it)
    println!(
        "\n`paper.toml`, physical realization with every state in other units (`T = c I`, i.e. `σ → c² σ`):\n"
    );
    println!("| unit of the states | c | σ | ISE total (m² s) |");
    println!("|---|---|---|---|");
    let mut sc = load("paper")?;
    for (unit, c) in [("km", 1e-3), ("m (as built)", 1.0), ("mm", 1e3)] {
        sc.nn.param_error.sigma = c * c;
        let v = ise_total(&run(&sc, ControllerKind::LqrNnParamError)?);
        println!("| {unit} | {c} | {} | {v:.4e} |", c * c);
    }
    Ok(())
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let all = ["filters", "sources", "matched", "coordinates"];
    let parts: Vec<&str> = if args.is_empty() {
        all.to_vec()
    } else {
        args.iter().map(String::as_str).collect()
    };
    for p in parts {
        match p {
            "filters" => filters()?,
            "sources" => sources()?,
            "matched" => matched()?,
            "coordinates" => coordinates()?,
            other => bail!("unknown part `{other}`, expected one of {all:?}"),
        }
    }
    Ok(())
}
