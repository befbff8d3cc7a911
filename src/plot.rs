//! The sweep's chart: run time (log scale) against an error metric, one
//! labelled point per configuration, the Pareto front, peers marked apart, a
//! legend; drawn on a [`Canvas`] with the built-in bitmap font (no system
//! fonts, no plotting library).

use image::{Rgba, RgbaImage};

use crate::canvas::{Canvas, CanvasError};
use crate::font;

/// One point of the chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Label drawn next to it.
    pub label: String,
    /// Time, ms (> 0).
    pub time_ms: f64,
    /// The metric.
    pub value: f64,
    /// Family (colour); peers use their own marker.
    pub group: String,
    /// An external measurement.
    pub peer: bool,
}

/// What the chart shows.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotSpec {
    /// Title line.
    pub title: String,
    /// Y-axis label.
    pub y_label: String,
    /// Whether larger values are better (PSNR, SSIM) or worse (RMSE, FLIP).
    pub higher_is_better: bool,
}

const W: u32 = 1600;
const H: u32 = 1000;
const LEFT: f64 = 120.0;
const RIGHT: f64 = 1290.0;
const TOP: f64 = 90.0;
const BOTTOM: f64 = 900.0;
const S: u32 = 2;

const BG: Rgba<u8> = Rgba([255, 255, 255, 255]);
const INK: Rgba<u8> = Rgba([20, 20, 20, 255]);
const GRID: Rgba<u8> = Rgba([225, 225, 225, 255]);
const FRONT: Rgba<u8> = Rgba([90, 90, 90, 255]);
const PEER: Rgba<u8> = Rgba([210, 30, 40, 255]);

/// Colour of a configuration family.
#[must_use]
pub fn group_colour(group: &str) -> Rgba<u8> {
    match group {
        "nearest" => Rgba([120, 120, 120, 255]),
        "bilinear" => Rgba([150, 95, 40, 255]),
        "trilinear" => Rgba([30, 100, 200, 255]),
        "aniso" => Rgba([30, 150, 60, 255]),
        "feline" => Rgba([140, 60, 170, 255]),
        "ewa" => Rgba([235, 130, 20, 255]),
        "ssaa" => Rgba([200, 40, 120, 255]),
        "msaa" => Rgba([90, 90, 200, 255]),
        _ => Rgba([0, 160, 170, 255]),
    }
}

/// Indices of the non-peer points on the Pareto front (no other point is both
/// faster and at least as good), by increasing time.
#[must_use]
pub fn pareto(points: &[Point], higher_is_better: bool) -> Vec<usize> {
    let better = |a: f64, b: f64| if higher_is_better { a > b } else { a < b };
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| {
            !points[i].peer && points[i].time_ms.is_finite() && points[i].value.is_finite()
        })
        .collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .time_ms
            .total_cmp(&points[b].time_ms)
            .then_with(|| {
                if higher_is_better {
                    points[b].value.total_cmp(&points[a].value)
                } else {
                    points[a].value.total_cmp(&points[b].value)
                }
            })
    });
    let mut front = Vec::new();
    let mut best: Option<f64> = None;
    for i in idx {
        if best.is_none_or(|b| better(points[i].value, b)) {
            best = Some(points[i].value);
            front.push(i);
        }
    }
    front
}

/// A "nice" tick step (1, 2 or 5 times a power of ten) for a span.
fn nice_step(span: f64, ticks: f64) -> f64 {
    let raw = (span / ticks).max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

fn fmt_num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}").trim_end_matches(".0").to_owned()
    } else if a >= 1.0 {
        let s = format!("{v:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    }
}

#[allow(clippy::cast_possible_truncation)]
fn px(v: f64) -> f32 {
    v as f32
}

#[allow(clippy::cast_possible_truncation)]
fn ipx(v: f64) -> i64 {
    v.round() as i64
}

/// Text height at scale `S`.
fn text_h() -> f64 {
    f64::from(font::CAP_HEIGHT * S)
}

/// Draws the chart.
///
/// # Errors
/// Never for the fixed size; kept for the canvas contract.
pub fn plot(points: &[Point], spec: &PlotSpec) -> Result<RgbaImage, CanvasError> {
    let mut c = Canvas::new(W, H, BG)?;
    let good: Vec<&Point> = points
        .iter()
        .filter(|p| p.time_ms > 0.0 && p.time_ms.is_finite() && p.value.is_finite())
        .collect();
    // Ranges.
    let (mut t0, mut t1, mut v0, mut v1) =
        (f64::INFINITY, 0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for p in &good {
        t0 = t0.min(p.time_ms.log10());
        t1 = t1.max(p.time_ms.log10());
        v0 = v0.min(p.value);
        v1 = v1.max(p.value);
    }
    if good.is_empty() {
        (t0, t1, v0, v1) = (0.0, 1.0, 0.0, 1.0);
    }
    if t1 - t0 < 0.3 {
        let m = (t0 + t1) / 2.0;
        (t0, t1) = (m - 0.15, m + 0.15);
    }
    if v1 - v0 < 1e-9 {
        (v0, v1) = (v0 - 0.5, v1 + 0.5);
    }
    let (tp, vp) = ((t1 - t0) * 0.06, (v1 - v0) * 0.08);
    let (t0, t1, v0, v1) = (t0 - tp, t1 + tp, v0 - vp, v1 + vp);
    let xof = |t: f64| LEFT + (t.log10() - t0) / (t1 - t0) * (RIGHT - LEFT);
    let yof = |v: f64| BOTTOM - (v - v0) / (v1 - v0) * (BOTTOM - TOP);

    // Grid and ticks: x at 1, 2, 5 x 10^k ms.
    let mut k = t0.floor() as i32 - 1;
    while f64::from(k) <= t1 {
        for m in [1.0, 2.0, 5.0] {
            let t = m * 10f64.powi(k);
            let lt = t.log10();
            if lt < t0 || lt > t1 {
                continue;
            }
            let x = xof(t);
            c.line(px(x), px(TOP), px(x), px(BOTTOM), 1.0, GRID);
            c.line(px(x), px(BOTTOM), px(x), px(BOTTOM + 8.0), 2.0, INK);
            let l = fmt_num(t);
            let lw = f64::from(font::text_width(&l, S));
            c.text(ipx(x - lw / 2.0), ipx(BOTTOM + 14.0), &l, S, INK);
        }
        k += 1;
    }
    let step = nice_step(v1 - v0, 7.0);
    let mut v = (v0 / step).ceil() * step;
    while v <= v1 {
        let y = yof(v);
        c.line(px(LEFT), px(y), px(RIGHT), px(y), 1.0, GRID);
        c.line(px(LEFT - 8.0), px(y), px(LEFT), px(y), 2.0, INK);
        let l = fmt_num(v);
        let lw = f64::from(font::text_width(&l, S));
        c.text(ipx(LEFT - 14.0 - lw), ipx(y - text_h() / 2.0), &l, S, INK);
        v += step;
    }
    // Axes.
    c.line(px(LEFT), px(BOTTOM), px(RIGHT), px(BOTTOM), 2.0, INK);
    c.line(px(LEFT), px(TOP), px(LEFT), px(BOTTOM), 2.0, INK);
    c.text(ipx(LEFT), 20, &spec.title, S, INK);
    c.text(ipx(LEFT - 100.0), ipx(TOP - 30.0), &spec.y_label, S, INK);
    let xl = "median render time, ms (log scale)";
    let xw = f64::from(font::text_width(xl, S));
    c.text(
        ipx((LEFT + RIGHT - xw) / 2.0),
        ipx(BOTTOM + 50.0),
        xl,
        S,
        INK,
    );

    // Pareto front (texrast points), as a staircase.
    let front = pareto(points, spec.higher_is_better);
    for w in front.windows(2) {
        let (a, b) = (&points[w[0]], &points[w[1]]);
        let (xa, ya, xb, yb) = (xof(a.time_ms), yof(a.value), xof(b.time_ms), yof(b.value));
        c.line(px(xa), px(ya), px(xb), px(ya), 2.0, FRONT);
        c.line(px(xb), px(ya), px(xb), px(yb), 2.0, FRONT);
    }

    // Points, then labels placed where they overlap nothing drawn so far.
    let mut boxes: Vec<(f64, f64, f64, f64)> = Vec::new();
    for p in &good {
        let (x, y) = (xof(p.time_ms), yof(p.value));
        if p.peer {
            c.fill_rect(ipx(x - 7.0), ipx(y - 7.0), 14, 14, INK);
            c.fill_rect(ipx(x - 5.0), ipx(y - 5.0), 10, 10, PEER);
        } else {
            c.point(px(x), px(y), 7.0, INK);
            c.point(px(x), px(y), 5.5, group_colour(&p.group));
        }
        boxes.push((x - 8.0, y - 8.0, x + 8.0, y + 8.0));
    }
    // Keep labels off the legend (drawn below, at the right).
    boxes.push((RIGHT + 35.0, TOP - 10.0, f64::from(W), TOP + 380.0));
    let overlaps = |b: (f64, f64, f64, f64), all: &[(f64, f64, f64, f64)]| {
        all.iter()
            .any(|o| b.0 < o.2 && o.0 < b.2 && b.1 < o.3 && o.1 < b.3)
            || b.0 < LEFT
            || b.2 > f64::from(W) - 4.0
            || b.1 < TOP - 10.0
            || b.3 > BOTTOM
    };
    for p in &good {
        let (x, y) = (xof(p.time_ms), yof(p.value));
        let lw = f64::from(font::text_width(&p.label, S));
        let th = text_h();
        let cands = [
            (x + 11.0, y - th / 2.0),
            (x - 11.0 - lw, y - th / 2.0),
            (x - lw / 2.0, y - 12.0 - th),
            (x - lw / 2.0, y + 12.0),
            (x + 9.0, y - 9.0 - th),
            (x + 9.0, y + 9.0),
            (x - 9.0 - lw, y - 9.0 - th),
            (x - 9.0 - lw, y + 9.0),
            (x + 11.0, y - 2.2 * th),
            (x + 11.0, y + 1.2 * th),
        ];
        let pick = cands
            .iter()
            .map(|&(lx, ly)| (lx, ly, lx + lw, ly + th))
            .find(|b| !overlaps(*b, &boxes))
            .unwrap_or((cands[0].0, cands[0].1, cands[0].0 + lw, cands[0].1 + th));
        let colour = if p.peer { PEER } else { INK };
        c.text(ipx(pick.0), ipx(pick.1), &p.label, S, colour);
        boxes.push((pick.0 - 2.0, pick.1 - 2.0, pick.2 + 2.0, pick.3 + 2.0));
    }

    // Legend.
    let lx = RIGHT + 40.0;
    let mut ly = TOP;
    c.text(ipx(lx), ipx(ly), "legend", S, INK);
    ly += 30.0;
    let mut groups: Vec<&str> = Vec::new();
    for p in points.iter().filter(|p| !p.peer) {
        if !groups.contains(&p.group.as_str()) {
            groups.push(&p.group);
        }
    }
    for g in groups {
        c.point(px(lx + 8.0), px(ly + 7.0), 7.0, INK);
        c.point(px(lx + 8.0), px(ly + 7.0), 5.5, group_colour(g));
        c.text(ipx(lx + 26.0), ipx(ly), g, S, INK);
        ly += 28.0;
    }
    if points.iter().any(|p| p.peer) {
        c.fill_rect(ipx(lx + 1.0), ipx(ly), 14, 14, INK);
        c.fill_rect(ipx(lx + 3.0), ipx(ly + 2.0), 10, 10, PEER);
        c.text(ipx(lx + 26.0), ipx(ly), "peer", S, PEER);
        ly += 28.0;
    }
    c.line(
        px(lx),
        px(ly + 7.0),
        px(lx + 18.0),
        px(ly + 7.0),
        2.0,
        FRONT,
    );
    c.text(ipx(lx + 26.0), ipx(ly), "Pareto front", S, INK);
    ly += 40.0;
    let note = if spec.higher_is_better {
        "higher is better"
    } else {
        "lower is better"
    };
    c.text(ipx(lx), ipx(ly), note, S, INK);
    Ok(c.into_image())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(label: &str, t: f64, v: f64, peer: bool) -> Point {
        Point {
            label: label.into(),
            time_ms: t,
            value: v,
            group: "aniso".into(),
            peer,
        }
    }

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let pts = [
            p("a", 1.0, 10.0, false),
            p("b", 2.0, 9.0, false), // slower and worse than a
            p("c", 3.0, 20.0, false),
            p("d", 0.5, 50.0, true),  // a peer: not on our front
            p("e", 5.0, 20.0, false), // ties c, slower
            p("f", 9.0, 30.0, false),
        ];
        assert_eq!(pareto(&pts, true), vec![0, 2, 5]);
        // Lower is better: a (1 ms, 10) then b (9 < 10).
        assert_eq!(pareto(&pts, false), vec![0, 1]);
    }

    #[test]
    fn plot_draws_points_labels_and_legend() {
        let pts = [
            p("fast", 2.0, 20.0, false),
            p("slow", 50.0, 35.0, false),
            p("peer", 10.0, 30.0, true),
        ];
        let spec = PlotSpec {
            title: "t".into(),
            y_label: "PSNR, dB".into(),
            higher_is_better: true,
        };
        let img = plot(&pts, &spec).unwrap();
        assert_eq!(img.dimensions(), (W, H));
        assert!(img.pixels().any(|q| *q == PEER));
        assert!(img.pixels().any(|q| *q == group_colour("aniso")));
        // Degenerate input still draws.
        assert!(plot(&[], &spec).is_ok());
        assert!(plot(&[p("x", f64::NAN, 1.0, false)], &spec).is_ok());
    }

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(10.0, 5.0), 2.0);
        assert_eq!(nice_step(0.7, 7.0), 0.1);
        assert_eq!(nice_step(40.0, 7.0), 5.0);
    }
}
