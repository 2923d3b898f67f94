//! `configs/components-template.toml`, the commented template of a component plant: every
//! key of the resolved schema appears in it (so the template cannot fall behind a new key),
//! and as written it is the vRTHS benchmark's case 1 (its resolved scenario equals
//! `configs/vrths-case1.toml`'s but for the name, the description and the limits it states).

use std::collections::BTreeMap;

use dss_nn::scenario::resolved::resolved_toml;

/// Every key of a TOML table as `section.key = value` (arrays and values as TOML text).
fn flatten(prefix: &str, t: &toml::Table, out: &mut BTreeMap<String, String>) {
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(s) => flatten(&path, s, out),
            v => {
                out.insert(path, v.to_string());
            }
        }
    }
}

fn keys_of(text: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    flatten("", &text.parse::<toml::Table>().unwrap(), &mut out);
    out
}

#[test]
fn the_component_template_has_every_key_and_is_vrths_case_1() {
    let template = crate::common::scenario("components-template.toml");
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/components-template.toml"),
    )
    .unwrap();
    let written = keys_of(&text);
    let resolved = keys_of(&resolved_toml(&template).unwrap());
    let missing: Vec<&String> = resolved
        .keys()
        .filter(|k| !written.contains_key(*k))
        .collect();
    assert!(
        missing.is_empty(),
        "keys of the resolved schema missing from the template: {missing:?}"
    );
    // the keys a component plant's resolved scenario leaves out because they mean "none"
    // or are alternatives are in the template too
    for key in [
        "components.numerical.influence",
        "limits.disk_mb",
        "limits.wall_s",
        "truth.stroke_limit",
        "truth.velocity_limit",
    ] {
        assert!(written.contains_key(key), "{key}");
    }
    // no QM rig in a component plant's resolved scenario
    assert!(
        !resolved.keys().any(|k| k.starts_with("rig.")),
        "{resolved:?}"
    );

    let case1 = keys_of(&resolved_toml(&crate::common::scenario("vrths-case1.toml")).unwrap());
    let differ: Vec<String> = case1
        .iter()
        .filter(|(k, v)| {
            !matches!(k.as_str(), "name" | "description") && resolved.get(*k) != Some(v)
        })
        .map(|(k, v)| format!("{k}: case 1 {v}, template {:?}", resolved.get(k)))
        .collect();
    assert!(
        differ.is_empty(),
        "the template is not vRTHS case 1: {differ:?}"
    );
    let extra: Vec<&String> = resolved
        .keys()
        // the limits it states, and ι written out at its default (one excitation on every DOF)
        .filter(|k| {
            !case1.contains_key(*k)
                && !k.starts_with("limits.")
                && *k != "components.numerical.influence"
        })
        .collect();
    assert!(extra.is_empty(), "{extra:?}");
}
