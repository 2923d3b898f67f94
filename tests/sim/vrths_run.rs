//! The vRTHS benchmark run as ordinary scenarios (`configs/vrths-case*.toml`): the baseline
//! `pi-lead` reproduces the published case-1 row, the reference structure in the trace is the
//! unpartitioned structure's response, the ideal transfer system without noise and delay
//! makes the partitioned system the reference structure, and bad component input is refused
//! with the key.

use std::path::Path;

use dss_nn::controller::ControllerKind;
use dss_nn::lti::DiscreteBlock;
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use dss_nn::sim::criteria::Criteria;
use dss_nn::sim::{Quiet, RunStatus, run_controller};

use super::common::scenario;

fn configs() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/configs"))
}

fn run(sc: &Scenario, kind: ControllerKind) -> dss_nn::sim::RunResult {
    let setup = Setup::new(sc).unwrap();
    let signal = setup.signal().unwrap();
    let mut truth = setup.truth().unwrap();
    let r = run_controller(&setup, kind, truth.as_mut(), signal.as_ref(), &mut Quiet).unwrap();
    assert_eq!(r.status, RunStatus::Completed, "{:?}", r.status);
    r
}

fn criteria(r: &dss_nn::sim::RunResult) -> Criteria {
    let refs: Vec<&[f64]> = r.trace.reference.iter().map(Vec::as_slice).collect();
    Criteria::from_series(r.trace.ts, &r.trace.z2[0], &r.trace.floors(), &refs).unwrap()
}

/// The published row (Silva et al. 2020; data/vrths/README.md): J1 4.6 ms, J2-J9 in %.
const PUBLISHED: [f64; 9] = [4.6, 10.4, 11.5, 36.1, 19.0, 32.3, 32.4, 14.8, 14.8];

#[test]
fn pi_lead_reproduces_the_published_case_1_row() {
    let r = run(&scenario("vrths-case1.toml"), ControllerKind::PiLead);
    let got = criteria(&r).values();
    // the tolerances: J1 within 0.1 ms, J3 and J5 (peaks, noise-dependent) within
    // 1.0, the others within 0.3
    let tol = [0.1 + 1e-9, 0.3, 1.0, 0.3, 1.0, 0.3, 0.3, 0.3, 0.3];
    for j in 0..9 {
        let g = got[j].unwrap();
        assert!(
            (g - PUBLISHED[j]).abs() <= tol[j],
            "J{}: got {g}, published {} (tolerance {})",
            j + 1,
            PUBLISHED[j],
            tol[j]
        );
    }
}

/// The scenario with a perfect, noise-free transfer system and no force delay: the
/// numerical substructure closed by the specimen is the reference structure.
fn ideal_clean() -> Scenario {
    let mut sc = scenario("vrths-case1.toml");
    sc.sensors = Default::default();
    let c = sc.components.as_mut().unwrap();
    c.force_delay_samples = 0;
    sc.controllers = vec![ControllerKind::Ideal];
    sc
}

#[test]
fn reference_in_the_trace_is_the_unpartitioned_structures_response() {
    let sc = ideal_clean();
    let r = run(&sc, ControllerKind::Ideal);
    // independent route: the reference structure ZOH-discretized at ts/16 with the ground
    // motion held over each sub-step at its midpoint value
    let models = sc.components.as_ref().unwrap().models().unwrap();
    let fine = 16;
    let ts = sc.sample_time;
    let mut block =
        DiscreteBlock::zoh(models.reference.as_ref().unwrap(), ts / fine as f64).unwrap();
    let signal = Setup::new(&sc).unwrap().signal().unwrap();
    let (mut ag, mut y) = ([0.0], [0.0; 3]);
    let peak = r.trace.reference[0]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    for k in 0..r.trace.len() {
        block.output(&ag, &mut y);
        for (yf, rf) in y.iter().zip(&r.trace.reference) {
            worst = worst.max((yf - rf[k]).abs());
        }
        for j in 0..fine {
            signal.eval((k as f64 + (j as f64 + 0.5) / fine as f64) * ts, &mut ag);
            block.advance(&ag);
        }
    }
    // RK4 at 4096 Hz against a midpoint-held ZOH at 65536 Hz: both within ~1e-6 of the exact
    // response of this 3-storey frame (modes below 30 Hz)
    assert!(peak > 1e-3, "floor 1 peak {peak} m");
    assert!(
        worst <= 1e-5 * peak,
        "max |Δx_r| = {worst:.3e} m vs peak {peak:.3e} m"
    );
}

fn worst_floor_error(sc: &Scenario) -> (f64, f64) {
    let r = run(sc, ControllerKind::Ideal);
    // and the interface follows exactly: z2 = z1 without sensors
    assert_eq!(r.trace.z1[0], r.trace.z2[0]);
    let floors = r.trace.floors();
    // the worst error relative to each floor's peak
    let worst = (0..3)
        .map(|f| {
            let peak = r.trace.reference[f]
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            floors[f]
                .iter()
                .zip(&r.trace.reference[f])
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                / peak
        })
        .fold(0.0, f64::max);
    eprintln!(
        "worst relative floor error {worst:.4e} at ts = {}",
        sc.sample_time
    );
    (worst, 1.0)
}

#[test]
fn ideal_transfer_without_noise_and_delay_reproduces_the_reference_structure() {
    let sc = ideal_clean();
    let (e1, peak) = worst_floor_error(&sc);
    let mut half = sc.clone();
    half.sample_time /= 2.0;
    let (e2, _) = worst_floor_error(&half);
    // the specimen force is held over each sample: a first-order error in ts, so halving ts
    // halves it (ratio 0.5, asserted within [0.4, 0.6]) and at 4096 Hz it is below 0.5 % of
    // each floor's peak displacement
    assert!(e1 <= 5e-3 * peak, "max |y_n - x_r| / peak = {e1:.3e}");
    let ratio = e2 / e1;
    assert!(
        (0.4..=0.6).contains(&ratio),
        "error ratio ts/2 : ts = {ratio:.3} ({e2:.3e} / {e1:.3e})"
    );
}

fn refused(text: &str, key: &str) {
    let err = Scenario::from_toml_str(text, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains(key), "expected the key `{key}` in: {err}");
}

fn base_text() -> String {
    std::fs::read_to_string(configs().join("vrths-case1.toml")).unwrap()
}

#[test]
fn bad_component_input_is_refused_with_the_key() {
    let t = base_text();
    refused(
        &t.replace("interface_dofs = [1]", "interface_dofs = [4]"),
        "components.numerical.interface_dofs[0]",
    );
    refused(
        &t.replace("m_e = 29.13", "m_e = 2000.0"),
        "components.specimen",
    );
    refused(
        &t.replace("m = [[1000.0, 0.0, 0.0]", "m = [[1000.0, 5.0, 0.0]"),
        "components.numerical.m[0][1]",
    );
    refused(
        &t.replace("plant = \"components\"", "plant = \"qm\""),
        "components",
    );
    refused(
        &t.replace("a3 = 3.3", "a3 = -1.0"),
        "components.transfer.a3",
    );
    // the case's row list replaced, whatever it is
    let unknown: String = t
        .lines()
        .map(|l| {
            if l.starts_with("controllers = ") {
                "controllers = [\"ideal\"]\nplant2 = 1\n".to_string()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    assert!(unknown.contains("plant2 = 1"));
    refused(&unknown, "plant2");
    let qm_ideal = "controllers = [\"lqr\", \"ideal\"]\n";
    refused(qm_ideal, "controllers");
}
