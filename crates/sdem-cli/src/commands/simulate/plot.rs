//! A small SVG plot of a trajectory: joint positions, total energy and the loop-closure
//! residual over time, one panel each, with ticked axes and a legend.

use std::fmt::Write;

use sdem_num::simulate::Trajectory;

const WIDTH: f64 = 900.0;
const PANEL_HEIGHT: f64 = 230.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 170.0;
const TOP: f64 = 30.0;
const GAP: f64 = 50.0;
const COLOURS: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

/// Escapes text for SVG.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// "Nice" tick positions covering `[lo, hi]`: steps of 1, 2 or 5 × 10ᵏ, about 5 of them.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = hi - lo;
    let raw = span / 5.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick label: short decimals, or exponent form for very small or large numbers.
fn label(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else if v.abs() < 1e-3 || v.abs() >= 1e5 {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// The range of the data, widened when flat.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-12)
    };
    (lo - pad, hi + pad)
}

/// One panel: title, axes, ticks, series (name, values) against `times`.
fn panel(
    svg: &mut String,
    index: usize,
    title: &str,
    times: &[f64],
    series: &[(String, Vec<f64>)],
) {
    let top = TOP + index as f64 * (PANEL_HEIGHT + GAP);
    let (x0, x1) = (LEFT, WIDTH - RIGHT);
    let (y0, y1) = (top + PANEL_HEIGHT, top);
    let (t_lo, t_hi) = (times[0], times[times.len() - 1].max(times[0] + 1e-12));
    let (v_lo, v_hi) = range(series.iter().flat_map(|(_, v)| v.iter().copied()));
    let sx = |t: f64| x0 + (t - t_lo) / (t_hi - t_lo) * (x1 - x0);
    let sy = |v: f64| y0 - (v - v_lo) / (v_hi - v_lo) * (y0 - y1);
    let _ = writeln!(
        svg,
        r#"<text x="{x0}" y="{:.1}" font-size="14" font-weight="bold">{}</text>"#,
        top - 8.0,
        escape(title)
    );
    let _ = writeln!(
        svg,
        r#"<rect x="{x0}" y="{y1}" width="{:.1}" height="{PANEL_HEIGHT}" fill="none" stroke="black"/>"#,
        x1 - x0
    );
    for t in ticks(t_lo, t_hi) {
        let x = sx(t);
        let _ = writeln!(
            svg,
            r#"<line x1="{x:.1}" y1="{y0}" x2="{x:.1}" y2="{:.1}" stroke="black"/><text x="{x:.1}" y="{:.1}" font-size="11" text-anchor="middle">{}</text>"#,
            y0 + 5.0,
            y0 + 18.0,
            label(t)
        );
    }
    for v in ticks(v_lo, v_hi) {
        let y = sy(v);
        let _ = writeln!(
            svg,
            r##"<line x1="{:.1}" y1="{y:.1}" x2="{x0}" y2="{y:.1}" stroke="black"/><line x1="{x0}" y1="{y:.1}" x2="{x1}" y2="{y:.1}" stroke="#dddddd"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{}</text>"##,
            x0 - 5.0,
            x0 - 8.0,
            y + 4.0,
            label(v)
        );
    }
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle">t (s)</text>"#,
        (x0 + x1) / 2.0,
        y0 + 34.0
    );
    for (k, (name, values)) in series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let mut points = String::new();
        // At most ~2000 points per line: plenty for 700 px.
        let stride = (values.len() / 2000).max(1);
        for (i, (t, v)) in times.iter().zip(values).enumerate() {
            if (i % stride == 0 || i + 1 == values.len()) && v.is_finite() {
                let _ = write!(points, "{:.2},{:.2} ", sx(*t), sy(*v));
            }
        }
        let _ = writeln!(
            svg,
            r#"<polyline fill="none" stroke="{colour}" stroke-width="1.5" points="{}"/>"#,
            points.trim_end()
        );
        let ly = y1 + 14.0 + 16.0 * k as f64;
        let _ = writeln!(
            svg,
            r#"<line x1="{:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{colour}" stroke-width="2"/><text x="{:.1}" y="{:.1}" font-size="11">{}</text>"#,
            x1 + 10.0,
            x1 + 30.0,
            x1 + 35.0,
            ly + 4.0,
            escape(name)
        );
    }
}

/// The SVG document.
pub fn svg(trajectory: &Trajectory) -> String {
    let times: Vec<f64> = trajectory.samples.iter().map(|s| s.t).collect();
    let closed = trajectory.samples.iter().any(|s| s.residual != 0.0);
    let panels = if closed { 3 } else { 2 };
    let height = TOP + panels as f64 * (PANEL_HEIGHT + GAP);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    if times.is_empty() {
        svg.push_str("</svg>\n");
        return svg;
    }
    let joints: Vec<(String, Vec<f64>)> = trajectory
        .names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            (
                n.clone(),
                trajectory.samples.iter().map(|s| s.q[i]).collect(),
            )
        })
        .collect();
    panel(&mut svg, 0, "joint positions q (rad or m)", &times, &joints);
    let energy = vec![(
        "total".to_string(),
        trajectory.samples.iter().map(|s| s.energy()).collect(),
    )];
    panel(&mut svg, 1, "energy T + V (J)", &times, &energy);
    if closed {
        let residual = vec![(
            "‖Φ‖".to_string(),
            trajectory.samples.iter().map(|s| s.residual).collect(),
        )];
        panel(
            &mut svg,
            2,
            "loop-closure residual ‖Φ(q)‖",
            &times,
            &residual,
        );
    }
    svg.push_str("</svg>\n");
    svg
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        assert_eq!(ticks(0.0, 5.0), vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        let t = ticks(-0.013, 0.027);
        assert!(t.iter().all(|v| (-0.013..=0.027).contains(v)));
        assert!(t.len() >= 3 && t.len() <= 7, "{t:?}");
    }

    #[test]
    fn labels_are_short() {
        assert_eq!(label(0.5), "0.5");
        assert_eq!(label(2.0), "2");
        assert_eq!(label(1e-9), "1.0e-9");
    }
}
