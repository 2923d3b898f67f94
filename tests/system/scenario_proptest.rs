//! Property test of the scenario parser and validation: random mutations of the paper
//! scenario never panic; they are either accepted (and then design without panicking) or
//! rejected with a message that names the origin.

use dss_nn::scenario::Scenario;
use dss_nn::sim::Setup;
use proptest::prelude::*;

const PAPER: &str = include_str!("../../configs/paper.toml");

const VALUES: &[&str] = &[
    "0",
    "-1",
    "1e400",
    "nan",
    "inf",
    "-inf",
    "\"x\"",
    "[]",
    "[1.0]",
    "[1.0, 2.0, 3.0]",
    "{}",
    "true",
    "0.0",
    "1e-300",
    "18446744073709551616",
    "-0.0",
    "2.5e-3",
    "[nan, 1.0]",
    "{ kind = \"least-squares\" }",
    "\"rigid-body\"",
    "\"paper-linear\"",
    "\"dss-linear\"",
];

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize),
    Duplicate(usize),
    Replace(usize, usize),
    Insert(usize, String, usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let n = PAPER.lines().count();
    prop_oneof![
        (0..n).prop_map(Mutation::Delete),
        (0..n).prop_map(Mutation::Duplicate),
        (0..n, 0..VALUES.len()).prop_map(|(l, v)| Mutation::Replace(l, v)),
        (0..n, "[a-z_]{1,12}", 0..VALUES.len()).prop_map(|(l, k, v)| Mutation::Insert(l, k, v)),
        (0..PAPER.len()).prop_map(Mutation::Truncate),
    ]
}

fn apply(muts: &[Mutation]) -> String {
    let mut lines: Vec<String> = PAPER.lines().map(str::to_string).collect();
    for m in muts {
        let n = lines.len().max(1);
        match m {
            Mutation::Delete(i) => {
                if !lines.is_empty() {
                    lines.remove(i % n);
                }
            }
            Mutation::Duplicate(i) => {
                if !lines.is_empty() {
                    let l = lines[i % n].clone();
                    lines.insert(i % n, l);
                }
            }
            Mutation::Replace(i, v) => {
                if let Some(l) = lines.get_mut(i % n)
                    && let Some(eq) = l.find('=')
                {
                    *l = format!("{}= {}", &l[..eq], VALUES[*v]);
                }
            }
            Mutation::Insert(i, k, v) => lines.insert(i % (n + 1), format!("{k} = {}", VALUES[*v])),
            Mutation::Truncate(at) => {
                let text = lines.join("\n");
                let mut cut = (*at).min(text.len());
                while !text.is_char_boundary(cut) {
                    cut -= 1;
                }
                lines = text[..cut].lines().map(str::to_string).collect();
            }
        }
    }
    lines.join("\n")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios_never_panic(muts in proptest::collection::vec(mutation(), 1..4)) {
        let text = apply(&muts);
        match Scenario::from_toml_str(&text, "fuzz.toml") {
            Ok(sc) => {
                // A scenario that validates designs or fails with an error, never a panic.
                let _ = Setup::new(&sc);
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("fuzz.toml"), "{msg}");
                prop_assert!(!msg.is_empty());
            }
        }
    }
}

#[test]
fn the_paper_scenario_itself_is_valid() {
    let sc = Scenario::from_toml_str(PAPER, "paper.toml").unwrap();
    assert_eq!(sc.name, "paper");
    assert_eq!(sc.controllers.len(), 4);
}

#[test]
fn empty_text_is_the_paper_defaults() {
    let sc = Scenario::from_toml_str("", "empty").unwrap();
    assert_eq!(sc.sample_time, 1e-3);
    assert_eq!(sc.rig.m3, 229.0);
    assert_eq!(sc.design.lqr_r, 0.01);
}
