//! Large results tables for the docs/performance.md figures of `pareto` and
//! `merge` (streamed, in bounded memory):
//!
//!     cargo run --release --example big_results -- wide DIR ROWS
//!     cargo run --release --example big_results -- narrow DIR ROWS
//!     cargo run --release --example big_results -- shards DIR ROWS N
//!
//! `wide`: DIR/results.csv with the columns of sweeps/cord-angle-plies.toml
//! and four more axes (40), numbers written as a sweep writes them, 1 % failed rows.
//! `narrow`: DIR/results.csv with `design_id,f1,f2,f3,status`, uniform f.
//! `shards`: DIR/shard-I-of-N/ as `tiresweep sweep --shard I/N` leaves them
//! (sweep.toml, tire.hash, summary.json, results.csv) for a grid sweep of ROWS
//! designs over the crown angle, with a narrow table (5 columns).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::Write;
use std::path::Path;
use tiresweep::study::sweep;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: big_results wide|narrow DIR ROWS | shards DIR ROWS N";
    let (kind, dir) = (
        args.first().expect(usage),
        Path::new(args.get(1).expect(usage)),
    );
    let rows: usize = args.get(2).expect(usage).parse().expect("ROWS: a count");
    std::fs::create_dir_all(dir).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    match kind.as_str() {
        "wide" => {
            let spec = sweep::load_spec(Path::new(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/sweeps/cord-angle-plies.toml"
            )))
            .unwrap();
            // four more axes make the 40 columns of a real seven-axis study
            let mut columns = sweep::table::columns(&spec);
            let extra = [
                "rubber.shear_modulus",
                "tread.modulus",
                "tread.thickness",
                "plies.thickness",
            ];
            columns.splice(4..4, extra.map(String::from));
            let mut w = writer(&dir.join("results.csv"));
            writeln!(w, "{}", sweep::table::header_line(&columns)).unwrap();
            let n = columns.len() - 2;
            for id in 0..rows {
                write!(w, "{id}").unwrap();
                if rng.random::<f64>() < 0.01 {
                    let blank = ",".repeat(n);
                    writeln!(w, "{blank},contact: no convergence").unwrap();
                    continue;
                }
                for _ in 0..n {
                    write!(w, ",{}", rng.random::<f64>() * 1e4).unwrap();
                }
                writeln!(w, ",ok").unwrap();
            }
            w.flush().unwrap();
        }
        "narrow" => {
            let mut w = writer(&dir.join("results.csv"));
            writeln!(w, "design_id,f1,f2,f3,status").unwrap();
            for id in 0..rows {
                let f: [f64; 3] = rng.random();
                writeln!(w, "{id},{},{},{},ok", f[0], f[1], f[2]).unwrap();
            }
            w.flush().unwrap();
        }
        "shards" => {
            let n: usize = args.get(3).expect(usage).parse().expect("N: a count");
            let text = format!(
                r#"tire = "cooper-8.00-14"
[load]
deflection = "1.0 in"
[axes]
"plies.crown_angle" = {{ from = "30 deg", to = "40 deg", steps = {rows} }}
[sampling]
method = "grid"
[objectives]
max_cord_tension_N = "min"
load_N = "max"
"#
            );
            let spec_path = dir.join("sweep.toml");
            std::fs::write(&spec_path, &text).unwrap();
            let spec = sweep::load_spec(&spec_path).unwrap();
            let hash = sweep::folder::tire_hash(&spec);
            for i in 0..n {
                let d = dir.join(format!("shard-{i}-of-{n}"));
                std::fs::create_dir_all(&d).unwrap();
                std::fs::write(d.join("sweep.toml"), &text).unwrap();
                std::fs::write(d.join(sweep::folder::TIRE_HASH_FILE), format!("{hash}\n")).unwrap();
                let mut w = writer(&d.join("results.csv"));
                writeln!(
                    w,
                    "design_id,plies.crown_angle,load_N,max_cord_tension_N,status"
                )
                .unwrap();
                let mut count = 0;
                for id in (i..rows).step_by(n) {
                    // load and cord tension both rise with the angle, with scatter
                    let a = 30.0 + 10.0 * id as f64 / rows as f64;
                    let load = 4000.0 + 50.0 * a + 200.0 * rng.random::<f64>();
                    let tension = 20.0 + 0.5 * a + 2.0 * rng.random::<f64>();
                    writeln!(w, "{id},{},{load},{tension},ok", a.to_radians()).unwrap();
                    count += 1;
                }
                w.flush().unwrap();
                let summary = serde_json::json!({
                    "shard": format!("{i}/{n}"),
                    "designs_evaluated_this_run": count,
                    "seconds": count as f64 / 500.0,
                    "threads": 2,
                });
                std::fs::write(d.join("summary.json"), summary.to_string()).unwrap();
            }
        }
        _ => panic!("{usage}"),
    }
}

fn writer(path: &Path) -> std::io::BufWriter<std::fs::File> {
    std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path).unwrap())
}
