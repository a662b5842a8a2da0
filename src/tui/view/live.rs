//! Live joints and TCP, as the feed delivers them.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::Paragraph;

use super::{panel, xyz};
use crate::pose::to_fanuc;
use crate::tui::model::Model;

/// Draws the live panel.
pub fn render(model: &Model, frame: &mut Frame, area: Rect) {
    let Some(sample) = &model.live else {
        frame.render_widget(
            Paragraph::new("waiting for the controller...").block(panel("Live")),
            area,
        );
        return;
    };
    let tcp = to_fanuc(&sample.base_T_tcp);
    let mut lines: Vec<Line> = model
        .cell
        .joint_names
        .iter()
        .zip(&sample.joints)
        .map(|(name, q)| Line::from(format!("{name:<12} {q:10.4}")))
        .collect();
    lines.push(Line::from(format!(
        "TCP {}",
        xyz(&[tcp[0], tcp[1], tcp[2]])
    )));
    lines.push(Line::from(format!(
        "    W {:9.3}  P {:9.3}  R {:9.3}",
        tcp[3], tcp[4], tcp[5]
    )));
    frame.render_widget(
        Paragraph::new(lines).block(panel(format!(
            "Live (deg, mm) seq {} jog step {} mm",
            sample.seq, model.jog_step_mm
        ))),
        area,
    );
}
