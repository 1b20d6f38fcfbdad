//! A sweep's results for a person: the summary table printed, and the SVG plots drawn from the
//! runs' rows and per-frame files.

use super::runs::{keeps_paths, run_file, write_atomic};
use monoslam::experiment::plot::{self, Plane, Series};
use monoslam::experiment::{
    Experiment, RunSpec, Source, anees_band, anees_in_band, ate_percent, band, mean_and_quantiles, parse_frames_csv,
};
use monoslam::formats::points::parse_points;
use monoslam::formats::tum::parse_tum;
use monoslam::metrics::chi2::chi2_quantile;
use monoslam::run::FrameReport;
use std::path::Path;

/// The field `name` of a row (the parameters, then `SUMMARY_COLUMNS`, then the time).
fn field<'r>(e: &Experiment, row: &'r [String], name: &str) -> Option<&'r str> {
    let i = e.parameters.len() + monoslam::experiment::SUMMARY_COLUMNS.iter().position(|c| *c == name)?;
    row.get(i).map(String::as_str)
}

/// A numeric field of a row.
fn column(e: &Experiment, row: &[String], name: &str) -> Option<f64> {
    field(e, row, name).and_then(|v| v.parse().ok())
}

/// `noise.pixel_std = 1, …` (a parameter that sets several paths is named by its first).
fn point_label(e: &Experiment, point: usize) -> String {
    let parts: Vec<String> = e
        .parameters
        .iter()
        .zip(&e.points[point])
        .map(|(k, v)| format!("{} = {}", k.split(',').next().unwrap_or(k).trim(), monoslam::experiment::value_text(v)))
        .collect();
    if parts.is_empty() { e.name.clone() } else { parts.join(", ") }
}

pub fn print_summary(e: &Experiment, plan: &[RunSpec], rows: &[Option<Vec<String>>], out: &Path) {
    outln!("{} — {}", e.name, e.description);
    outln!(
        "  {:<44} {:>5} {:>16} {:>14} {:>10} {:>14} {:>12} {:>9} {:>9}",
        "point",
        "runs",
        "Sim(3) ATE/len",
        "reproj. RMS",
        "mean NEES",
        "ANEES in band",
        "scale in 2σ",
        "untrusted",
        "diverged"
    );
    for point in 0..e.points.len() {
        let rs: Vec<&Vec<String>> =
            plan.iter().zip(rows).filter(|(r, _)| r.point == point).filter_map(|(_, row)| row.as_ref()).collect();
        let mean = |f: &dyn Fn(&Vec<String>) -> Option<f64>| {
            let v: Vec<f64> = rs.iter().filter_map(|r| f(r)).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        };
        let ate = mean(&|r| Some(100.0 * column(e, r, "ate_rmse_sim3")? / column(e, r, "trajectory_length")?));
        let reproj = mean(&|r| column(e, r, "reprojection_rms_settled"));
        let nees = mean(&|r| column(e, r, "mean_nees"));
        let in_2sigma = mean(&|r| column(e, r, "scale_in_2sigma").map(|s| 100.0 * s));
        let anees = anees_in_band(&point_frames(out, plan, rows, point)).map(|a| 100.0 * a.share);
        let untrusted = rs.iter().filter(|r| field(e, r, "trusted") == Some("false")).count();
        let diverged = rs.iter().filter(|r| field(e, r, "diverged") == Some("true")).count();
        let show = |v: Option<f64>, unit: &str| v.map_or("—".to_string(), |x| format!("{x:.3}{unit}"));
        let pct = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.0} %"));
        outln!(
            "  {:<44} {:>5} {:>16} {:>14} {:>10} {:>14} {:>12} {:>9} {:>9}",
            point_label(e, point),
            rs.len(),
            show(ate, " %"),
            show(reproj, " px"),
            show(nees, ""),
            pct(anees),
            pct(in_2sigma),
            untrusted,
            diverged
        );
    }
}

/// The per-frame rows of every finished run of a point.
fn point_frames(out: &Path, plan: &[RunSpec], rows: &[Option<Vec<String>>], point: usize) -> Vec<Vec<FrameReport>> {
    plan.iter()
        .zip(rows)
        .filter(|(r, row)| r.point == point && row.is_some())
        .filter_map(|(r, _)| parse_frames_csv(&std::fs::read_to_string(run_file(out, r, "frames.csv")).ok()?).ok())
        .collect()
}

pub fn write_plots(
    e: &Experiment,
    plan: &[RunSpec],
    rows: &[Option<Vec<String>>],
    out: &Path,
) -> anyhow::Result<Vec<String>> {
    let dir = out.join("plots");
    let mut written = Vec::new();
    let mut save = |name: &str, svg: String| -> anyhow::Result<()> {
        let p = dir.join(name);
        write_atomic(&p, &svg)?;
        written.push(p.display().to_string());
        Ok(())
    };
    let frames: Vec<Vec<Vec<FrameReport>>> = (0..e.points.len()).map(|p| point_frames(out, plan, rows, p)).collect();
    let seeds = e.seeds.len();
    let series = |value: &dyn Fn(&FrameReport) -> Option<f64>| -> Vec<Series> {
        frames
            .iter()
            .enumerate()
            .filter(|(_, runs)| !runs.is_empty())
            .map(|(p, runs)| {
                let refs: Vec<&[FrameReport]> = runs.iter().map(Vec::as_slice).collect();
                Series { label: point_label(e, p), band: band(&refs, value) }
            })
            .filter(|s| !s.band.frames.is_empty())
            .collect()
    };
    let over = if seeds > 1 { format!(" (mean and 5–95 % over {seeds} seeds)") } else { String::new() };
    let error = series(&|f| f.position_error);
    if !error.is_empty() {
        save("position_error.svg", plot::lines(&format!("Position error{over}"), "‖r̂ − r‖ (m)", &error, None, false))?;
    }
    save(
        "reprojection.svg",
        plot::lines(
            &format!("Reprojection RMS{over}"),
            "RMS of z − h(x̂) (px)",
            &series(&|f| f.reprojection_rms),
            None,
            false,
        ),
    )?;
    let nees = series(&|f| f.nees);
    if !nees.is_empty() {
        let band = anees_band(seeds);
        let label = format!("95 % band of a {seeds}-seed mean");
        save(
            "nees.svg",
            plot::lines(&format!("Position NEES{over}"), "NEES (3 dof)", &nees, Some((&label, band.0, band.1)), true),
        )?;
    }
    let nis = series(&|f| f.nis_per_dof());
    if !nis.is_empty() {
        // The band of a mean over seeds of NIS/dof, at the typical dof of the first series.
        let mut dofs: Vec<usize> = frames[0].iter().flatten().map(|f| f.nis_dof).filter(|d| *d > 0).collect();
        dofs.sort_unstable();
        let dof = dofs.get(dofs.len() / 2).copied().unwrap_or(2) as f64 * seeds as f64;
        let band = (chi2_quantile(0.025, dof) / dof, chi2_quantile(0.975, dof) / dof);
        save(
            "nis.svg",
            plot::lines(&format!("NIS / dof{over}"), "NIS / dof", &nis, Some(("95 % χ² band", band.0, band.1)), false),
        )?;
    }
    // A metric against a single numeric parameter.
    let ate_pct = |r: &Vec<String>| ate_percent(column(e, r, "ate_rmse_sim3"), column(e, r, "trajectory_length"));
    if e.parameters.len() == 1 && e.points.len() > 1 && e.points.iter().all(|p| p[0].is_number()) {
        let mut pts = Vec::new();
        let mut reproj = Vec::new();
        for (p, values) in e.points.iter().enumerate() {
            let rs: Vec<&Vec<String>> =
                plan.iter().zip(rows).filter(|(r, _)| r.point == p).filter_map(|(_, row)| row.as_ref()).collect();
            let x = values[0].as_f64().unwrap_or(0.0);
            let a: Vec<f64> = rs.iter().filter_map(|r| ate_pct(r)).collect();
            if let Some((m, lo, hi)) = mean_and_quantiles(&a) {
                pts.push((x, m, lo, hi));
            }
            let b: Vec<f64> = rs.iter().filter_map(|r| column(e, r, "reprojection_rms_settled")).collect();
            if let Some((m, lo, hi)) = mean_and_quantiles(&b) {
                reproj.push((x, m, lo, hi));
            }
        }
        let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let log_x = xs.iter().all(|x| *x > 0.0)
            && xs.iter().cloned().fold(0.0, f64::max) / xs.iter().cloned().fold(f64::MAX, f64::min) > 20.0;
        let name = e.parameters[0].split(',').next().unwrap_or_default().trim().to_string();
        let figures = [
            ("ate_vs_parameter.svg", "Sim(3) ATE", "Sim(3) ATE / trajectory length (%)", &pts),
            ("reprojection_vs_parameter.svg", "Reprojection RMS (frames 30 on)", "reprojection RMS (px)", &reproj),
        ];
        for (file, what, y_label, points) in figures {
            if !points.is_empty() {
                let title = format!("{what} against {name}{over}");
                save(file, plot::against_parameter(&title, &e.parameters[0], y_label, points, log_x))?;
            }
        }
    }
    // The heat map of two parameters.
    if e.parameters.len() == 2 {
        let distinct = |i: usize| {
            let mut v: Vec<serde_json::Value> = Vec::new();
            for p in &e.points {
                if !v.contains(&p[i]) {
                    v.push(p[i].clone());
                }
            }
            v
        };
        let (xs, ys) = (distinct(0), distinct(1));
        let cells: Vec<Vec<Option<f64>>> = ys
            .iter()
            .map(|y| {
                xs.iter()
                    .map(|x| {
                        let p = e.points.iter().position(|p| &p[0] == x && &p[1] == y)?;
                        let a: Vec<f64> = plan
                            .iter()
                            .zip(rows)
                            .filter(|(r, _)| r.point == p)
                            .filter_map(|(_, row)| ate_pct(row.as_ref()?))
                            .collect();
                        mean_and_quantiles(&a).map(|m| m.0)
                    })
                    .collect()
            })
            .collect();
        let ticks = |v: &[serde_json::Value]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        save(
            "ate_heatmap.svg",
            plot::heatmap(
                &format!("Sim(3) ATE / trajectory length (mean over {seeds} seeds)"),
                &e.parameters[0],
                &ticks(&xs),
                &e.parameters[1],
                &ticks(&ys),
                &cells,
                " %",
            ),
        )?;
    }
    // The path and the map of the first seed of each point, when there are few points.
    let planes = match e.source {
        Source::Scene(_) => {
            [("top", Plane { h: 0, v: 1, flip_v: false }), ("side", Plane { h: 0, v: 2, flip_v: false })]
        }
        Source::Tracks { .. } => {
            [("top", Plane { h: 0, v: 2, flip_v: false }), ("side", Plane { h: 0, v: 1, flip_v: true })]
        }
    };
    let with_paths = if e.points.len() <= 3 { e.points.len() } else { 0 };
    for (i, run) in plan.iter().filter(|r| keeps_paths(e, r)).take(with_paths).enumerate() {
        let read_tum = |s: &str| {
            std::fs::read_to_string(run_file(out, run, s)).ok().and_then(|t| parse_tum(&t).ok()).unwrap_or_default()
        };
        let read_pts = |s: &str| {
            std::fs::read_to_string(run_file(out, run, s)).ok().and_then(|t| parse_points(&t).ok()).unwrap_or_default()
        };
        let (est, truth, map, true_pts) =
            (read_tum("trajectory.tum"), read_tum("truth.tum"), read_pts("map.txt"), read_pts("truth-points.txt"));
        if est.is_empty() {
            continue;
        }
        for (view, plane) in planes {
            let title = format!("{} — {} view", point_label(e, run.point), view);
            let suffix =
                if plan.iter().filter(|r| keeps_paths(e, r)).count() > 1 { format!("_{i}") } else { String::new() };
            save(
                &format!("trajectory_{view}{suffix}.svg"),
                plot::trajectory(&title, &truth, &est, &true_pts, &map, plane),
            )?;
        }
    }
    Ok(written)
}
