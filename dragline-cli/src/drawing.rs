//! The mechanism drawn at several instants: every point, and a link from each point to the
//! point its definition starts from, in the x-y plane at equal scale.

use std::fmt::Write as _;

/// One instant: point positions (x, y) and links as index pairs.
pub struct Pose {
    /// Label (e.g. `t = 2.5 s`).
    pub label: String,
    /// Points.
    pub points: Vec<[f64; 2]>,
}

const COLORS: [&str; 6] = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"];

/// An SVG drawing of the poses, sharing one equal-scale frame.
pub fn draw(title: &str, names: &[String], links: &[(usize, usize)], poses: &[Pose]) -> String {
    let (w, h, margin) = (720.0, 540.0, 50.0);
    let all = || poses.iter().flat_map(|p| p.points.iter()).filter(|p| p[0].is_finite() && p[1].is_finite());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in all() {
        (x0, x1, y0, y1) = (x0.min(p[0]), x1.max(p[0]), y0.min(p[1]), y1.max(p[1]));
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let scale =
        ((w - 2.0 * margin) / (x1 - x0).max(1e-9)).min((h - 2.0 * margin - 30.0) / (y1 - y0).max(1e-9));
    let sx = |x: f64| margin + (x - x0) * scale;
    let sy = |y: f64| h - margin - (y - y0) * scale;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(s, r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{title}</text>"#, w / 2.0);
    // a scale bar a round length long
    let bar = 10f64.powf(((x1 - x0).max(y1 - y0) / 5.0).log10().floor());
    let _ = writeln!(
        s,
        r#"<line x1="{margin}" y1="{}" x2="{}" y2="{}" stroke="black" stroke-width="2"/><text x="{}" y="{}">{bar} m</text>"#,
        h - 15.0,
        margin + bar * scale,
        h - 15.0,
        margin + bar * scale + 6.0,
        h - 11.0
    );
    for (k, pose) in poses.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        for &(a, b) in links {
            let (p, q) = (pose.points[a], pose.points[b]);
            let _ = writeln!(
                s,
                r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{color}" stroke-width="1.6" opacity="0.85"/>"#,
                sx(p[0]),
                sy(p[1]),
                sx(q[0]),
                sy(q[1])
            );
        }
        for p in &pose.points {
            let _ =
                writeln!(s, r#"<circle cx="{:.1}" cy="{:.1}" r="2.5" fill="{color}"/>"#, sx(p[0]), sy(p[1]));
        }
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" fill="{color}">{}</text>"#,
            w - 150.0,
            44.0 + 16.0 * k as f64,
            pose.label
        );
    }
    if let Some(last) = poses.last() {
        for (name, p) in names.iter().zip(&last.points) {
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="{:.1}" fill="#444">{name}</text>"##,
                sx(p[0]) + 4.0,
                sy(p[1]) - 4.0
            );
        }
    }
    s.push_str("</svg>\n");
    s
}
