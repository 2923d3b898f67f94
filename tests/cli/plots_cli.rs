//! The plots, report and flags of `dss-nn run` / `dss-nn design`, from outside: the binary
//! runs a 2 s chirp into a fresh temporary directory; PNGs are checked by signature and
//! IHDR size (and decoded), SVGs for their root element and title text.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_dss-nn");

/// A fresh directory under the system temp dir (removed first if left over).
fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dss-nn-plots-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The paper scenario shortened to a 2 s chirp (same rig, controllers and NN).
fn short_scenario(dir: &Path, signal: &str) -> PathBuf {
    let p = dir.join("short.toml");
    std::fs::write(
        &p,
        format!("name = \"short\"\ndescription = \"2 s test for the plot tests\"\n{signal}"),
    )
    .unwrap();
    p
}

const CHIRP: &str = "[signal]\nkind = \"chirp\"\nduration = 2.0\nramp_time = 2.0\n";

fn run(args: &[&str]) -> Output {
    let out = Command::new(BIN).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "dss-nn {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Width and height from a PNG's signature and IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert!(b.len() > 33, "{}: too short", path.display());
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: PNG signature",
        path.display()
    );
    assert_eq!(&b[8..12], &[0, 0, 0, 13], "IHDR length");
    assert_eq!(&b[12..16], b"IHDR", "{}: first chunk", path.display());
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    assert_eq!(b[24], 8, "bit depth");
    assert_eq!(b[25], 2, "colour type RGB");
    assert_eq!(
        &b[b.len() - 8..b.len() - 4],
        b"IEND",
        "{}: IEND last",
        path.display()
    );
    (w, h)
}

/// Decodes a PNG and returns the number of pixels that are neither white nor grey (i.e.
/// drawn curve colours).
fn coloured_pixels(path: &Path) -> usize {
    let dec = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf[..info.buffer_size()]
        .chunks(3)
        .filter(|p| {
            let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
            (r - g).abs() > 40 || (g - b).abs() > 40 || (r - b).abs() > 40
        })
        .count()
}

fn check_svg(path: &Path, size: (u32, u32), texts: &[&str]) {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.contains("<svg"), "{}: no <svg", path.display());
    assert!(
        s.trim_end().ends_with("</svg>"),
        "{}: not closed",
        path.display()
    );
    assert!(
        s.contains(&format!("width=\"{}\"", size.0))
            && s.contains(&format!("height=\"{}\"", size.1)),
        "{}: size {size:?} not declared",
        path.display()
    );
    assert_eq!(s.matches("<text").count(), s.matches("</text>").count());
    for t in texts {
        assert!(s.contains(t), "{}: text '{t}' missing", path.display());
    }
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn plots_run_writes_valid_png_svg_and_report() {
    let dir = temp_dir("run");
    let sc = short_scenario(&dir, CHIRP);
    let out = dir.join("out");
    let o = run(&["run", sc.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    // stderr is not a terminal here: no progress bars
    assert!(
        o.stderr.is_empty(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8(o.stdout).unwrap();
    for c in [
        "lqr ",
        "lqr-nn-emod",
        "lqr-nn-param-error",
        "NRMS y1 (%)",
        "max |u_f| (m)",
    ] {
        assert!(stdout.contains(c), "summary table lacks '{c}':\n{stdout}");
    }
    // (stem, size, texts expected in the SVG)
    let figs: [(&str, (u32, u32), &[&str]); 11] = [
        (
            "dss-error-y1",
            (1200, 930),
            &[
                "DSS error y₁",
                "LQR alone",
                "time t (s)",
                "y₁ (mm)",
                "(paper Fig. 7)",
            ],
        ),
        (
            "dss-error-y2",
            (1200, 930),
            &["DSS error y₂", "Theorem 2", "y₂ (mm)"],
        ),
        (
            "compensation-lqr-nn-emod",
            (1200, 680),
            &[
                "NN compensation",
                "compensation signal u",
                "\nf1\n</text>",
                "\nf2\n</text>",
            ],
        ),
        (
            "compensation-lqr-nn-param-error",
            (1200, 680),
            &["(paper Fig. 10)", "\nf2\n</text>"],
        ),
        (
            "ise",
            (1200, 960),
            &["Integral squared DSS error", "mm² s", "LQR alone"],
        ),
        (
            "error-vs-frequency",
            (1400, 930),
            &["instantaneous chirp frequency", "RMS y₂ / RMS d₂ (%)"],
        ),
        (
            "sync-lqr",
            (1500, 1010),
            &[
                "Synchronization, LQR alone",
                "z₂,₂ against z₁,₂",
                "z₁,₁ (mm)",
            ],
        ),
        (
            "sync-lqr-nn-emod",
            (1500, 1010),
            &["Synchronization, LQR + NN, law (18)", "45° line"],
        ),
        (
            "sync-lqr-nn-param-error",
            (1500, 1010),
            &["physical substructure z₂,₁ (mm)"],
        ),
        (
            "excitation",
            (1200, 640),
            &[
                "Excitation d (displacement)",
                "d₂ (mm)",
                "excitation d₁ (peak",
            ],
        ),
        (
            // 2001 samples: 128 per segment, 7.812 Hz resolution, 30 segments
            "error-spectrum",
            (1200, 810),
            &[
                "128 samples per segment",
                "30 segments",
                "PSD of y₁ (mm²/Hz)",
                "frequency f (Hz)",
            ],
        ),
    ];
    for (stem, size, texts) in figs {
        let png = out.join(format!("{stem}.png"));
        assert_eq!(png_size(&png), size, "{stem}.png");
        // the excitation is drawn in dark grey (it is no controller's)
        if stem != "excitation" {
            assert!(coloured_pixels(&png) > 500, "{stem}.png has no curves");
        }
        check_svg(&out.join(format!("{stem}.svg")), size, texts);
    }
    let all = names(&out);
    // and adaptation-<id> of its two adaptive rows
    assert_eq!(
        all.iter().filter(|n| n.ends_with(".png")).count(),
        13,
        "{all:?}"
    );
    assert_eq!(
        all.iter().filter(|n| n.ends_with(".svg")).count(),
        13,
        "{all:?}"
    );
    assert!(
        !all.iter().any(|n| n.contains(".tmp-")),
        "temp files left: {all:?}"
    );

    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.starts_with("# DSS test `short`"));
    assert!(report.contains("| max \\|u_f\\| (m) |"), "{report}");
    assert!(report.contains("u_f is added to the control u, so it has u's units (m)"));
    assert!(report.contains("2 s test for the plot tests"));
    for (stem, _, _) in figs {
        assert!(
            report.contains(&format!("]({stem}.png)")),
            "report lacks {stem}.png"
        );
        assert!(
            report.contains(&format!("]({stem}.svg)")),
            "report lacks {stem}.svg"
        );
    }
    // the table carries the summary.csv values (ISE total of lqr, as printed with 4 decimals)
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "ise_total").unwrap();
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let v: f64 = f[col].parse().unwrap();
        let cell = format!("| {} | ", f[0]);
        let row = report.lines().find(|l| l.starts_with(&cell)).unwrap();
        assert!(row.contains(&format!("{v:.4e}")), "{row} lacks {v:.4e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plots_no_plots_writes_none() {
    let dir = temp_dir("noplots");
    let sc = short_scenario(&dir, CHIRP);
    let out = dir.join("out");
    let o = run(&[
        "run",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--quiet",
    ]);
    assert!(
        o.stdout.is_empty() && o.stderr.is_empty(),
        "--quiet printed something"
    );
    let all = names(&out);
    assert!(
        !all.iter()
            .any(|n| n.ends_with(".png") || n.ends_with(".svg")),
        "{all:?}"
    );
    for f in [
        "summary.csv",
        "report.md",
        "timeseries-lqr.csv",
        "timeseries-lqr-nn-emod.csv",
        "timeseries-lqr-nn-param-error.csv",
    ] {
        assert!(all.iter().any(|n| n == f), "{f} missing: {all:?}");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("--no-plots") && !report.contains(".png"));

    let d = dir.join("design");
    run(&[
        "design",
        sc.to_str().unwrap(),
        "--out",
        d.to_str().unwrap(),
        "--no-plots",
        "--quiet",
    ]);
    assert_eq!(
        names(&d),
        [
            "bode.csv",
            "design.json",
            "manifest.txt",
            "run.json",
            "scenario.resolved.toml"
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plots_design_writes_bode_figure() {
    let dir = temp_dir("design");
    let sc = short_scenario(&dir, CHIRP);
    let d = dir.join("design");
    run(&["design", sc.to_str().unwrap(), "--out", d.to_str().unwrap()]);
    let png = d.join("bode-K.png");
    assert_eq!(png_size(&png), (1400, 1430));
    assert!(coloured_pixels(&png) > 2000);
    check_svg(
        &d.join("bode-K.svg"),
        (1400, 1430),
        &[
            "Bode plots of K",
            "(solid) and K",
            "\ny\n</text>",
            "(paper Fig. 6)",
            "gain of K",
            "\ny,12\n</text>",
            "phase of K",
            "\ny,21\n</text>",
            "frequency (Hz)",
        ],
    );
    // the SVG draws the K_d curves dashed: plotters emits each dash as its own polyline,
    // so the red (214,39,40) polylines far outnumber the 8 panels
    let svg = std::fs::read_to_string(d.join("bode-K.svg")).unwrap();
    let red = svg.matches("stroke=\"#D62728\"").count();
    assert!(red > 100, "only {red} red strokes");
    assert_eq!(
        names(&d),
        [
            "bode-K.png",
            "bode-K.svg",
            "bode.csv",
            "design.json",
            "manifest.txt",
            "run.json",
            "scenario.resolved.toml"
        ]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plots_sine_has_no_frequency_plot_and_says_why() {
    let dir = temp_dir("sine");
    let sc = short_scenario(
        &dir,
        "controllers = [\"lqr\"]\n[signal]\nkind = \"sine\"\namplitude = 1e-3\nfrequency_hz = 3.0\nduration = 1.0\n",
    );
    let out = dir.join("out");
    run(&[
        "run",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let all = names(&out);
    let pngs: Vec<&String> = all.iter().filter(|n| n.ends_with(".png")).collect();
    // no error-vs-frequency, but the views of any signal: the spectrum of a 1 s run (1001
    // samples: 64 per segment, 30 segments), the excitation, the synchronization
    assert_eq!(
        pngs,
        [
            "dss-error-y1.png",
            "dss-error-y2.png",
            "error-spectrum.png",
            "excitation.png",
            "ise.png",
            "sync-lqr.png"
        ]
    );
    check_svg(
        &out.join("error-spectrum.svg"),
        (1200, 810),
        &[
            "64 samples per segment",
            "30 segments",
            "PSD of y₂ (mm²/Hz)",
        ],
    );
    // one controller: one panel
    assert_eq!(png_size(&out.join("dss-error-y1.png")), (1200, 390));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("not a chirp"));
    std::fs::remove_dir_all(&dir).unwrap();
}
