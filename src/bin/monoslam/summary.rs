//! The summary table that `run` and `demo` print.

use monoslam::run::RunOutput;

/// `v` with its unit, or "n/a (why)" (a value that is not finite is shown as n/a too: nothing
/// non-finite is printed).
fn opt_why(v: Option<f64>, unit: &str, digits: usize, why: &str) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}{unit}"),
        _ => format!("n/a ({why})"),
    }
}

/// A measure of the innovations: none when nothing was measured.
fn opt(v: Option<f64>, unit: &str, digits: usize) -> String {
    opt_why(v, unit, digits, "nothing measured")
}

/// A measure against the truth (which was given): none when the estimate could not be aligned
/// with it or no frame had both.
fn opt_truth(v: Option<f64>, unit: &str, digits: usize) -> String {
    opt_why(v, unit, digits, "no alignment: too few frames with truth, or a path with no extent")
}

/// Prints the summary of a run.
pub fn print(source: &str, out: &RunOutput) {
    let m = &out.report.metrics;
    let f = &out.report.per_frame;
    let t = &out.report.timing;
    let n = f.len().max(1) as f64;
    let mean = |g: &dyn Fn(&monoslam::run::FrameReport) -> usize| f.iter().map(g).sum::<usize>() as f64 / n;
    let (first, last) = (f.first().map_or(0, |x| x.frame), f.last().map_or(0, |x| x.frame));
    outln!("{source}");
    outln!(
        "  frames              {} ({first}..={last}); step median {:.2} ms, max {:.2} ms, total {:.0} ms",
        m.frames,
        t.step_ms_median,
        t.step_ms_max,
        t.total_ms
    );
    outln!(
        "  features            in state: mean {:.1}, max {}; measured per frame: mean {:.1}",
        mean(&|x| x.features_in_state),
        f.iter().map(|x| x.features_in_state).max().unwrap_or(0),
        mean(&|x| x.measured),
    );
    outln!(
        "  rejected            {} in all: {} by the χ² gate, {} by 1-point RANSAC, {} unpredictable",
        m.rejected,
        m.rejected_by_gate,
        m.rejected_by_ransac,
        m.rejected - m.rejected_by_gate - m.rejected_by_ransac
    );
    outln!(
        "  reprojection RMS    {} (from frame {}: {})",
        opt(m.reprojection_rms, " px", 3),
        first + m.settle_frames,
        opt(m.reprojection_rms_settled, " px", 3)
    );
    outln!("  mean NIS / dof      {} (1 if consistent)", opt(m.mean_nis, "", 3));
    if let Some(len) = m.trajectory_length {
        outln!("  trajectory length   {len:.3} m (truth)");
        outln!("  ATE RMSE            {} raw", opt_truth(m.ate_rmse, " m", 4));
        let pct = m.ate_rmse_sim3.map(|a| 100.0 * a / len);
        outln!(
            "  ATE RMSE Sim(3)     {} ({} of the length), scale {}",
            opt_truth(m.ate_rmse_sim3, " m", 4),
            opt_truth(pct, " %", 2),
            opt_truth(m.sim3_scale, "", 4)
        );
        match m.map_rmse_sim3 {
            Some(e) => outln!("  map RMSE Sim(3)     {e:.4} m over {} converged (XYZ) points", m.map_points),
            None => outln!("  map RMSE Sim(3)     n/a (no converged XYZ points with true positions)"),
        }
        outln!(
            "  mean NEES (pos.)    {} (3 if consistent; from frame {}: {})",
            opt_why(m.mean_nees, "", 2, "no frame with truth"),
            first + m.settle_frames,
            opt_why(m.mean_nees_settled, "", 2, "no frame with truth")
        );
        outln!(
            "  mean NEES (orient.) {}, pose {} (3 and 6 if consistent)",
            opt_why(m.mean_nees_orientation, "", 2, "no frame with truth"),
            opt_why(m.mean_nees_pose, "", 2, "no frame with truth")
        );
        let inside = m.scale.zip(m.scale_std).map(|(s, sd)| {
            let (low, high) = monoslam::run::scale_band(s, sd, 2.0);
            low <= 1.0 && 1.0 <= high
        });
        outln!(
            "  scale               {} of the truth's at the end; the filter's own σ {} ({}); truth within 2σ on {} of the frames",
            opt_why(m.scale, "", 4, "no truth at the first frame"),
            opt_why(m.scale_std.map(|s| 100.0 * s), " %", 2, "at the start"),
            match inside {
                Some(true) => "the truth within its 2σ",
                Some(false) => "the truth OUTSIDE its 2σ",
                None => "n/a",
            },
            opt_why(m.scale_in_2sigma.map(|s| 100.0 * s), " %", 1, "none")
        );
    } else {
        outln!("  (no truth given: no trajectory or map errors)");
    }
    let path: Vec<nalgebra::Vector3<f64>> = out.trajectory.iter().map(|p| p.pose.position).collect();
    if let (Some((rms, max)), Some(a), Some(b)) = (monoslam::metrics::straightness(&path), path.first(), path.last()) {
        outln!(
            "  estimated path      {:.3} long, {:.3} from start to end, {rms:.3} RMS ({max:.3} max) off its best straight line (filter units)",
            monoslam::metrics::path_length(&path),
            (b - a).norm()
        );
    }
    if let Some(e) = &out.report.error {
        outln!("  STOPPED EARLY       {e}");
    }
    let h = &out.report.health;
    let share = h.rejected_share.map_or("—".to_string(), |s| format!("{:.1} %", 100.0 * s));
    outln!(
        "  health              {}: {} frames with no accepted measurement, {share} of the observations rejected, recovery in {} frames",
        if h.trusted { "trusted" } else { "NOT TRUSTED" },
        h.blind_frames,
        h.recovery_frames
    );
    for w in &h.warnings {
        outln!("  warning             {}", w.message);
    }
}
