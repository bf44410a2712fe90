//! The report page (README "The report page"): written at the end of a
//! sweep, its data true to the folder's tables, sampled past its limit with
//! the front whole, the studies' sections filled, bad folders refused, and
//! drawn by a real browser. Without Chromium the browser test prints
//! "skipped: no chromium" and passes, unless `TIRESWEEP_REQUIRE_BROWSER=1`
//! (as `.ci/run` sets), so that the page can never silently stop being drawn.

use crate::common::{coarse_tire, csv_file, run_fails, run_ok, sweep_ok};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

const MAIN_SWEEP: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/cord-angle-plies.toml");

/// The JSON the page's script draws from.
fn page_data(html: &str) -> serde_json::Value {
    let open = r#"<script type="application/json" id="data">"#;
    let start = html.find(open).expect("the data element") + open.len();
    let end = start + html[start..].find("</script>").expect("its end");
    serde_json::from_str(&html[start..end].replace("<\\/", "</")).expect("valid JSON")
}

fn ids(v: &serde_json::Value) -> Vec<usize> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect()
}

/// The README's sweep in `dir/o` (with its page, as a sweep writes it).
fn main_sweep(dir: &Path) -> PathBuf {
    let out = dir.join("o");
    sweep_ok(Path::new(MAIN_SWEEP), &out);
    out
}

/// The README's sweep into `out` without its page.
fn quiet_sweep(out: &Path) {
    run_ok(
        &[
            "sweep",
            MAIN_SWEEP,
            "--out",
            out.to_str().unwrap(),
            "--no-report",
        ],
        &[],
    );
}

#[test]
fn a_sweep_writes_its_page_and_the_page_holds_the_folders_tables() {
    let d = tempfile::tempdir().unwrap();
    let out = main_sweep(d.path());
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    // self-contained: nothing fetched, no script or style from elsewhere
    for needle in ["src=\"http", "href=\"http", "<link", "@import", "url("] {
        assert!(!html.contains(needle), "the page references {needle}");
    }
    let data = page_data(&html);
    let front = csv_file(&out.join("pareto.csv"));
    let results = csv_file(&out.join("results.csv"));
    let n = front.len();
    // the front first, whole, in id order, with pareto.csv's ranks
    let drawn = ids(&data["designs"]["ids"]);
    assert_eq!(drawn.len(), results.len(), "every design of 216 is drawn");
    let front_ids: Vec<usize> = front
        .iter()
        .map(|r| r["design_id"].parse().unwrap())
        .collect();
    assert_eq!(drawn[..n], front_ids[..]);
    assert_eq!(
        ids(&data["front"]["rank"]),
        front
            .iter()
            .map(|r| r["front_rank"].parse().unwrap())
            .collect::<Vec<usize>>()
    );
    let kinds = ids(&data["designs"]["kind"]);
    assert!(kinds[..n].iter().all(|&k| k == 0) && kinds[n..].iter().all(|&k| k != 0));
    assert_eq!(data["others"], 216 - n);
    // every front value is the table's (SI, to the last digit)
    let cols: Vec<String> = data["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["key"].as_str().unwrap().to_string())
        .collect();
    let header: Vec<String> = csv_file(&out.join("results.csv"))[0]
        .keys()
        .cloned()
        .collect();
    for key in ["load_N", "max_cord_tension_crown_N", "plies.crown_angle"] {
        assert!(header.contains(&key.to_string()));
        let c = cols.iter().position(|k| k == key).unwrap();
        for (i, r) in front.iter().enumerate() {
            let v = data["front"]["values"][c][i].as_f64().unwrap();
            assert_eq!(
                v,
                r[key].parse::<f64>().unwrap(),
                "{key} of design {}",
                r["design_id"]
            );
        }
    }
    // the pictures of the 60 designs nearest the ideal point
    let pictures = data["pictures"].as_object().unwrap();
    assert_eq!(pictures.len(), 60.min(n));
    for r in front
        .iter()
        .filter(|r| r["front_rank"].parse::<usize>().unwrap() <= 60)
    {
        let p = &pictures[&r["design_id"]];
        assert!(
            p["p"].as_array().unwrap().len() > 20,
            "design {}",
            r["design_id"]
        );
        assert_eq!(
            p["z"].as_array().unwrap().len(),
            p["rho1"].as_array().unwrap().len()
        );
    }
    // the summary is the folder's
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(data["summary"], summary);
    // --no-report: no page
    let other = d.path().join("quiet");
    quiet_sweep(&other);
    assert!(other.join("results.csv").is_file() && !other.join("report.html").exists());
}

#[test]
fn past_its_limit_the_page_samples_the_others_and_keeps_the_front_whole() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    quiet_sweep(&out);
    let write = |name: &str| {
        let path = d.path().join(name);
        let w = tiresweep::page::write(
            &out,
            &tiresweep::page::PageOptions {
                out: Some(path.clone()),
                pictures: 0,
                shown: 40,
            },
        )
        .unwrap();
        (w, std::fs::read_to_string(path).unwrap())
    };
    let (w, html) = write("a.html");
    let front = csv_file(&out.join("pareto.csv")).len();
    assert_eq!(
        (w.front, w.others, w.others_shown),
        (front, 216 - front, 40)
    );
    let data = page_data(&html);
    let drawn = ids(&data["designs"]["ids"]);
    assert_eq!(drawn.len(), front + 40);
    let distinct: BTreeSet<usize> = drawn.iter().copied().collect();
    assert_eq!(distinct.len(), drawn.len(), "a design drawn twice");
    assert!(data["pictures"].as_object().unwrap().is_empty());
    // seeded: the same sample every time
    assert_eq!(write("b.html").1, html);
}

#[test]
fn the_page_carries_the_sobol_indices_of_a_saltelli_sweep_and_the_refined_front() {
    let d = tempfile::tempdir().unwrap();
    let tire = coarse_tire(d.path());
    let file = d.path().join("s.toml");
    std::fs::write(
        &file,
        format!(
            "tire = {:?}\n[load]\ndeflection = \"0.8 in\"\n[axes]\n\"plies.crown_angle\" = {{ from = \"32 deg\", to = \"44 deg\" }}\n\"inflation.pressure\" = {{ from = \"20 psi\", to = \"28 psi\" }}\n[sampling]\nmethod = \"saltelli\"\nsamples = 8\nseed = 3\n[objectives]\nmax_cord_tension_crown_N = \"min\"\nload_N = \"max\"\n",
            tire.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = d.path().join("o");
    sweep_ok(&file, &out);
    run_ok(&["sensitivity", out.to_str().unwrap()], &[]);
    run_ok(&["refine", out.to_str().unwrap()], &[]);
    // refine rewrote the page that the sweep wrote
    let data = page_data(&std::fs::read_to_string(out.join("report.html")).unwrap());
    let rows = data["sensitivity"]["rows"].as_array().unwrap();
    let csv = csv_file(&out.join("sensitivity.csv"));
    assert_eq!(rows.len(), csv.len());
    for (r, c) in rows.iter().zip(&csv) {
        assert_eq!(r["output"].as_str().unwrap(), c["output"]);
        assert_eq!(r["S1"].as_f64().unwrap(), c["S1"].parse::<f64>().unwrap());
        assert_eq!(
            r["ST_high"].as_f64().unwrap(),
            c["ST_high"].parse::<f64>().unwrap()
        );
    }
    let refined = csv_file(&out.join("pareto-nonlinear.csv"));
    assert_eq!(
        ids(&data["refine"]["ids"]),
        refined
            .iter()
            .map(|r| r["design_id"].parse().unwrap())
            .collect::<Vec<usize>>()
    );
    let load = data["refine"]["objectives"]
        .as_array()
        .unwrap()
        .iter()
        .position(|o| o == "load_N")
        .unwrap();
    for (i, r) in refined.iter().enumerate() {
        let nl = data["refine"]["nonlinear"][load][i].as_f64().unwrap();
        assert_eq!(nl, r["load_N_nonlinear"].parse::<f64>().unwrap());
    }
}

#[test]
fn report_refuses_what_is_not_a_finished_sweep() {
    let d = tempfile::tempdir().unwrap();
    let empty = d.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    run_fails(
        &["report", empty.to_str().unwrap()],
        "not a sweep output directory",
    );
    let out = main_sweep(d.path());
    run_fails(
        &["report", out.to_str().unwrap(), "--out", "page.txt"],
        "--out: page.txt: give an .html file",
    );
    run_fails(
        &["report", out.to_str().unwrap(), "--pictures", "-1"],
        "--pictures",
    );
    // a run that never finished has no summary: said, and nothing written
    std::fs::remove_file(out.join("summary.json")).unwrap();
    std::fs::remove_file(out.join("report.html")).unwrap();
    run_fails(&["report", out.to_str().unwrap()], "no summary.json");
    assert!(!out.join("report.html").exists());
}

/// Headless Chromium, or None (the test then says it skipped).
fn chromium() -> Option<PathBuf> {
    let exe = std::env::var_os("CHROMIUM").map_or_else(|| PathBuf::from("chromium"), PathBuf::from);
    let found = Command::new(&exe)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if found {
        return Some(exe);
    }
    if std::env::var("TIRESWEEP_REQUIRE_BROWSER").is_ok_and(|v| v == "1") {
        panic!(
            "TIRESWEEP_REQUIRE_BROWSER=1 but {} does not run",
            exe.display()
        );
    }
    eprintln!("skipped: no chromium ({} does not run)", exe.display());
    None
}

/// Chromium headless on `url` with `args` (a fresh profile, no network).
fn headless(exe: &Path, profile: &Path, args: &[&str], url: &str) -> std::process::Output {
    Command::new(exe)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--window-size=1400,2600",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .output()
        .expect("chromium runs")
}

#[test]
#[ignore = "needs headless Chromium (Debian's chromium): cargo test --locked -- --include-ignored"]
fn headless_chromium_draws_the_page() {
    let Some(exe) = chromium() else { return };
    let d = tempfile::tempdir().unwrap();
    let out = main_sweep(d.path());
    let url = format!("file://{}", out.join("report.html").display());
    let front: Vec<String> = csv_file(&out.join("pareto.csv"))
        .iter()
        .map(|r| r["design_id"].clone())
        .collect();
    let dump = headless(
        &exe,
        &d.path().join("p1"),
        &["--dump-dom"],
        &format!("{url}#design=107"),
    );
    let dom = String::from_utf8_lossy(&dump.stdout);
    // later views: the DOM after the script, each in a fresh profile
    let view_of = |name: &str, hash: &str| {
        let o = headless(
            &exe,
            &d.path().join(name),
            &["--dump-dom"],
            &format!("{url}#{hash}"),
        );
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    // the script ran to its end, without an error (the page's error
    // handler marks the body)
    let body = &dom[dom.find("<body").expect("a body")..];
    let body = &body[..body.find('>').unwrap()];
    assert!(
        body.contains(r#"data-ready="1""#),
        "the script did not finish: {}",
        String::from_utf8_lossy(&dump.stderr)
    );
    assert!(!body.contains("data-errors"), "script errors: {body}");
    // the front's scatter has a point per front design, and each view as many
    let first = dom.find(r#"class="front-view""#).expect("a front view");
    let view = &dom[first..first + dom[first..].find("</svg>").unwrap()];
    assert_eq!(view.matches(r#"class="k0"#).count(), front.len());
    assert_eq!(
        dom.matches(r#"class="front-view""#).count(),
        3,
        "three pairwise views"
    );
    assert!(dom.contains("<canvas"), "the parallel coordinates' canvas");
    // every front design is a row of the table
    for id in &front {
        assert!(
            dom.contains(&format!(r#"<tr data-id="{id}""#)),
            "design {id} not in the table"
        );
    }
    // the card named in the address, with its footprint
    assert!(dom.contains("design 107, on the front (front_rank 1)"));
    let fp = dom
        .find(r#"class="footprint""#)
        .expect("the footprint picture");
    assert!(
        dom[fp..fp + dom[fp..].find("</svg>").unwrap()]
            .matches("<rect")
            .count()
            > 50
    );
    // the units switch, named in the address: the table in US units
    let us = view_of("p3", "units=us&design=107");
    let head = &us[us.find("<thead>").unwrap()..us.find("</thead>").unwrap()];
    assert!(
        head.contains("load_lbf") && head.contains("inflation.pressure [psi]"),
        "{head}"
    );
    assert!(us.contains("design 107, on the front"));
    // a brush (named in the address, as dragging along an axis sets it): the
    // table keeps exactly the front designs inside it
    let brushed = view_of("p4", "brush=load_N:6000:7000");
    let rows = csv_file(&out.join("pareto.csv"));
    let inside: BTreeSet<String> = rows
        .iter()
        .filter(|r| (6000.0..=7000.0).contains(&r["load_N"].parse::<f64>().unwrap()))
        .map(|r| r["design_id"].clone())
        .collect();
    assert!(!inside.is_empty() && inside.len() < rows.len());
    let shown: BTreeSet<String> = brushed
        .split(r#"<tr data-id=""#)
        .skip(1)
        .map(|t| t[..t.find('"').unwrap()].to_string())
        .collect();
    assert_eq!(shown, inside);
    assert!(brushed.contains(r#"class="brush""#), "the brush is drawn");
    // a screenshot that is not blank: many colours, much drawn
    let png = d.path().join("shot.png");
    headless(
        &exe,
        &d.path().join("p2"),
        &[&format!("--screenshot={}", png.display())],
        &url,
    );
    let img = image::open(&png).expect("a screenshot").to_rgb8();
    // neither the page's background nor a section's white
    let background = img.get_pixel(2, img.height() - 2).0;
    let drawn = img
        .pixels()
        .filter(|p| p.0 != background && p.0 != [255; 3])
        .count();
    let colours: BTreeSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    let share = drawn as f64 / (img.width() * img.height()) as f64;
    assert!(
        share > 0.03 && colours.len() > 200,
        "drawn {share:.3}, {} colours",
        colours.len()
    );
}
