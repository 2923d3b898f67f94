//! `dss-nn` command-line interface.

fn main() {
    eprintln!(
        "dss-nn: the `run` and `design` commands are not implemented yet (see issues #3, #4)"
    );
    std::process::exit(2);
}
