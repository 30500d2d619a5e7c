//! A log-log line plot as SVG, written by hand (the CLI's plotter is private to its binary):
//! cost against N, one line per measured quantity, with a dashed slope-1 guide. Text is laid
//! out by the viewer, so no font is needed.

use std::fmt::Write as _;

/// One measured line.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// (N, cost) points; non-positive or non-finite values are left out.
    pub points: Vec<(f64, f64)>,
}

const W: f64 = 720.0;
const H: f64 = 480.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 250.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 60.0;
const COLORS: [&str; 8] =
    ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2"];

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// The SVG of `series` on log-log axes, with a slope-1 guide through the first point of the
/// first series. Returns `None` if no point is plottable.
pub fn loglog(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> Option<String> {
    let ok = |&(x, y): &(f64, f64)| x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite();
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.points.iter().copied().filter(ok)).collect();
    if all.is_empty() {
        return None;
    }
    let decade = |v: f64, up: bool| if up { v.log10().ceil() } else { v.log10().floor() };
    let (x0, x1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y0, y1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let (lx0, lx1) = (x0.log2().floor(), x1.log2().ceil().max(x0.log2().floor() + 1.0));
    let (ly0, ly1) = (decade(y0, false), decade(y1, true).max(decade(y0, false) + 1.0));
    let (pw, ph) = (W - LEFT - RIGHT, H - TOP - BOTTOM);
    let px = |x: f64| LEFT + (x.log2() - lx0) / (lx1 - lx0) * pw;
    let py = |y: f64| TOP + ph - (y.log10() - ly0) / (ly1 - ly0) * ph;
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(w, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
    let _ = writeln!(
        w,
        r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{}</text>"#,
        LEFT + pw / 2.0,
        escape(title)
    );
    // grid and ticks: powers of 2 in x, decades in y
    let mut e = lx0;
    while e <= lx1 + 1e-9 {
        let x = px(2f64.powf(e));
        let _ =
            writeln!(w, r##"<line x1="{x:.1}" y1="{TOP}" x2="{x:.1}" y2="{:.1}" stroke="#ddd"/>"##, TOP + ph);
        let _ = writeln!(
            w,
            r#"<text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            TOP + ph + 18.0,
            2f64.powf(e)
        );
        e += 1.0;
    }
    let mut e = ly0;
    while e <= ly1 + 1e-9 {
        let y = py(10f64.powf(e));
        let _ = writeln!(
            w,
            r##"<line x1="{LEFT}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/>"##,
            LEFT + pw
        );
        let _ =
            writeln!(w, r#"<text x="{:.1}" y="{:.1}" text-anchor="end">1e{e}</text>"#, LEFT - 6.0, y + 4.0);
        e += 1.0;
    }
    let _ =
        writeln!(w, r##"<rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="#333"/>"##);
    let _ = writeln!(
        w,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
        LEFT + pw / 2.0,
        H - 18.0,
        escape(x_label)
    );
    let _ = writeln!(
        w,
        r#"<text transform="translate(20 {:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
        TOP + ph / 2.0,
        escape(y_label)
    );
    // slope-1 guide through the first plottable point of the first series that has one
    if let Some(&(gx, gy)) = series.iter().find_map(|s| s.points.iter().find(|p| ok(p))) {
        let (xa, xb) = (2f64.powf(lx0), 2f64.powf(lx1));
        let (ya, yb) = (gy * xa / gx, gy * xb / gx);
        let _ = writeln!(
            w,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#888" stroke-dasharray="6 4" clip-path="url(#plot)"/>"##,
            px(xa),
            py(ya),
            px(xb),
            py(yb)
        );
    }
    let _ = writeln!(
        w,
        r#"<clipPath id="plot"><rect x="{LEFT}" y="{TOP}" width="{pw}" height="{ph}"/></clipPath>"#
    );
    for (i, sr) in series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let pts: Vec<String> =
            sr.points.iter().filter(|p| ok(p)).map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y))).collect();
        if pts.is_empty() {
            continue;
        }
        let _ = writeln!(
            w,
            r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="2"/>"#,
            pts.join(" ")
        );
        for p in &pts {
            let (x, y) = p.split_once(',').unwrap_or(("0", "0"));
            let _ = writeln!(w, r#"<circle cx="{x}" cy="{y}" r="3" fill="{color}"/>"#);
        }
        let ly = TOP + 14.0 + 20.0 * i as f64;
        let lx = LEFT + pw + 14.0;
        let _ = writeln!(
            w,
            r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{color}" stroke-width="2"/>"#,
            lx + 24.0
        );
        let _ = writeln!(w, r#"<text x="{}" y="{}">{}</text>"#, lx + 30.0, ly + 4.0, escape(&sr.label));
    }
    let ly = TOP + 14.0 + 20.0 * series.len() as f64;
    let lx = LEFT + pw + 14.0;
    let _ = writeln!(
        w,
        r##"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="#888" stroke-dasharray="6 4"/>"##,
        lx + 24.0
    );
    let _ = writeln!(w, r#"<text x="{}" y="{}">slope 1 (linear in N)</text>"#, lx + 30.0, ly + 4.0);
    let _ = writeln!(w, "</svg>");
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plot_has_every_series_and_the_guide() {
        let series = vec![
            Series { label: "a & b".into(), points: vec![(4.0, 1e-3), (16.0, 4e-3), (64.0, 2e-2)] },
            Series { label: "skipped".into(), points: vec![(4.0, 0.0), (16.0, f64::NAN)] },
        ];
        let svg = loglog("t", "N", "s", &series).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<polyline").count(), 1);
        assert_eq!(svg.matches("<circle").count(), 3);
        assert!(svg.contains("a &amp; b") && svg.contains("slope 1"));
        assert!(loglog("t", "N", "s", &series[1..]).is_none());
    }
}
