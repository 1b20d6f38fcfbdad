//! SVG plots of an experiment (plotters' SVG backend; text is SVG text, no fonts needed).

use super::Band;
use crate::formats::points::IdPoint;
use crate::formats::tum::StampedPose;
use plotters::coord::CoordTranslate;
use plotters::prelude::*;

/// Colours of successive series (Matplotlib's tab10).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// One line of a [`lines`] plot: its label and its band over seeds.
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Mean and 5–95 % band per frame.
    pub band: Band,
}

/// The legend of a chart, framed and half transparent.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(200, 200, 200))
        .draw()
        .expect("drawing on a string cannot fail");
}

fn range_of(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else {
        let pad = ((hi - lo) * 0.05).max(1e-9);
        ((lo - pad).min(if lo >= 0.0 { 0.0 } else { lo - pad }), hi + pad)
    }
}

/// A line per series (its mean over seeds) with its 5–95 % band shaded, against the frame; an
/// optional reference band (e.g. the χ² band of a consistent filter) drawn in grey. `log`: a
/// logarithmic y axis.
pub fn lines(title: &str, y_label: &str, series: &[Series], reference: Option<(&str, f64, f64)>, log: bool) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 420)).into_drawing_area();
        root.fill(&WHITE).expect("drawing on a string cannot fail");
        let frames = series.iter().flat_map(|s| s.band.frames.iter().copied());
        let (x0, x1) = frames.fold((u32::MAX, 0), |(a, b), f| (a.min(f), b.max(f)));
        let (x0, x1) = if x0 > x1 { (0.0, 1.0) } else { (f64::from(x0), f64::from(x1.max(x0 + 1))) };
        let mut ys: Vec<f64> = series.iter().flat_map(|s| s.band.low.iter().chain(&s.band.high).copied()).collect();
        if let Some((_, lo, hi)) = reference {
            ys.extend([lo, hi]);
        }
        let (y0, y1) = range_of(ys.into_iter(), log);
        let mut chart_builder = ChartBuilder::on(&root);
        chart_builder.caption(title, ("sans-serif", 18)).margin(12).x_label_area_size(36).y_label_area_size(64);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc("frame")
                    .x_label_formatter(&|v| format!("{v:.0}"))
                    .y_desc(y_label)
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw()
                    .expect("mesh");
                if let Some((label, lo, hi)) = reference {
                    let grey = RGBColor(150, 150, 150);
                    chart
                        .draw_series(std::iter::once(Rectangle::new([(x0, lo), (x1, hi)], grey.mix(0.12).filled())))
                        .expect("band")
                        .label(label)
                        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], grey.mix(0.3).filled()));
                }
                for (i, s) in series.iter().enumerate() {
                    let c = PALETTE[i % PALETTE.len()];
                    let b = &s.band;
                    let mut poly: Vec<(f64, f64)> =
                        b.frames.iter().zip(&b.high).map(|(f, v)| (f64::from(*f), *v)).collect();
                    poly.extend(b.frames.iter().zip(&b.low).rev().map(|(f, v)| (f64::from(*f), *v)));
                    chart.draw_series(std::iter::once(Polygon::new(poly, c.mix(0.15).filled()))).expect("band");
                    chart
                        .draw_series(LineSeries::new(
                            b.frames.iter().zip(&b.mean).map(|(f, v)| (f64::from(*f), *v)),
                            c.stroke_width(2),
                        ))
                        .expect("line")
                        .label(s.label.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
                }
                legend(&mut chart, SeriesLabelPosition::UpperRight);
            }};
        }
        if log {
            draw!(chart_builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale()).expect("axes"));
        } else {
            draw!(chart_builder.build_cartesian_2d(x0..x1, y0..y1).expect("axes"));
        }
        root.present().expect("drawing on a string cannot fail");
    }
    svg
}

/// A metric against one swept parameter: its mean over seeds with the 5–95 % band, one point per
/// value (x: the parameter's values, numeric).
pub fn against_parameter(
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64, f64, f64)],
    log_x: bool,
) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 420)).into_drawing_area();
        root.fill(&WHITE).expect("drawing on a string cannot fail");
        let (x0, x1) = range_of(points.iter().map(|p| p.0), log_x);
        let (x0, x1) = if log_x {
            (x0, x1)
        } else {
            let pad = (x1 - x0) * 0.05;
            (x0 - pad, x1 + pad)
        };
        let (y0, y1) = range_of(points.iter().flat_map(|p| [p.2, p.3]), false);
        let c = PALETTE[0];
        let mut builder = ChartBuilder::on(&root);
        builder.caption(title, ("sans-serif", 18)).margin(12).x_label_area_size(36).y_label_area_size(64);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(x_label)
                    .y_desc(y_label)
                    .light_line_style(RGBColor(235, 235, 235))
                    .draw()
                    .expect("mesh");
                let mut poly: Vec<(f64, f64)> = points.iter().map(|p| (p.0, p.3)).collect();
                poly.extend(points.iter().rev().map(|p| (p.0, p.2)));
                chart
                    .draw_series(std::iter::once(Polygon::new(poly, c.mix(0.15).filled())))
                    .expect("band")
                    .label("5–95 % over seeds")
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], c.mix(0.3).filled()));
                chart
                    .draw_series(LineSeries::new(points.iter().map(|p| (p.0, p.1)), c.stroke_width(2)))
                    .expect("line")
                    .label("mean")
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
                chart.draw_series(points.iter().map(|p| Circle::new((p.0, p.1), 3, c.filled()))).expect("points");
                legend(&mut chart, SeriesLabelPosition::UpperLeft);
            }};
        }
        if log_x {
            draw!(builder.build_cartesian_2d((x0..x1).log_scale(), y0..y1).expect("axes"));
        } else {
            draw!(builder.build_cartesian_2d(x0..x1, y0..y1).expect("axes"));
        }
        root.present().expect("drawing on a string cannot fail");
    }
    svg
}

/// A heat map of `values[iy][ix]` (None: no value) over two parameters, with the numbers written
/// in the cells.
pub fn heatmap(
    title: &str,
    x_label: &str,
    x_ticks: &[String],
    y_label: &str,
    y_ticks: &[String],
    values: &[Vec<Option<f64>>],
    unit: &str,
) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 520)).into_drawing_area();
        root.fill(&WHITE).expect("drawing on a string cannot fail");
        let (nx, ny) = (x_ticks.len().max(1), y_ticks.len().max(1));
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
            .expect("axes");
        let xt = x_ticks.to_vec();
        let yt = y_ticks.to_vec();
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(nx * 2 + 1)
            .y_labels(ny * 2 + 1)
            .x_label_formatter(&move |v| {
                let i = (v - 0.5).round();
                if (v - 0.5 - i).abs() < 1e-6 && i >= 0.0 {
                    xt.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&move |v| {
                let i = (v - 0.5).round();
                if (v - 0.5 - i).abs() < 1e-6 && i >= 0.0 {
                    yt.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .expect("mesh");
        let finite: Vec<f64> = values.iter().flatten().flatten().copied().filter(|v| v.is_finite()).collect();
        let (lo, hi) = finite.iter().fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
        for (iy, row) in values.iter().enumerate() {
            for (ix, v) in row.iter().enumerate() {
                let (x, y) = (ix as f64, iy as f64);
                let (fill, text) = match v {
                    Some(v) if v.is_finite() => {
                        // Light yellow (low) to dark red (high), on a log scale when it spans > 10×.
                        let t = if hi > lo {
                            if lo > 0.0 && hi / lo > 10.0 {
                                (v / lo).ln() / (hi / lo).ln()
                            } else {
                                (v - lo) / (hi - lo)
                            }
                        } else {
                            0.5
                        };
                        let t = t.clamp(0.0, 1.0);
                        let c =
                            RGBColor((255.0 - 80.0 * t) as u8, (240.0 - 200.0 * t) as u8, (180.0 - 150.0 * t) as u8);
                        (c, format!("{}{unit}", three_digits(*v)))
                    }
                    _ => (RGBColor(230, 230, 230), "—".to_string()),
                };
                chart
                    .draw_series(std::iter::once(Rectangle::new([(x, y), (x + 1.0, y + 1.0)], fill.filled())))
                    .expect("cell");
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (x + 0.5, y + 0.5),
                        ("sans-serif", 13).into_font().color(&BLACK).pos(plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Center,
                            plotters::style::text_anchor::VPos::Center,
                        )),
                    )))
                    .expect("label");
            }
        }
        root.present().expect("drawing on a string cannot fail");
    }
    svg
}

/// A number with three significant digits, for labels.
fn three_digits(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// The world plane a view shows: two axes of (x, y, z) and their names.
#[derive(Clone, Copy, Debug)]
pub struct Plane {
    /// Horizontal axis index.
    pub h: usize,
    /// Vertical axis index.
    pub v: usize,
    /// Flip the vertical axis (e.g. −y up for a camera frame, y down).
    pub flip_v: bool,
}

impl Plane {
    fn name(&self, i: usize, flip: bool) -> String {
        format!("{}{}", if flip { "−" } else { "" }, ["x", "y", "z"][i])
    }
}

/// The true trajectory (red) and the estimate (blue), true points (grey) and map points (blue)
/// in one plane of the world.
pub fn trajectory(
    title: &str,
    truth: &[StampedPose],
    estimate: &[StampedPose],
    truth_points: &[IdPoint],
    map: &[IdPoint],
    plane: Plane,
) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 560)).into_drawing_area();
        root.fill(&WHITE).expect("drawing on a string cannot fail");
        let p = |v: &nalgebra::Vector3<f64>| (v[plane.h], if plane.flip_v { -v[plane.v] } else { v[plane.v] });
        let path: Vec<(f64, f64)> = truth.iter().chain(estimate).map(|s| p(&s.pose.position)).collect();
        // Fit the path and the points near it (a distant cluster must not shrink the view).
        let (pmin_x, pmax_x) = path.iter().fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.0), b.max(q.0)));
        let (pmin_y, pmax_y) = path.iter().fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.1), b.max(q.1)));
        let reach = ((pmax_x - pmin_x).max(pmax_y - pmin_y)).max(1.0) * 4.0;
        let near = |q: &(f64, f64)| {
            (q.0 - (pmin_x + pmax_x) / 2.0).abs() < reach && (q.1 - (pmin_y + pmax_y) / 2.0).abs() < reach
        };
        let pts: Vec<(f64, f64)> = truth_points.iter().chain(map).map(|i| p(&i.position)).filter(near).collect();
        let all = path.iter().chain(&pts);
        let (x0, x1) = all.clone().fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.0), b.max(q.0)));
        let (y0, y1) = all.fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.1), b.max(q.1)));
        let (x0, x1, y0, y1) = if x0 > x1 { (-1.0, 1.0, -1.0, 1.0) } else { (x0, x1, y0, y1) };
        // Equal scales on both axes.
        let (w, h) = (x1 - x0, y1 - y0);
        let scale = (w / 680.0).max(h / 460.0).max(1e-9) * 1.08;
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let (x0, x1, y0, y1) = (cx - 340.0 * scale, cx + 340.0 * scale, cy - 230.0 * scale, cy + 230.0 * scale);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)
            .expect("axes");
        chart
            .configure_mesh()
            .x_desc(plane.name(plane.h, false))
            .y_desc(plane.name(plane.v, plane.flip_v))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()
            .expect("mesh");
        let grey = RGBColor(160, 160, 160);
        let blue = RGBColor(31, 119, 180);
        let red = RGBColor(214, 39, 40);
        if !truth_points.is_empty() {
            chart
                .draw_series(
                    truth_points.iter().map(|i| p(&i.position)).filter(near).map(|q| Circle::new(q, 2, grey.filled())),
                )
                .expect("points")
                .label("true points")
                .legend(move |(x, y)| Circle::new((x + 9, y), 3, grey.filled()));
        }
        chart
            .draw_series(
                map.iter().map(|i| p(&i.position)).filter(near).map(|q| Circle::new(q, 2, blue.mix(0.7).filled())),
            )
            .expect("map")
            .label("map")
            .legend(move |(x, y)| Circle::new((x + 9, y), 3, blue.filled()));
        if !truth.is_empty() {
            chart
                .draw_series(LineSeries::new(truth.iter().map(|s| p(&s.pose.position)), red.stroke_width(2)))
                .expect("truth")
                .label("true path")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], red.stroke_width(2)));
        }
        chart
            .draw_series(LineSeries::new(estimate.iter().map(|s| p(&s.pose.position)), blue.stroke_width(2)))
            .expect("estimate")
            .label("estimate")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2)));
        legend(&mut chart, SeriesLabelPosition::UpperLeft);
        root.present().expect("drawing on a string cannot fail");
    }
    svg
}
