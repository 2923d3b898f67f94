//! The committed C header `ffi/include/dss_nn.h` is what cbindgen generates from
//! `ffi/src/lib.rs` with `ffi/cbindgen.toml`: a changed signature, enum value or doc comment
//! without a regenerated header fails here. `DSS_NN_BLESS=1 cargo test -p dss-nn-ffi --test
//! header` rewrites the header.

use std::path::Path;

#[test]
fn committed_header_matches_the_rust_signatures() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).unwrap();
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(root.join("src/lib.rs"))
        .generate()
        .expect("cbindgen parses ffi/src/lib.rs");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = root.join("include/dss_nn.h");
    if std::env::var_os("DSS_NN_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "{} differs from the header cbindgen generates from src/lib.rs; regenerate it with \
         DSS_NN_BLESS=1 cargo test -p dss-nn-ffi --test header",
        path.display()
    );
    // every exported function is declared
    for f in [
        "dss_nn_controller_new(",
        "dss_nn_controller_from_export(",
        "dss_nn_controller_step(",
        "dss_nn_controller_step_target(",
        "dss_nn_controller_n_target(",
        "dss_nn_controller_reset(",
        "dss_nn_controller_n_excitations(",
        "dss_nn_controller_n_outputs(",
        "dss_nn_controller_n_inputs(",
        "dss_nn_controller_sample_time(",
        "dss_nn_controller_free(",
        "dss_nn_controller_step_tracking(",
        "dss_nn_controller_id(",
        "dss_nn_substructure_load(",
        "dss_nn_substructure_step(",
        "dss_nn_substructure_reset(",
        "dss_nn_substructure_n_excitations(",
        "dss_nn_substructure_n_interface(",
        "dss_nn_substructure_n_outputs(",
        "dss_nn_substructure_n_target(",
        "dss_nn_substructure_n_reference(",
        "dss_nn_substructure_force_delay_samples(",
        "dss_nn_substructure_sample_time(",
        "dss_nn_substructure_free(",
        "dss_nn_truth_new(",
        "dss_nn_truth_measure(",
        "dss_nn_truth_advance(",
        "dss_nn_truth_excitation(",
        "dss_nn_truth_reset(",
        "dss_nn_truth_n_channels(",
        "dss_nn_truth_n_excitations(",
        "dss_nn_truth_duration(",
        "dss_nn_truth_free(",
        "dss_nn_last_error(",
        "dss_nn_version(",
    ] {
        assert!(generated.contains(f), "{f} missing from the header");
    }
}
