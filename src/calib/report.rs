//! The text report of a result, for the technician: the frame in every vendor format, the
//! corrections, the residual table, the quality figures and the warnings.

use nalgebra::Isometry3;

use super::solution::{FrameSolution, Quality, Residuals, Solution, ToolSolution, Warning};
use crate::pose::{self, VendorPoses};

/// Decimals for lengths (mm) and angles (deg) in the report.
const DECIMALS: usize = 3;

/// Up to this many touches the residual table lists them all; above, only the worst.
const FULL_TABLE: usize = 25;

/// Touches listed when the table is cut.
const WORST_LISTED: usize = 10;

/// The report of a result as text lines (ending in a newline); `source` names where the
/// touches came from (a points file, a session).
pub fn text(solution: &Solution, source: &str) -> String {
    let mut out = String::new();
    line(
        &mut out,
        &format!("{} calibration of {source}", solution.method()),
    );
    line(&mut out, "");
    match solution {
        Solution::Frame(s) => frame_report(&mut out, s),
        Solution::Tool(s) => tool_report(&mut out, s),
    }
    out
}

fn frame_report(out: &mut String, s: &FrameSolution) {
    line(
        out,
        "Measured frame  base_T_measured: the user frame to upload (mm, deg)",
    );
    vendor_lines(out, &VendorPoses::of(&iso(&s.measured_frame.matrix)));
    matrix_lines(out, &s.measured_frame.matrix);
    line(out, "");
    pose_section(
        out,
        "Nominal frame   base_T_nominal",
        &s.nominal_frame.matrix,
    );
    pose_section(
        out,
        "Part correction nominal_T_measured = inv(base_T_nominal) * base_T_measured",
        &s.correction.matrix,
    );
    pose_section(
        out,
        "Base correction delta = base_T_measured * inv(base_T_nominal)",
        &s.base_correction.matrix,
    );
    residual_table(out, &s.residuals);
    quality_lines(out, &s.quality);
    warning_lines(out, &s.warnings);
}

fn tool_report(out: &mut String, s: &ToolSolution) {
    line(
        out,
        "Tool            flange_T_tcp: the tool offset (orientation not taught; mm, deg)",
    );
    vendor_lines(out, &VendorPoses::of(&iso(&s.tool.matrix)));
    line(out, "");
    line(
        out,
        &format!(
            "Fixed point     {}  (base coordinates, mm)",
            numbers(&s.fixed_point)
        ),
    );
    line(out, "");
    residual_table(out, &s.residuals);
    quality_lines(out, &s.quality);
    warning_lines(out, &s.warnings);
}

fn line(out: &mut String, text: &str) {
    out.push_str(text);
    out.push('\n');
}

/// The matrix as a pose; identity if it is not a rigid transform (a hand-edited result).
fn iso(matrix: &[[f64; 4]; 4]) -> Isometry3<f64> {
    pose::isometry_from_rows(matrix, "frame").unwrap_or_else(|_| Isometry3::identity())
}

/// Numbers with [`DECIMALS`] digits, comma-separated, never showing `-0.000`.
fn numbers(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| {
            let text = format!("{v:.DECIMALS$}");
            match text.strip_prefix('-') {
                Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
                _ => text,
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn vendor_lines(out: &mut String, poses: &VendorPoses) {
    for l in poses.lines(DECIMALS) {
        line(out, &format!("  {l}"));
    }
}

fn matrix_lines(out: &mut String, m: &[[f64; 4]; 4]) {
    for (r, row) in m.iter().take(3).enumerate() {
        let label = if r == 0 { "matrix " } else { "       " };
        line(
            out,
            &format!(
                "  {label}[{:>10.6} {:>10.6} {:>10.6} | {:>10.3} ]",
                row[0], row[1], row[2], row[3]
            ),
        );
    }
}

/// A heading with the pose's size (shift, turn) and its X,Y,Z,W,P,R.
fn pose_section(out: &mut String, title: &str, m: &[[f64; 4]; 4]) {
    let pose = iso(m);
    line(out, title);
    line(
        out,
        &format!(
            "  X,Y,Z,W,P,R    {}   (shift {:.3} mm, turn {:.3}°)",
            numbers(&pose::to_fanuc(&pose)),
            pose.translation.vector.norm(),
            pose.rotation.angle().to_degrees()
        ),
    );
    line(out, "");
}

fn residual_table(out: &mut String, residuals: &Residuals) {
    line(
        out,
        &format!(
            "Residuals (mm)  RMS {:.3}, max {:.3}, sigma_D {:.3}",
            residuals.rms, residuals.max, residuals.sigma_d
        ),
    );
    let mut rows: Vec<_> = residuals.per_point.iter().collect();
    let cut = rows.len() > FULL_TABLE;
    if cut {
        rows.sort_by(|a, b| b.error.total_cmp(&a.error));
        rows.truncate(WORST_LISTED);
        line(
            out,
            &format!(
                "  the {WORST_LISTED} worst of {} touches:",
                residuals.per_point.len()
            ),
        );
    }
    let names: Vec<String> = rows
        .iter()
        .map(|r| format!("{}[{}]", r.role, r.index))
        .collect();
    let width = names.iter().map(String::len).max().unwrap_or(5).max(5);
    line(out, &format!("  {:<width$}  error", "touch"));
    for (name, r) in names.iter().zip(&rows) {
        line(out, &format!("  {name:<width$}  {:.3}", r.error));
    }
    line(out, "");
}

fn quality_lines(out: &mut String, q: &Quality) {
    line(out, "Quality");
    let mut item = |label: &str, text: String| line(out, &format!("  {label:<12} {text}"));
    if let Some(gain) = q.angle_gain_deg_per_mm {
        item(
            "geometry",
            format!("1 mm of touch error turns the frame by up to {gain:.3}°"),
        );
    }
    if let Some(gain) = q.position_gain {
        item(
            "geometry",
            format!("1 mm of touch error moves the tool offset by up to {gain:.2} mm"),
        );
    }
    if let Some(spread) = q.orientation_spread_deg {
        item(
            "orientations",
            format!("{spread:.1}° between the two most different poses"),
        );
    }
    for l in &q.levers {
        item(
            "lever",
            format!("{:<10} {:>8.1} mm  sets {}", l.role, l.mm, l.sets),
        );
    }
    for p in q.planes.iter().filter(|p| p.points > 1) {
        item(
            "flatness",
            format!(
                "{:<10} {:>8.3} mm  over {} touches",
                p.role, p.flatness, p.points
            ),
        );
    }
    for a in &q.face_angles {
        item(
            "face angle",
            format!(
                "{} to {}: {:.3}° (90 is square)",
                a.faces[0], a.faces[1], a.degrees
            ),
        );
    }
    if let Some(c) = &q.circle {
        let nominal = c
            .nominal_radius
            .map(|r| format!(" (nominal {r:.3})"))
            .unwrap_or_default();
        item(
            "circle",
            format!(
                "radius {:.3} mm{nominal}, roundness {:.3} mm, touches cover {:.0}°",
                c.radius, c.roundness, c.arc_deg
            ),
        );
    }
    for o in &q.orientation {
        item("orientation", o.clone());
    }
    line(out, "");
}

fn warning_lines(out: &mut String, warnings: &[Warning]) {
    if warnings.is_empty() {
        line(out, "Warnings: none");
        return;
    }
    line(out, &format!("Warnings ({})", warnings.len()));
    for w in warnings {
        line(out, &format!("  ! {}", w.message));
    }
}
