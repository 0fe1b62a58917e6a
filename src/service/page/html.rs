//! The page's HTML, rendered on the server: plain markup and one small script that refreshes
//! what is running. Everything a user stored (names, errors) is escaped.

use std::fmt::Write;

use serde_json::Value;

use crate::service::app::JobView;
use crate::service::db::{JobRow, MaterialRow, RunRow};

/// `text` with the characters HTML gives meaning to escaped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em;max-width:80em}\
table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;padding:.25em .6em;\
text-align:left}th{background:#eee}.status-failed{color:#a00}.status-succeeded{color:#060}\
.flag{color:#a00;font-weight:bold}img{max-width:100%;border:1px solid #ddd;margin:.5em 0}\
form{margin:.5em 0}label{display:inline-block;margin:.2em 1em .2em 0}textarea{width:40em}";

/// Refreshes the page's `main` element every 3 s while it shows anything queued or running
/// (`data-active`), reloading its figures; with JavaScript off, a reload does the same.
const SCRIPT: &str = r#"(function () {
  document.documentElement.setAttribute('data-js', 'on');
  function active() { return document.querySelector('[data-active]') !== null; }
  function refresh() {
    if (!active()) return;
    fetch(location.href, { headers: { 'Accept': 'text/html' } })
      .then(function (r) { return r.ok ? r.text() : null; })
      .then(function (text) {
        if (!text) return;
        var next = new DOMParser().parseFromString(text, 'text/html').querySelector('main');
        var main = document.querySelector('main');
        if (next && main) {
          next.querySelectorAll('img[data-live]').forEach(function (img) {
            img.src = img.getAttribute('src') + '?t=' + Date.now();
          });
          main.replaceWith(next);
        }
      })
      .catch(function () {});
  }
  setInterval(refresh, 3000);
})();"#;

/// A whole page around `body`.
pub fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>{}</title><style>{STYLE}</style></head>\n<body>\n<main>\n{body}\n</main>\n\
         <script>{SCRIPT}</script>\n</body></html>\n",
        escape(title)
    )
}

fn status_cell(status: &str) -> String {
    let active = matches!(status, "queued" | "running");
    format!(
        "<td class=\"status status-{s}\"{}>{s}</td>",
        if active { " data-active" } else { "" },
        s = escape(status)
    )
}

/// The index: jobs with status and progress, materials with their figures, and the forms.
pub fn index(materials: &[MaterialRow], jobs: &[(JobRow, Option<f64>)], notice: &str) -> String {
    let mut b = String::from(
        "<h1>repose: DEM contact parameters from cylinder-lift tests</h1>\n\
         <p>Refresh to update (it updates itself with JavaScript on). The API is under \
         <code>/v1</code>; see <code>openapi.yaml</code>.</p>\n",
    );
    b.push_str(notice);
    b.push_str("<h2>Jobs</h2>\n");
    if jobs.is_empty() {
        b.push_str("<p id=\"no-jobs\">No jobs yet.</p>\n");
    } else {
        b.push_str(
            "<table id=\"jobs\"><tr><th>job</th><th>material</th><th>kind</th><th>status</th>\
             <th>runs done / total</th><th>ETA</th><th>submitted</th></tr>\n",
        );
        for (j, eta) in jobs {
            let material = materials
                .iter()
                .find(|m| m.id == j.material_id)
                .map_or(j.material_id.as_str(), |m| m.name.as_str());
            let _ = writeln!(
                b,
                "<tr class=\"job\"><td><a href=\"/jobs/{id}\">{id}</a></td><td>{}</td>\
                 <td>{}</td>{}<td class=\"progress\">{} / {}</td><td>{}</td><td>{}</td></tr>",
                escape(material),
                escape(&j.kind),
                status_cell(&j.status),
                j.runs_done,
                j.runs_total,
                eta.map_or_else(String::new, duration),
                escape(&j.created_at),
                id = escape(&j.id),
            );
        }
        b.push_str("</table>\n");
    }
    b.push_str("<h2>Materials</h2>\n");
    if materials.is_empty() {
        b.push_str("<p id=\"no-materials\">No materials yet: register one below.</p>\n");
    } else {
        b.push_str("<table id=\"materials\"><tr><th>name</th><th>id</th><th>figures</th></tr>\n");
        for m in materials {
            let _ = writeln!(
                b,
                "<tr class=\"material\"><td>{}</td><td><a href=\"/v1/materials/{id}\">{id}</a></td>\
                 <td><a href=\"/v1/materials/{id}/grading.svg\">grading</a>, \
                 <a href=\"/v1/materials/{id}/restitution.svg\">restitution</a></td></tr>",
                escape(&m.name),
                id = escape(&m.id),
            );
        }
        b.push_str("</table>\n");
    }
    b.push_str(
        "<h2>Register a material</h2>\n\
         <form id=\"material-form\" method=\"post\" action=\"/materials\" \
         enctype=\"multipart/form-data\">\
         <label>material file (JSON) <input type=\"file\" name=\"material\" \
         accept=\".json,application/json\" required></label> \
         <button type=\"submit\">Register</button></form>\n",
    );
    b.push_str(&job_form(materials));
    page("repose", &b)
}

fn job_form(materials: &[MaterialRow]) -> String {
    if materials.is_empty() {
        return String::new();
    }
    let options: String = materials
        .iter()
        .rev()
        .map(|m| {
            format!(
                "<option value=\"{}\">{} ({})</option>",
                escape(&m.id),
                escape(&m.name),
                escape(&m.id)
            )
        })
        .collect();
    format!(
        "<h2>Queue a job</h2>\n\
         <form id=\"job-form\" method=\"post\" action=\"/jobs\">\
         <label>material <select name=\"material_id\">{options}</select></label>\
         <label>kind <select name=\"kind\"><option value=\"calibration\">calibration</option>\
         <option value=\"sweep\">sweep</option></select></label><br>\
         <label>sweep: friction angles [deg], comma-separated \
         <input name=\"friction_deg\" placeholder=\"20,30,40\"></label>\
         <label>calibration: range LO,HI [deg] (empty: the material's) \
         <input name=\"friction_range_deg\" placeholder=\"15,45\"></label><br>\
         <label>replicates (empty: 3) <input name=\"replicates\" type=\"number\" min=\"1\"></label>\
         <br><label>fidelity knobs (JSON object; empty: the defaults)<br>\
         <textarea name=\"fidelity\" rows=\"2\" placeholder='{{\"fill_mass_fraction\": 0.15}}'>\
         </textarea></label><br>\
         <button type=\"submit\">Queue</button></form>\n"
    )
}

/// A duration in words \[s\].
fn duration(s: f64) -> String {
    if s < 90.0 {
        format!("{s:.0} s")
    } else if s < 5400.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| format!("{x:.2}"))
}

/// A job's page: status and progress, the answer and its flags, the figures, the runs with
/// their deposits, the CSV links and a cancel button while it can be cancelled.
pub fn job(view: &JobView, material: &str, runs: &[RunRow], notice: &str) -> String {
    let id = escape(&view.id);
    let mut b = format!(
        "<p><a href=\"/\">&larr; all jobs</a></p>\n<h1>Job {id}</h1>\n{notice}\
         <table id=\"job\"><tr><th>material</th><td>{}</td></tr>\
         <tr><th>kind</th><td>{}</td></tr><tr><th>status</th>{}</tr>\
         <tr><th>runs done / total</th><td id=\"runs-done\">{} / {}{}</td></tr>\
         <tr><th>ETA</th><td>{}</td></tr><tr><th>submitted</th><td>{}</td></tr></table>\n",
        escape(material),
        escape(&view.kind),
        status_cell(&view.status),
        view.progress.runs_done,
        view.progress.runs_total,
        match view.progress.runs_failed {
            0 => String::new(),
            n => format!(" ({n} failed)"),
        },
        view.progress.eta_s.map_or_else(|| "-".into(), duration),
        escape(&view.created_at),
    );
    if let Some(e) = &view.error {
        let _ = writeln!(b, "<p class=\"flag\" id=\"error\">{}</p>", escape(e));
    }
    if !view.progress.running.is_empty() {
        b.push_str("<h2>Running now</h2><ul id=\"running\">");
        for r in &view.progress.running {
            let _ = write!(
                b,
                "<li>phi_mu {} deg, seed {}: {} phase, {:.3} s simulated</li>",
                r.friction_deg,
                r.seed,
                escape(&r.phase),
                r.simulated_s
            );
        }
        b.push_str("</ul>\n");
    }
    if matches!(view.status.as_str(), "queued" | "running") {
        let _ = writeln!(
            b,
            "<form id=\"cancel-form\" method=\"post\" action=\"/jobs/{id}/cancel\">\
             <button type=\"submit\">Cancel this job</button></form>"
        );
    }
    b.push_str(&answer(view.summary.as_ref()));
    let _ = writeln!(
        b,
        "<h2>Files</h2><p><a href=\"/v1/jobs/{id}/runs.csv\">runs.csv</a> \
         <a href=\"/v1/jobs/{id}/summary.csv\">summary.csv</a> \
         <a href=\"/v1/jobs/{id}\">job (JSON)</a></p>"
    );
    let deposits = runs.iter().any(|r| r.no_deposit == Some(false));
    b.push_str("<h2>Deposit angles</h2>\n");
    if deposits {
        let _ = writeln!(
            b,
            "<img id=\"angles\" data-live src=\"/v1/jobs/{id}/angles.svg\" \
             alt=\"alpha1 and alpha2 per friction angle\">"
        );
    } else {
        b.push_str("<p>No run has left a deposit yet.</p>\n");
    }
    b.push_str(&runs_table(&id, runs));
    page(&format!("repose: job {}", view.id), &b)
}

/// The calibration's answer with its flags, from the stored summary.
fn answer(summary: Option<&Value>) -> String {
    let Some(c) = summary
        .and_then(|s| s.get("calibration"))
        .filter(|c| !c.is_null())
    else {
        return String::new();
    };
    let num = |v: &Value| v.as_f64().map_or_else(|| "?".into(), |x| format!("{x:.1}"));
    let identified = c["identified"].as_bool().unwrap_or(false);
    let objective = c["objective"].as_str().unwrap_or("");
    let at_bound = c["estimates"][objective]["at_bound"]
        .as_bool()
        .unwrap_or(false);
    let interval = match (identified, c["interval_deg"].is_array()) {
        (true, _) => format!(
            "interval [{}, {}] deg",
            num(&c["interval_deg"][0]),
            num(&c["interval_deg"][1])
        ),
        (false, true) => format!(
            "angles consistent with the lab [{}, {}] deg",
            num(&c["interval_deg"][0]),
            num(&c["interval_deg"][1])
        ),
        (false, false) => "no angle consistent with the lab".to_string(),
    };
    let mut b = format!(
        "<h2>Answer</h2><p id=\"answer\">phi_mu = <b>{} deg</b>, {interval} \
         ({} objective){}: {}</p>\n",
        num(&c["friction_deg"]),
        escape(objective),
        if at_bound {
            " <span class=\"flag\">AT BOUND</span>"
        } else {
            ""
        },
        if identified {
            "identified".to_string()
        } else {
            "<span class=\"flag\">NOT IDENTIFIED</span>".to_string()
        }
    );
    if let Some(reasons) = c["reasons"].as_array().filter(|r| !r.is_empty()) {
        b.push_str("<ul id=\"reasons\">");
        for r in reasons {
            let _ = write!(b, "<li>{}</li>", escape(r.as_str().unwrap_or("")));
        }
        b.push_str("</ul>\n");
    }
    b
}

fn runs_table(id: &str, runs: &[RunRow]) -> String {
    if runs.is_empty() {
        return "<p>No run has finished yet.</p>\n".into();
    }
    let mut b = String::from(
        "<h2>Runs</h2><table id=\"runs\"><tr><th>phi_mu [deg]</th><th>seed</th><th>status</th>\
         <th>alpha1 [deg]</th><th>alpha2 [deg]</th><th>wall [s]</th><th>deposit</th></tr>\n",
    );
    for r in runs {
        let key = format!("{}_{}", r.friction_deg, r.seed);
        let deposit = if r.no_deposit == Some(false) {
            format!("<a href=\"/v1/jobs/{id}/runs/{key}/deposit.svg\">figure</a>")
        } else if r.status == "failed" {
            escape(r.error.as_deref().unwrap_or("failed"))
        } else {
            "no deposit".into()
        };
        let _ = writeln!(
            b,
            "<tr class=\"run\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{:.1}</td><td>{deposit}</td></tr>",
            r.friction_deg,
            r.seed,
            escape(&r.status),
            cell(r.alpha1_mean_deg),
            cell(r.alpha2_mean_deg),
            r.wall_s,
        );
    }
    b.push_str("</table>\n");
    b
}

/// A refusal as a page: the status, the field at fault and why, and the way back.
pub fn refusal(body: &Value, back: &str) -> String {
    let field = body["field"].as_str().unwrap_or("");
    let message = body["error"].as_str().unwrap_or("refused");
    let mut b = format!(
        "<h1>Not accepted</h1><p id=\"refusal\"><b>{}</b>: {}</p>\n",
        escape(field),
        escape(message)
    );
    if let Some(errors) = body["errors"].as_array() {
        b.push_str("<ul>");
        for e in errors {
            let _ = write!(
                b,
                "<li><b>{}</b>: {}</li>",
                escape(e["field"].as_str().unwrap_or("")),
                escape(e["message"].as_str().unwrap_or(""))
            );
        }
        b.push_str("</ul>");
    }
    let _ = write!(b, "<p><a href=\"{}\">back</a></p>", escape(back));
    page("repose: not accepted", &b)
}
