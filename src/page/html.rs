//! The page itself: the HTML frame, the style and script compiled in, and
//! the data as JSON in a script element of its own.

use super::data::Page;
use crate::model::error::Result;

const STYLE: &str = include_str!("page.css");
const SCRIPT: &str = include_str!("page.js");

/// How each figure is computed, one line each (docs/model.md sections).
const NOTES: &[&str] = &[
    "Outputs: every column is defined in docs/model.md §9 (inflation §9.1, loading §9.2, cord loads §9.3, interply shear §9.4); obstacle columns §10.",
    "Each design: inflation by the Ritz shell (docs/model.md §7), then pressed on a frictionless plane at each of the sweep's [load] cases with unilateral contact (§8), in the kinematics of its tire's [model] (§4 linear, §11 nonlinear).",
    "Pareto front: the feasible designs (status ok, inside every constraint window, finite objectives) that no other feasible design beats in every objective (docs/model.md §14.1).",
    "front_rank: distance to the ideal point with each objective normalised to [0, 1] over the front; rank 1 is nearest (docs/model.md §14.1).",
    "Parallel coordinates and scatter: every design, or past the page's limit the front whole and an even random sample of the others, as the summary says (docs/model.md §14.2).",
    "Footprint: contact pressure on the tread grid cells at the (first) load case; midline: the carcass meridian at the patch centre (theta = 0), undeformed and loaded (docs/model.md §8.3, §9.2).",
    "Sensitivity: Sobol first-order (S1) and total (ST) indices with 95 % bootstrap intervals from the Saltelli design (docs/model.md §13.5).",
    "Refine: the candidates near the linear front solved again in the nonlinear mode and the front re-ranked (docs/model.md §11.5); shift = (nonlinear - linear) / |linear|.",
];

/// JSON that is safe inside a `<script>` element: no `</` to end it early.
fn script_json(v: &impl serde::Serialize) -> Result<String> {
    Ok(serde_json::to_string(v)?.replace("</", "<\\/"))
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub(crate) fn page(p: &Page) -> Result<String> {
    let title = format!(
        "tiresweep report: {}",
        std::path::Path::new(&p.folder)
            .file_name()
            .map_or(p.folder.clone(), |n| n.to_string_lossy().into_owned())
    );
    let notes: String = NOTES
        .iter()
        .map(|n| format!("<li>{}</li>\n", escape(n)))
        .collect();
    Ok(format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="tiresweep {version}">
<title>{title}</title>
<style>
{STYLE}</style>
<script>
// script errors are shown on the page (and read by the tests)
window.addEventListener("error", function (e) {{
  var b = document.body || document.documentElement;
  b.setAttribute("data-errors", (b.getAttribute("data-errors") || "") + e.message + "; ");
}});
</script>
</head>
<body>
<header>
<h1>{title}</h1>
<div class="units">units
<label><input type="radio" name="units" value="si"> SI</label>
<label><input type="radio" name="units" value="us"> US</label>
</div>
</header>
<main>
<section id="summary"><h2>Summary</h2><div class="body"></div></section>
<section id="front"><h2>Pareto front</h2><p class="legend"><span class="k0"></span> front <span class="k1"></span> dominated <span class="k2"></span> infeasible (outside a constraint); hover for a design, click for its card</p><div class="views"></div></section>
<section id="parallel"><h2>Every design</h2><p class="legend">Drag along an axis to brush a range (the front table keeps the designs inside every brush); click an axis to clear its brush.</p><div class="plot"></div></section>
<section id="table"><h2>The front</h2><p class="count"></p><div class="scroll"><table id="front-table"><thead></thead><tbody></tbody></table></div></section>
<section id="card" hidden><h2>Design</h2><div class="body"></div></section>
<section id="sensitivity" hidden><h2>Sensitivity (Sobol indices)</h2><div class="body"></div></section>
<section id="refine" hidden><h2>Refined in the nonlinear mode</h2><div class="body"></div></section>
<section id="notes"><h2>How each figure is computed</h2><ul>
{notes}</ul></section>
</main>
<div id="tip" hidden></div>
<script type="application/json" id="data">{data}</script>
<script>
{SCRIPT}</script>
</body>
</html>
"#,
        version = env!("CARGO_PKG_VERSION"),
        title = escape(&title),
        data = script_json(p)?,
    ))
}
