//! Every controller kind is one unit (`src/controller/kinds/`): its spec answers for it
//! everywhere. A kind registered without a consistent spec fails here: ids, titles and curve
//! styles distinct, a DSS kind makes design parts and a controller on the paper's scenario,
//! a row kind refuses to, every id reads back from a scenario, and the plant checks hold.

use std::collections::BTreeSet;

use dss_nn::controller::{ControllerKind, LoopKind};
use dss_nn::plot::{controller_style, controller_title};
use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;

#[test]
fn every_kind_has_a_distinct_id_title_and_style() {
    let all = ControllerKind::ALL;
    assert_eq!(all.len(), 8);
    let ids: BTreeSet<_> = all.iter().map(|k| k.id()).collect();
    let titles: BTreeSet<_> = all.iter().map(|&k| controller_title(k)).collect();
    let colours: BTreeSet<_> = all.iter().map(|&k| controller_style(k).0).collect();
    assert_eq!((ids.len(), titles.len(), colours.len()), (8, 8, 8));
    for &k in all {
        assert_eq!(ControllerKind::from_id(k.id()), Some(k));
        assert_eq!(controller_title(k), k.spec().title());
    }
}

#[test]
fn dss_kinds_make_parts_and_row_kinds_refuse() {
    let setup = Setup::new(&Scenario::from_toml_str("", "<string>").unwrap()).unwrap();
    for &k in ControllerKind::ALL {
        match k.spec().loop_kind() {
            LoopKind::Dss => {
                assert!(k.is_dss() && ControllerKind::DSS.contains(&k));
                let parts = setup.controller_parts(k).unwrap();
                assert_eq!(parts.kind, k);
                assert_eq!(
                    parts.compensator.is_some(),
                    k.spec().compensated(),
                    "{}",
                    k.id()
                );
                assert_eq!(setup.controller(k).unwrap().kind(), k);
            }
            LoopKind::PiLead | LoopKind::Ideal | LoopKind::Ats => {
                assert!(!k.is_dss() && !ControllerKind::DSS.contains(&k));
                let e = setup.controller_parts(k).unwrap_err().to_string();
                assert!(e.contains(k.id()) && e.contains("no design parts"), "{e}");
                assert!(ControllerKind::dss_from_id(k.id()).is_err());
            }
        }
    }
}

#[test]
fn every_id_reads_from_a_scenario_and_the_plant_checks_hold() {
    let ids: Vec<String> = ControllerKind::ALL
        .iter()
        .map(|k| format!("\"{}\"", k.id()))
        .collect();
    // every kind on the QM rig: `ideal` and `ats` need a component plant
    let e = Scenario::from_toml_str(&format!("controllers = [{}]", ids.join(", ")), "<string>")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`controllers`") && e.contains("plant = \"components\""),
        "{e}"
    );
    let sc = Scenario::from_toml_str(
        "controllers = [\"lqr\", \"lqr-nn-emod\", \"lqr-nn-param-error\", \"lqr-nn-composite\", \"pi-lead\"]",
        "<string>",
    )
    .unwrap();
    assert_eq!(sc.controllers, ControllerKind::ALL[..5]);
    let e = Scenario::from_toml_str("controllers = [\"pid\"]", "<string>")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown variant `pid`, expected one of `lqr`, `lqr-nn-emod`, `lqr-nn-param-error`, `lqr-nn-composite`, `pi-lead`, `ideal`, `ats`"),
        "{e}"
    );
}
