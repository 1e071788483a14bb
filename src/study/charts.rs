//! Design charts of a study (PNG and SVG, drawn with plotters) and an HTML index page that
//! shows them beside the study table. Every chart puts the granular absorber beside the
//! equivalent linear TMD (dashed, same colour). SI units on every axis.

use super::case::{CaseResult, Metrics};
use super::sweep::{StudyReport, csv};
use crate::charts::{Chart, Series, render};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The figure of merit a case is ranked by: for a free decay the lab's damping ratio, the log
/// decrement over the first three cycles from the release, 2 pi zeta = ln(x_0 / x_3) / 3 (NaN
/// when the run is shorter); the RMS displacement reduction of a forced run.
pub fn merit(m: &Metrics) -> f64 {
    match m {
        Metrics::Decay(d) => d.first_cycles.release_side[2].unwrap_or(f64::NAN),
        Metrics::Forced(f) => f.rms_displacement_reduction,
    }
}

/// Best first: by merit, a case without one last.
fn by_merit(a: &CaseResult, b: &CaseResult) -> std::cmp::Ordering {
    let key = |c: &CaseResult| {
        let m = merit(&c.absorber);
        if m.is_nan() { f64::NEG_INFINITY } else { m }
    };
    key(b).total_cmp(&key(a))
}

fn merit_label(forced: bool) -> &'static str {
    if forced {
        "RMS displacement reduction (-)"
    } else {
        "damping ratio over the first 3 cycles (-)"
    }
}

/// "key = value, ..., x0 = a m" for a case, its first `skip` keys left out (a group of cases
/// that differ only in those).
fn label(keys: &[String], r: &CaseResult, skip: usize) -> String {
    let mut parts: Vec<String> = keys
        .iter()
        .zip(&r.values)
        .skip(skip)
        .map(|(k, v)| format!("{k} = {v}"))
        .collect();
    if let Some(a) = r.amplitude_m {
        parts.push(format!("x0 = {a} m"));
    }
    if parts.is_empty() {
        "granular".into()
    } else {
        parts.join(", ")
    }
}

fn group_label(keys: &[String], r: &CaseResult) -> String {
    label(keys, r, 1)
}

fn case_label(keys: &[String], r: &CaseResult) -> String {
    label(keys, r, 0)
}

/// The study's charts: the figure of merit against the first key and against the mass ratio,
/// damping against amplitude (free decay), the frequency response (forced), and time
/// histories of `history_cases` (the best and the worst case when empty).
pub fn charts(rep: &StudyReport, history_cases: &[usize]) -> Vec<Chart> {
    let r = &rep.results;
    let Some(first) = r.first() else {
        return Vec::new();
    };
    let forced = first.absorber.forced().is_some();
    let keys = &rep.keys;
    let mut out = Vec::new();
    out.extend(merit_chart(keys, r, forced));
    if !forced {
        out.push(amplitude_chart(keys, r));
    }
    out.push(mass_ratio_chart(r, forced));
    out.extend(frequency_chart(keys, r));
    out.extend(history_charts(keys, r, history_cases));
    out
}

/// A line of a chart.
fn line(label: impl Into<String>, points: Vec<(f64, f64)>, colour: usize, dashed: bool, markers: bool) -> Series {
    Series {
        label: label.into(),
        points,
        colour,
        dashed,
        markers,
    }
}

/// 1. The figure of merit against the first key, one line per value of the others, each with
/// its equivalent TMD dashed.
fn merit_chart(keys: &[String], r: &[CaseResult], forced: bool) -> Option<Chart> {
    let k0 = keys.first()?;
    let mut groups: Vec<(String, Vec<&CaseResult>)> = Vec::new();
    for c in r {
        let g = group_label(keys, c);
        match groups.iter_mut().find(|x| x.0 == g) {
            Some(x) => x.1.push(c),
            None => groups.push((g, vec![c])),
        }
    }
    let mut series = Vec::new();
    for (i, (g, cs)) in groups.iter().enumerate().take(8) {
        let mut pts: Vec<(f64, f64, f64)> = cs
            .iter()
            .map(|c| (c.values[0], merit(&c.absorber), merit(&c.tmd.metrics)))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        series.push(line(g.clone(), pts.iter().map(|p| (p.0, p.1)).collect(), i, false, true));
        series.push(line(format!("TMD, {g}"), pts.iter().map(|p| (p.0, p.2)).collect(), i, true, false));
    }
    let stem = format!(
        "{}_vs_{}",
        if forced { "reduction" } else { "damping" },
        k0.replace(['.', '/', ' '], "_")
    );
    Some(Chart {
        stem,
        title: format!("{} against {k0}", merit_label(forced)),
        x_label: k0.clone(),
        y_label: merit_label(forced).into(),
        series,
        caption: format!(
            "{} against {k0}, one line per value of the other keys; dashed: the equivalent linear TMD.",
            merit_label(forced)
        ),
    })
}

/// 2. Damping against amplitude (free decay): successive peak pairs of the six best cases.
fn amplitude_chart(keys: &[String], r: &[CaseResult]) -> Chart {
    let mut series = Vec::new();
    let mut order: Vec<&CaseResult> = r.iter().collect();
    order.sort_by(|a, b| by_merit(a, b));
    for (i, c) in order.iter().take(6).enumerate() {
        if let Some(d) = c.absorber.decay() {
            series.push(line(case_label(keys, c), d.zeta_vs_amplitude.clone(), i, false, true));
        }
        if i == 0
            && let Some(d) = c.tmd.metrics.decay()
        {
            series.push(line(format!("TMD, {}", case_label(keys, c)), d.zeta_vs_amplitude.clone(), i, true, false));
        }
    }
    Chart {
        stem: "damping_vs_amplitude".into(),
        title: "Damping ratio against amplitude (peak pairs)".into(),
        x_label: "amplitude of the absorber floor (m)".into(),
        y_label: "damping ratio (-)".into(),
        series,
        caption: "Damping ratio from successive peak pairs against the mean amplitude of the pair, for the six best cases; dashed: the TMD beside the best.".into(),
    }
}

/// 3. The figure of merit of every case against its mass ratio, beside the equivalent TMD.
fn mass_ratio_chart(r: &[CaseResult], forced: bool) -> Chart {
    let mut pts: Vec<(f64, f64, f64)> = r
        .iter()
        .map(|c| (c.mass_ratio, merit(&c.absorber), merit(&c.tmd.metrics)))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    Chart {
        stem: "merit_vs_mass_ratio".into(),
        title: format!("{} against mass ratio", merit_label(forced)),
        x_label: "absorber mass / structure mass (-)".into(),
        y_label: merit_label(forced).into(),
        series: vec![
            line("granular absorber", pts.iter().map(|p| (p.0, p.1)).collect(), 0, false, true),
            line("equivalent TMD", pts.iter().map(|p| (p.0, p.2)).collect(), 1, true, true),
        ],
        caption: format!(
            "{} of every case against its mass ratio m_tot / M, beside the equivalent TMD.",
            merit_label(forced)
        ),
    }
}

/// 4. Frequency response (sine or sweep), with and without the absorber and with its TMD.
fn frequency_chart(keys: &[String], r: &[CaseResult]) -> Option<Chart> {
    let first = r.first()?;
    let fb = first.bare.forced().filter(|f| !f.frf.is_empty())?;
    let multi = fb.frf.len() > 1;
    let mut series = vec![line("bare structure", fb.frf.clone(), 7, false, true)];
    if multi {
        for (i, c) in r.iter().take(6).enumerate() {
            if let Some(f) = c.absorber.forced() {
                series.push(line(case_label(keys, c), f.frf.clone(), i, false, true));
            }
        }
        if let Some(f) = first.tmd.metrics.forced() {
            series.push(line(format!("TMD, {}", case_label(keys, first)), f.frf.clone(), 0, true, false));
        }
    } else {
        // One frequency per case: the curve runs across the cases (frequency as a key).
        let mut g: Vec<(f64, f64, f64, f64)> = r
            .iter()
            .filter_map(|c| {
                let (a, t, b) = (
                    c.absorber.forced()?.frf.first()?,
                    c.tmd.metrics.forced()?.frf.first()?,
                    c.bare.forced()?.frf.first()?,
                );
                Some((a.0, a.1, t.1, b.1))
            })
            .collect();
        g.sort_by(|a, b| a.0.total_cmp(&b.0));
        series[0].points = g.iter().map(|p| (p.0, p.3)).collect();
        series.push(line("granular absorber", g.iter().map(|p| (p.0, p.1)).collect(), 0, false, true));
        series.push(line("equivalent TMD", g.iter().map(|p| (p.0, p.2)).collect(), 1, true, false));
    }
    Some(Chart {
        stem: "frequency_response".into(),
        title: "Steady amplitude of the absorber floor".into(),
        x_label: "excitation frequency (Hz)".into(),
        y_label: "amplitude (m)".into(),
        series,
        caption: "Steady amplitude (largest |x| over the second half of each dwell) with and without the absorber, and with the equivalent TMD.".into(),
    })
}

/// 5. Time histories of the chosen cases: bare, with the absorber, with the TMD.
fn history_charts(keys: &[String], r: &[CaseResult], history_cases: &[usize]) -> Vec<Chart> {
    let mut out = Vec::new();
    let chosen: Vec<usize> = if history_cases.is_empty() {
        let mut idx: Vec<usize> = (0..r.len()).collect();
        idx.sort_by(|a, b| by_merit(&r[*a], &r[*b]));
        let mut v = vec![idx[0]];
        if idx.len() > 1 {
            v.push(*idx.last().expect("len > 1"));
        }
        v
    } else {
        history_cases.iter().copied().filter(|i| *i < r.len()).collect()
    };
    for i in chosen {
        let c = &r[i];
        let h = &c.history;
        let zip = |y: &[f64]| h.t_s.iter().copied().zip(y.iter().copied()).collect();
        out.push(Chart {
            stem: format!("history_case_{i}"),
            title: format!("Case {i}: {}", case_label(keys, c)),
            x_label: "time (s)".into(),
            y_label: "absorber floor displacement (m)".into(),
            series: vec![
                line("bare structure", zip(&h.bare_m), 7, false, false),
                line("granular absorber", zip(&h.with_absorber_m), 0, false, false),
                line("equivalent TMD", zip(&h.with_tmd_m), 1, true, false),
            ],
            caption: format!("Time history of case {i} ({}).", case_label(keys, c)),
        });
    }
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Draws every chart under `out` and writes `out/index.html`; returns the files written.
pub fn write(rep: &StudyReport, title: &str, history_cases: &[usize], out: &Path) -> Result<Vec<PathBuf>> {
    let charts = charts(rep, history_cases);
    let mut files = Vec::new();
    let mut figs = String::new();
    for c in &charts {
        if !render(out, c)? {
            continue;
        }
        files.push(out.join(format!("{}.png", c.stem)));
        files.push(out.join(format!("{}.svg", c.stem)));
        figs.push_str(&format!(
            "<figure><img src=\"{0}.png\" alt=\"{1}\" width=\"1000\"><figcaption>{2} <a href=\"{0}.svg\">SVG</a></figcaption></figure>\n",
            c.stem,
            escape(&c.title),
            escape(&c.caption)
        ));
    }
    let table = csv(rep);
    let mut rows = table.lines();
    let mut html_table = String::from("<table>\n<thead><tr>");
    if let Some(h) = rows.next() {
        for c in h.split(',') {
            html_table.push_str(&format!("<th>{}</th>", escape(c)));
        }
    }
    html_table.push_str("</tr></thead>\n<tbody>\n");
    let pictured = rep.results.iter().any(|r| r.snapshots.is_some());
    for (i, row) in rows.enumerate() {
        html_table.push_str(&format!("<tr><td>{i}</td>"));
        if pictured {
            // The case's viewer and its map, when the study asked for snapshots.
            let links = rep.results.get(i).and_then(|r| r.snapshots.as_ref()).map_or(String::new(), |d| {
                let d = escape(d);
                format!(
                    "<a href=\"{d}/view.html\">viewer</a> <a href=\"{d}/dissipation_map_track.png\">map</a> <a href=\"{d}/dissipation_rate.png\">rate</a>"
                )
            });
            html_table.push_str(&format!("<td>{links}</td>"));
        }
        for c in row.split(',') {
            let shown = c
                .parse::<f64>()
                .map(|v| {
                    if v == 0.0 || (1e-3..1e4).contains(&v.abs()) {
                        format!("{v:.4}")
                    } else {
                        format!("{v:.3e}")
                    }
                })
                .unwrap_or_else(|_| c.to_string());
            html_table.push_str(&format!("<td>{}</td>", escape(&shown)));
        }
        html_table.push_str("</tr>\n");
    }
    html_table.push_str("</tbody></table>\n");
    let first = if pictured { "<th>case</th><th>seen</th>" } else { "<th>case</th>" };
    let html_table = html_table.replacen("<thead><tr>", &format!("<thead><tr>{first}"), 1);
    let tmd_rule = rep
        .results
        .first()
        .map(|r| r.tmd.rule.clone())
        .unwrap_or_default();
    let failed = if rep.failed.is_empty() {
        String::new()
    } else {
        let items: String = rep
            .failed
            .iter()
            .map(|f| {
                let at: Vec<String> = rep
                    .keys
                    .iter()
                    .zip(&f.values)
                    .map(|(k, v)| format!("{k} = {v}"))
                    .collect();
                format!("<li>{}: {}</li>", escape(&at.join(", ")), escape(&f.error))
            })
            .collect();
        format!(
            "<h2>Failed cases</h2>\n<p>Not in the table or the charts (<a href=\"failed.csv\">failed.csv</a>):</p>\n<ul>{items}</ul>\n"
        )
    };
    let page = format!(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto}}table{{border-collapse:collapse;font-size:12px}}td,th{{border:1px solid #bbb;padding:2px 5px;text-align:right}}figure{{margin:2em 0}}</style></head><body>\n<h1>{t}</h1>\n<p>{n} cases ({ran} run now, {cached} from the cache). SI units. TMD: the equivalent linear tuned mass damper (mass m_tot<sup>2</sup>/B, the rest as dead mass), tuned by {rule}. Data: <a href=\"study.csv\">study.csv</a>, <a href=\"study.json\">study.json</a>.</p>\n{failed}{figs}<h2>Table</h2>\n{html_table}</body></html>\n",
        t = escape(title),
        n = rep.results.len(),
        ran = rep.ran,
        cached = rep.cached,
        rule = escape(&tmd_rule),
    );
    let index = out.join("index.html");
    std::fs::write(&index, page).map_err(|e| Error::Io {
        path: index.display().to_string(),
        source: e,
    })?;
    files.push(index);
    Ok(files)
}
