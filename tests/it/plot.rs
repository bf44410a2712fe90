//! Plots that can be read: colour bars with units at the requested scale,
//! Pareto marks by class, derived axis labels, `tiresweep plot --front`
//! against brute force, PNG by extension, errors naming the flag.

use plotters::style::RGBColor;
use plotters::style::colors::colormaps::ViridisRGB;
use rand::{RngExt, SeedableRng};
use std::path::Path;
use tiresweep::report::plot::{FRONT, GREY, LIGHT};

use crate::common;

use common::{run_fails, run_ok};

const PSI: f64 = 6_894.757_293_168_361;

/// A circle of the SVG: cx, cy, r, fill, stroke.
type Dot = (f64, f64, f64, String, String);

/// (x, y, text) of every `<text>` element.
fn texts(svg: &str) -> Vec<(f64, f64, String)> {
    svg.split("<text ")
        .skip(1)
        .map(|t| {
            let (attrs, rest) = t.split_once('>').unwrap();
            let body = rest.split("</text>").next().unwrap().trim().to_string();
            (attr(attrs, "x"), attr(attrs, "y"), body)
        })
        .collect()
}

fn attr(attrs: &str, name: &str) -> f64 {
    let key = format!(" {name}=\"");
    let s = format!(" {attrs}");
    let i = s
        .find(&key)
        .unwrap_or_else(|| panic!("no {name} in {attrs}"))
        + key.len();
    s[i..].split('"').next().unwrap().parse().unwrap()
}

fn attr_str<'a>(attrs: &'a str, name: &str) -> &'a str {
    let key = format!(" {name}=\"");
    let i = attrs.find(&key).map(|i| i + key.len()).unwrap_or(0);
    attrs[i..].split('"').next().unwrap()
}

/// (cx, cy, r, fill, stroke) of every `<circle>`.
fn circles(svg: &str) -> Vec<Dot> {
    svg.split("<circle ")
        .skip(1)
        .map(|t| {
            let a = format!(" {}", t.split_once("/>").unwrap().0);
            (
                attr(&a, "cx"),
                attr(&a, "cy"),
                attr(&a, "r"),
                attr_str(&a, "fill").to_string(),
                attr_str(&a, "stroke").to_string(),
            )
        })
        .collect()
}

fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

fn viridis(f: f64) -> String {
    hex(ViridisRGB::get_color(f.clamp(0.0, 1.0)))
}

/// Contact pressures of the cells of a `--footprint` CSV, Pa.
fn pressures(csv: &Path) -> Vec<f64> {
    let mut rd = csv::Reader::from_path(csv).unwrap();
    let c = rd
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "pressure_Pa")
        .unwrap();
    rd.records()
        .map(|r| r.unwrap()[c].parse().unwrap())
        .collect()
}

/// The numeric labels beside the colour bar: the texts that share the x of
/// the label `top` (bar labels are left-aligned at one x), by value.
fn bar_labels(svg: &str, top: &str) -> Vec<(f64, f64)> {
    let t = texts(svg);
    let x = t
        .iter()
        .find(|t| t.2 == top)
        .unwrap_or_else(|| panic!("no {top:?}"))
        .0;
    let mut v: Vec<(f64, f64)> = t
        .iter()
        .filter(|t| t.0 == x)
        .filter_map(|t| t.2.parse().ok().map(|v| (v, t.1)))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

#[test]
fn footprint_colour_bar_has_the_unit_and_the_fixed_scale() {
    let d = tempfile::tempdir().unwrap();
    let (fp, svg) = (d.path().join("fp.csv"), d.path().join("fp.svg"));
    run_ok(
        &[
            "load",
            "--deflection",
            "1.0 in",
            "--footprint",
            fp.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
            "--pressure-scale",
            "0:60psi",
        ],
        &[],
    );
    let s = std::fs::read_to_string(&svg).unwrap();
    let t = texts(&s);
    assert!(t.iter().any(|t| t.2 == "contact pressure"));
    assert!(t.iter().any(|t| t.2 == "(psi)"));
    assert!(t.iter().any(|t| t.2 == "--pressure-scale 0:60psi"));
    // 0 at the bottom, 60 at the top, 30 half way, steps of 10
    let labels = bar_labels(&s, "60");
    let values: Vec<f64> = labels.iter().map(|l| l.0).collect();
    assert_eq!(values, [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0]);
    let (y0, y30, y60) = (labels[0].1, labels[3].1, labels[6].1);
    assert!(y60 < y30 && y30 < y0);
    assert!((y30 - (y0 + y60) / 2.0).abs() <= 1.0, "{y0} {y30} {y60}");
    // every cell in contact drawn in the colour of its pressure on 0..60 psi
    let fills: std::collections::HashSet<&str> = s
        .split("<rect ")
        .skip(1)
        .map(|r| attr_str(r, "fill"))
        .collect();
    let p = pressures(&fp);
    let contact: Vec<f64> = p.iter().copied().filter(|&v| v > 0.0).collect();
    assert!(contact.len() > 20);
    for v in &contact {
        let want = viridis(v / (60.0 * PSI));
        assert!(fills.contains(want.as_str()), "{v} Pa: no cell of {want}");
    }
    // the cell nearest 30 psi is near the middle colour of the bar
    let mid = contact
        .iter()
        .min_by(|a, b| (*a - 30.0 * PSI).abs().total_cmp(&(*b - 30.0 * PSI).abs()))
        .unwrap();
    if (mid / PSI - 30.0).abs() < 0.05 {
        assert!(fills.contains(viridis(0.5).as_str()));
    }
}

#[test]
fn footprint_scale_defaults_to_this_plots_maximum_and_png_is_png() {
    let d = tempfile::tempdir().unwrap();
    let (fp, svg, png) = (
        d.path().join("fp.csv"),
        d.path().join("fp.svg"),
        d.path().join("fp.png"),
    );
    let args = |plot: &Path| {
        vec![
            "load".to_string(),
            "--deflection".into(),
            "1.0 in".into(),
            "--footprint".into(),
            fp.to_str().unwrap().into(),
            "--plot".into(),
            plot.to_str().unwrap().into(),
        ]
    };
    let a = args(&svg);
    run_ok(&a.iter().map(String::as_str).collect::<Vec<_>>(), &[]);
    let s = std::fs::read_to_string(&svg).unwrap();
    let p_max = pressures(&fp).into_iter().fold(0.0, f64::max) / PSI;
    let t = texts(&s);
    assert!(
        t.iter()
            .any(|t| t.2.starts_with("0 to this plot") && t.2.ends_with("max"))
    );
    let top = t
        .iter()
        .filter_map(|t| t.2.parse::<f64>().ok().map(|v| (v, t)))
        .filter(|(v, _)| (v - p_max).abs() < 0.05)
        .map(|(_, t)| t.2.clone())
        .next()
        .unwrap_or_else(|| panic!("no label of the maximum {p_max} psi"));
    let labels = bar_labels(&s, &top);
    assert_eq!(labels.last().unwrap().0.to_string(), top);
    assert_eq!(labels[0].0, 0.0);
    // the most loaded cell has the top colour
    assert!(s.contains(&format!("fill=\"{}\"", viridis(1.0))));

    let a = args(&png);
    run_ok(&a.iter().map(String::as_str).collect::<Vec<_>>(), &[]);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let img = image::load_from_memory(&bytes).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1200, 500));
    let top = ViridisRGB::get_color(1.0);
    assert!(img.pixels().any(|p| p.0 == [top.0, top.1, top.2]));

    // any other extension: an error naming the flag, nothing written
    let pdf = d.path().join("fp.pdf");
    let a = args(&pdf);
    run_fails(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        "--plot: ",
    );
    run_fails(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        ".svg or .png",
    );
    assert!(!pdf.exists());
    let mut a = args(&svg);
    a.extend(["--pressure-scale".into(), "60psi".into()]);
    run_fails(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        "--pressure-scale: \"60psi\": no ':'",
    );
}

/// A coarse tire and a 12-design sweep over it with `extra` appended.
fn sweep(dir: &Path, name: &str, extra: &str) -> std::path::PathBuf {
    common::coarse_tire(dir);
    let spec = format!(
        r#"
tire = "{}"
[load]
deflection = "1.0 in"
[axes]
"plies.crown_angle" = {{ from = "34 deg", to = "40 deg", steps = 3 }}
"plies.count" = [4, 6]
"inflation.pressure" = ["20 psi", "28 psi"]
[sampling]
method = "grid"
[objectives]
max_cord_tension_N = "min"
load_N = "max"
max_contact_pressure_Pa = "min"
{extra}
"#,
        dir.join("coarse.toml").display()
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, spec).unwrap();
    let out = dir.join(name);
    common::sweep_ok(&path, &out);
    out
}

fn column(path: &Path, name: &str) -> Vec<f64> {
    let mut rd = csv::Reader::from_path(path).unwrap();
    let c = rd
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == name)
        .unwrap();
    rd.records()
        .map(|r| r.unwrap()[c].parse().unwrap_or(f64::NAN))
        .collect()
}

#[test]
fn pareto_plot_greys_the_infeasible_and_labels_axes_with_units() {
    let d = tempfile::tempdir().unwrap();
    let free = sweep(d.path(), "free", "");
    let mut loads = column(&free.join("results.csv"), "load_N");
    loads.sort_by(f64::total_cmp);
    let limit = loads[loads.len() / 2];
    let out = sweep(
        d.path(),
        "bounded",
        &format!("[constraints]\nload_N = {{ min = {limit} }}"),
    );
    let load = column(&out.join("results.csv"), "load_N");
    let infeasible = load.iter().filter(|&&l| l < limit).count();
    assert!(infeasible > 0 && infeasible < load.len());
    let front = column(&out.join("pareto.csv"), "design_id").len();
    let s = std::fs::read_to_string(out.join("pareto.svg")).unwrap();
    let c = circles(&s);
    let grey = c.iter().filter(|c| c.3 == hex(GREY)).count();
    // the main view and the two pairwise views it does not show, and one
    // legend mark
    assert_eq!(grey, 3 * infeasible + 1);
    // front marks are ringed (r 5); front_rank 1 gets a wider ring (r 9) in
    // each view and in the legend
    let rings = c.iter().filter(|c| c.4 == "#000000" && c.2 == 5.0).count();
    assert_eq!(rings, 3 * front + 1);
    let wide: Vec<&Dot> = c.iter().filter(|c| c.2 == 9.0).collect();
    assert_eq!(wide.len(), 4, "{wide:?}");
    // each around a front mark, but the legend's
    let on_marks = wide
        .iter()
        .filter(|w| {
            c.iter()
                .any(|m| m.2 == 5.0 && m.4 == "#000000" && m.0 == w.0 && m.1 == w.1)
        })
        .count();
    assert_eq!(on_marks, 3, "{wide:?}");
    let t = texts(&s);
    let rank1 = column(&out.join("pareto.csv"), "design_id")[0];
    assert!(
        t.iter()
            .any(|t| t.2 == format!("front_rank 1: design {rank1}")),
        "{rank1}"
    );
    // axis labels: the main view (first two) and the pairwise views (0, 2)
    // and (1, 2): the main view's pair is not repeated; pressures in kPa
    for (l, n) in [
        ("max cord tension (N)", 2),
        ("load (N)", 2),
        ("max contact pressure (kPa)", 2),
    ] {
        assert_eq!(t.iter().filter(|t| t.2 == l).count(), n, "{l}");
    }
    assert!(
        t.iter()
            .any(|t| t.2 == format!("infeasible ({infeasible})"))
    );
    // the colour bar's title: quantity over unit
    assert!(t.iter().any(|t| t.2 == "max contact pressure"));
    assert!(t.iter().any(|t| t.2 == "(kPa)"));
    // its ticks read in kPa: at most 4 digits
    for (v, _) in bar_labels(&s, "(kPa)") {
        assert!(v.abs() < 1e4, "{v}");
    }
    // the legend lies outside the main view (right of x = 820, above the
    // pairwise views at y = 600): there only its 3 marks, the front's ring
    // and front_rank 1's
    let legend = t.iter().find(|t| t.2.starts_with("infeasible (")).unwrap();
    assert!(legend.0 > 820.0 && legend.1 < 600.0, "{legend:?}");
    let beside = c.iter().filter(|c| c.0 > 820.0 && c.1 < 600.0).count();
    assert_eq!(beside, 5);

    // pareto --plot draws the same picture from the results (no constraint
    // there: every ok design is feasible)
    let png = d.path().join("p.png");
    run_ok(
        &[
            "pareto",
            out.join("results.csv").to_str().unwrap(),
            "--objective",
            "max_cord_tension_N=min",
            "--objective",
            "load_N=max",
            "--plot",
            png.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    run_fails(
        &[
            "pareto",
            out.join("results.csv").to_str().unwrap(),
            "--objective",
            "load_N=max",
            "--plot",
            d.path().join("p.jpg").to_str().unwrap(),
        ],
        "--plot: ",
    );
}

/// A results table of random (a_m, b_N) with some failed rows.
fn random_results(path: &Path) -> Vec<(f64, f64)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut s = String::from("design_id,a_m,b_N,status\n");
    let mut pts = vec![];
    for i in 0..80 {
        if i % 9 == 4 {
            s += &format!("{i},,,solver failed\n");
            continue;
        }
        // a coarse grid: ties on both axes
        let (a, b) = (
            rng.random_range(0..40) as f64 / 40.0,
            rng.random_range(0..30) as f64 * 10.0,
        );
        s += &format!("{i},{a},{b},ok\n");
        pts.push((a, b));
    }
    std::fs::write(path, s).unwrap();
    pts
}

#[test]
fn plot_front_marks_exactly_the_brute_force_non_dominated_rows() {
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("r.csv");
    let pts = random_results(&csv);
    let svg = d.path().join("f.svg");
    let args = [
        "plot",
        csv.to_str().unwrap(),
        "--x",
        "a_m",
        "--y",
        "b_N",
        "--front",
        "min,max",
        "--out",
        svg.to_str().unwrap(),
    ];
    run_ok(&args, &[]);
    // a minimised, b maximised
    let brute: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .filter(|p| {
            !pts.iter()
                .any(|q| q.0 <= p.0 && q.1 >= p.1 && (q.0 < p.0 || q.1 > p.1))
        })
        .collect();
    let s = std::fs::read_to_string(&svg).unwrap();
    let c = circles(&s);
    let front: Vec<_> = c.iter().filter(|c| c.3 == hex(FRONT)).collect();
    let rest: Vec<_> = c.iter().filter(|c| c.3 == hex(LIGHT)).collect();
    assert_eq!(front.len(), brute.len() + 1, "one legend mark");
    assert_eq!(rest.len(), pts.len() - brute.len() + 1);
    // pixel positions: affine in the data, fixed by the extreme points
    let drawn: Vec<_> = front.iter().chain(&rest).filter(|c| c.0 < 820.0).collect();
    let fit = |data: &dyn Fn(&(f64, f64)) -> f64, px: &dyn Fn(&Dot) -> f64| {
        let (d0, d1) = pts
            .iter()
            .map(data)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| {
                (a.0.min(v), a.1.max(v))
            });
        let lo = drawn.iter().map(|c| px(c)).fold(f64::INFINITY, f64::min);
        let hi = drawn
            .iter()
            .map(|c| px(c))
            .fold(f64::NEG_INFINITY, f64::max);
        (d0, d1, lo, hi)
    };
    let (a0, a1, x0, x1) = fit(&|p| p.0, &|c| c.0);
    let (b0, b1, ylo, yhi) = fit(&|p| p.1, &|c| c.1);
    for p in &brute {
        let x = x0 + (p.0 - a0) / (a1 - a0) * (x1 - x0);
        let y = yhi - (p.1 - b0) / (b1 - b0) * (yhi - ylo);
        assert!(
            front
                .iter()
                .any(|c| (c.0 - x).abs() <= 1.5 && (c.1 - y).abs() <= 1.5),
            "front point {p:?} not marked near ({x}, {y})"
        );
    }
    let t = texts(&s);
    assert!(t.iter().any(|t| t.2 == "a (m)"));
    assert!(t.iter().any(|t| t.2 == "b (N)"));
    assert!(t.iter().any(|t| t.2 == "9 failed rows (not drawn)"));

    // PNG by extension; any other an error naming --out
    let png = d.path().join("f.png");
    let mut a = args.to_vec();
    let p = png.to_str().unwrap().to_string();
    a[9] = &p;
    run_ok(&a, &[]);
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    let txt = d.path().join("f.txt");
    let p = txt.to_str().unwrap().to_string();
    a[9] = &p;
    run_fails(&a, "--out: ");
    assert!(!txt.exists());
}

#[test]
fn plot_errors_name_the_flag_and_list_the_numeric_columns() {
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("r.csv");
    random_results(&csv);
    let svg = d.path().join("f.svg");
    let (c, o) = (csv.to_str().unwrap(), svg.to_str().unwrap());
    run_fails(
        &["plot", c, "--x", "a_m", "--y", "nope", "--out", o],
        "--y: \"nope\" is not a column",
    );
    run_fails(
        &["plot", c, "--x", "a_m", "--y", "nope", "--out", o],
        "numeric columns are: design_id, a_m, b_N",
    );
    run_fails(
        &["plot", c, "--x", "status", "--y", "b_N", "--out", o],
        "--x: column \"status\" is not numeric",
    );
    run_fails(
        &[
            "plot", c, "--x", "a_m", "--y", "b_N", "--color", "zz", "--out", o,
        ],
        "--color: \"zz\"",
    );
    run_fails(
        &[
            "plot", c, "--x", "a_m", "--y", "b_N", "--front", "up", "--out", o,
        ],
        "--front: expected the senses",
    );
    assert!(!svg.exists());
}

/// px per unit along an axis from its numeric tick labels: the labels that
/// share a coordinate (`across`: the x labels share a y), fitted by their
/// two extremes.
fn px_per_unit(t: &[(f64, f64, String)], keep: impl Fn(f64, f64) -> bool, across: bool) -> f64 {
    let mut by_line: std::collections::BTreeMap<i64, Vec<(f64, f64)>> = Default::default();
    for (x, y, s) in t.iter().filter(|t| keep(t.0, t.1)) {
        if let Ok(v) = s.parse::<f64>() {
            let (line, at) = if across { (*y, *x) } else { (*x, *y) };
            by_line
                .entry(line.round() as i64)
                .or_default()
                .push((v, at));
        }
    }
    let ticks = by_line.into_values().max_by_key(|v| v.len()).unwrap();
    assert!(ticks.len() >= 3, "{ticks:?}");
    let lo = ticks.iter().min_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
    let hi = ticks.iter().max_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
    ((hi.1 - lo.1) / (hi.0 - lo.0)).abs()
}

/// Footprint and midline keep their shapes: one inch is as many pixels
/// along as across (issue: 72 px/in across, 38 along).
#[test]
fn footprint_and_midline_are_drawn_to_equal_scales() {
    let d = tempfile::tempdir().unwrap();
    let svg = d.path().join("l.svg");
    run_ok(
        &[
            "load",
            "--deflection",
            "1 in",
            "--plot",
            svg.to_str().unwrap(),
        ],
        &[],
    );
    let s = std::fs::read_to_string(&svg).unwrap();
    let t = texts(&s);
    // the map left of x = 590, the midline right of x = 700
    for (name, keep) in [
        (
            "footprint",
            Box::new(|x: f64, _| x < 590.0) as Box<dyn Fn(f64, f64) -> bool>,
        ),
        ("midline", Box::new(|x: f64, _| x > 700.0)),
    ] {
        let along = px_per_unit(&t, &keep, true);
        let across = px_per_unit(&t, &keep, false);
        assert!(
            (along / across - 1.0).abs() < 0.02,
            "{name}: {along} px/in across the page, {across} down"
        );
    }
}

/// Model B's history: four panels (the vertical force too), every force
/// axis with labels on both sides of 0, and no line out of its frame (a
/// thick line's mitred corner at a jump spiked past the frame in the PNG).
#[test]
fn history_labels_its_forces_and_keeps_lines_in_their_frames() {
    let d = tempfile::tempdir().unwrap();
    let (svg, png) = (d.path().join("h.svg"), d.path().join("h.png"));
    for p in [&svg, &png] {
        run_ok(
            &[
                "obstacle",
                "--out",
                d.path().join("h.csv").to_str().unwrap(),
                "--plot",
                p.to_str().unwrap(),
            ],
            &[],
        );
    }
    let s = std::fs::read_to_string(&svg).unwrap();
    let t = texts(&s);
    for l in [
        "horizontal force on the axle fx (lbf)",
        "vertical force on the axle fz (lbf)",
    ] {
        assert!(t.iter().any(|t| t.2 == l), "{l}");
    }
    // the fx panel (the third of four below the 30 px title): its y labels
    let (top, h) = (30.0, (980.0 - 30.0) / 4.0);
    let fx: Vec<f64> = t
        .iter()
        .filter(|t| t.0 < 80.0 && t.1 > top + 2.0 * h && t.1 < top + 3.0 * h)
        .filter_map(|t| t.2.parse().ok())
        .collect();
    assert!(fx.len() >= 4, "{fx:?}");
    assert!(
        fx.iter().any(|&v| v < -100.0) && fx.iter().any(|&v| v > 100.0),
        "{fx:?}"
    );
    // the PNG: no blue line pixel in the gaps between the panels' frames
    let img = image::load_from_memory(&std::fs::read(&png).unwrap())
        .unwrap()
        .to_rgb8();
    for k in 0..4 {
        // a panel's plotting area: 10 px margin above, 10 + 38 below
        let frame_top = (top + k as f64 * h + 10.0) as u32;
        for y in (frame_top.saturating_sub(10)..frame_top.saturating_sub(1)).filter(|&y| y > 30) {
            for x in 80..890 {
                assert_ne!(
                    img.get_pixel(x, y).0,
                    [0, 0, 255],
                    "panel {k}: line at ({x}, {y})"
                );
            }
        }
    }
}

/// A few whole values (`plies.count`) get a colour each and swatches, not a
/// continuous bar.
#[test]
fn a_count_colours_the_points_by_discrete_colours() {
    let d = tempfile::tempdir().unwrap();
    let out = sweep(d.path(), "g", "");
    let svg = d.path().join("c.svg");
    run_ok(
        &[
            "plot",
            out.join("results.csv").to_str().unwrap(),
            "--x",
            "plies.crown_angle",
            "--y",
            "load_N",
            "--color",
            "plies.count",
            "--out",
            svg.to_str().unwrap(),
        ],
        &[],
    );
    let s = std::fs::read_to_string(&svg).unwrap();
    let fills: std::collections::BTreeSet<String> = circles(&s)
        .into_iter()
        .filter(|c| c.2 == 4.0)
        .map(|c| c.3)
        .collect();
    // 4 and 6 plies: two colours (the legend's mark is one of them)
    assert_eq!(fills.len(), 2, "{fills:?}");
    let t = texts(&s);
    let swatches: Vec<&str> = t
        .iter()
        .filter(|t| t.0 > 820.0 && (t.2 == "4" || t.2 == "6"))
        .map(|t| t.2.as_str())
        .collect();
    assert_eq!(swatches, ["4", "6"]);
    // no gradient: a continuous bar is 120 strips
    assert!(
        s.matches("<rect").count() < 60,
        "{}",
        s.matches("<rect").count()
    );
}

/// A Sobol index outside [0, 1] is noise: its cell flags it and prints the
/// interval, never the value; one inside prints value and interval.
#[test]
fn an_index_outside_the_unit_interval_is_flagged_with_its_interval() {
    use tiresweep::report::plot::{IndexTable, Interval, indices};
    let d = tempfile::tempdir().unwrap();
    let svg = d.path().join("s.svg");
    let i = |value, low, high| Interval { value, low, high };
    let t = IndexTable {
        title: "t".into(),
        axes: vec!["plies count".into(), "inflation pressure (Pa)".into()],
        outputs: vec![(
            "max cord tension sidewall (N)".into(),
            vec![
                [i(7.58, -2.1, 15.3), i(0.4, 0.3, 0.5)],
                [i(-0.02, -0.05, 0.01), i(1.0, 0.9, 1.1)],
            ],
        )],
        notes: vec![],
    };
    indices(&svg, &t).unwrap();
    let s = std::fs::read_to_string(&svg).unwrap();
    let body: Vec<String> = texts(&s).into_iter().map(|t| t.2).collect();
    for want in [
        "S1 noise [-2.10, 15.30]",
        "ST 0.40 [0.30, 0.50]",
        "S1 noise [-0.05, 0.01]",
        "ST 1.00 [0.90, 1.10]",
        "plies count",
        "max cord tension sidewall (N)",
    ] {
        assert!(body.iter().any(|b| b == want), "{want}: {body:?}");
    }
    assert!(!s.contains("7.58"));
}

/// refine's picture: infeasible candidates drawn grey and counted; with
/// nothing solved, a sentence instead of empty 0-1 axes.
#[test]
fn refine_plot_draws_infeasible_candidates_and_says_when_none_solved() {
    use tiresweep::report::plot::{ImageFormat, Move, moves};
    let d = tempfile::tempdir().unwrap();
    let svg = d.path().join("r.svg");
    let labels = ["a (N)".to_string(), "b (N)".to_string()];
    let m = |x: f64, front, infeasible| Move {
        from: (x, x),
        to: (x + 0.1, x),
        front,
        infeasible,
    };
    let all = [
        m(1.0, false, true),
        m(2.0, false, true),
        m(3.0, true, false),
    ];
    moves(&svg, ImageFormat::Svg, "t", &labels, &all).unwrap();
    let s = std::fs::read_to_string(&svg).unwrap();
    let body: Vec<String> = texts(&s).into_iter().map(|t| t.2).collect();
    for want in [
        "linear (3)",
        "nonlinear, infeasible (2)",
        "nonlinear front (1)",
    ] {
        assert!(body.iter().any(|b| b == want), "{want}: {body:?}");
    }
    let grey = circles(&s).iter().filter(|c| c.3 == hex(GREY)).count();
    assert_eq!(grey, 2 + 1, "two candidates and the legend");
    moves(&svg, ImageFormat::Svg, "t", &labels, &[]).unwrap();
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("every solve failed"));
    assert!(!s.contains("linear (0)") && circles(&s).is_empty());
}

/// A single nonlinear curve names its kinematics in title and legend.
#[test]
fn a_single_nonlinear_curve_names_its_kinematics() {
    let d = tempfile::tempdir().unwrap();
    let tire = common::coarse_tire(d.path());
    let svg = d.path().join("c.svg");
    run_ok(
        &[
            "curve",
            "--tire",
            tire.to_str().unwrap(),
            "--set",
            "model.kinematics=nonlinear",
            "--steps",
            "3",
            "--out",
            d.path().join("c.csv").to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ],
        &[],
    );
    let body: Vec<String> = texts(&std::fs::read_to_string(&svg).unwrap())
        .into_iter()
        .map(|t| t.2)
        .collect();
    assert!(
        body.iter()
            .any(|b| b.ends_with("load-deflection, model A nonlinear")),
        "{body:?}"
    );
    assert!(
        body.iter().any(|b| b.starts_with("model A, nonlinear, ")),
        "{body:?}"
    );
}
