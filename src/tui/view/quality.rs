//! The result's trust figures: the 95% half-widths of the frame, the check points, the
//! touch test (the touch that does not fit the others) and the best guidance.

use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};

use crate::calib::outliers::TouchTest;
use crate::session::ResultView;

/// `±a ±b ±c` with `decimals` digits.
fn plus_minus(values: &[f64; 3], decimals: usize) -> String {
    values
        .iter()
        .map(|v| format!("±{v:.decimals$}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A touch as the screen names it: `role #n`, counted from 1.
fn touch(t: &TouchTest) -> String {
    format!("{} #{}", t.role, t.index + 1)
}

/// The lines of the trust figures (none for a result without them).
pub fn lines(view: &ResultView) -> Vec<Line<'static>> {
    let mut lines = Vec::new();
    if let Some(u) = &view.uncertainty {
        let what = match (&u.rotation_95, &u.fixed_point_95) {
            (Some(r), _) => format!(
                "origin {} mm   rotation {}°",
                plus_minus(&u.origin_95, 3),
                plus_minus(r, 3)
            ),
            (None, Some(f)) => format!(
                "tool {} mm   fixed point {} mm",
                plus_minus(&u.origin_95, 3),
                plus_minus(f, 3)
            ),
            (None, None) => format!("origin {} mm", plus_minus(&u.origin_95, 3)),
        };
        lines.push(Line::from(format!(
            "95%  {what}   (noise {:.3} mm)",
            u.touch_noise
        )));
        for c in &u.check_points {
            lines.push(Line::from(format!(
                "check point {}: within {:.3} mm (95%)",
                c.name, c.bound_95
            )));
        }
    }
    if let Some(o) = &view.outliers {
        let red = Style::new().fg(Color::Red);
        match (o.suspects.first(), &o.worst) {
            (Some(s), _) if !s.alike.is_empty() => {
                let names: Vec<String> = std::iter::once(&s.test)
                    .chain(&s.alike)
                    .map(touch)
                    .collect();
                lines.push(Line::from(Span::styled(
                    format!(
                        "touch check: {} disagree by {:.3} mm; redo them",
                        names.join(" and "),
                        s.test.deviation
                    ),
                    red,
                )));
            }
            (Some(_), _) => {
                for s in &o.suspects {
                    lines.push(Line::from(Span::styled(
                        format!(
                            "touch check: {} is {:.3} mm off the others; without it the frame \
                             moves {:.3} mm, turns {:.4}°",
                            touch(&s.test),
                            s.test.deviation,
                            s.without.moved,
                            s.without.turned_deg
                        ),
                        red,
                    )));
                }
            }
            (None, Some(w)) => lines.push(Line::from(format!(
                "touch check: all {} touches fit the others (worst {}, {:.3} mm)",
                o.tested,
                touch(w),
                w.deviation
            ))),
            (None, None) => {}
        }
    }
    if let Some(g) = view.guidance.first() {
        let at = match g.index {
            Some(i) => format!("{} #{}: ", g.role, i + 1),
            None => format!("{}: ", g.role),
        };
        lines.push(Line::from(Span::styled(
            format!("to gain most: {at}{}", g.message),
            Style::new().fg(Color::Cyan),
        )));
    }
    lines
}
