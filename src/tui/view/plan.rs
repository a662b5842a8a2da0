//! What a method's plan promises on this cell, before the first touch: on the method screen,
//! and in the result panel until there is a result.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

use super::panel;
use crate::tui::model::Model;

/// What `method`'s plan promises, the changes that would help and why there is no promise.
pub fn lines(model: &Model, method: &str) -> Vec<Line<'static>> {
    let dim = Style::new().fg(Color::Gray);
    match model.previews.get(method) {
        Some(Ok(Some(p))) => {
            let mut lines = vec![
                Line::from(format!(
                    "{} touches on the cell's nominal features give",
                    p.touches
                )),
                Line::from(Span::styled(p.promise(), Style::new().fg(Color::Cyan))),
            ];
            for advice in &p.advice {
                lines.push(Line::from(Span::styled(format!("→ {advice}"), dim)));
            }
            lines
        }
        Some(Err(why)) => vec![Line::from(Span::styled(
            format!("the planned touches cannot fix a frame: {why}"),
            Style::new().fg(Color::Red),
        ))],
        _ => vec![Line::from(Span::styled(
            "no preview: the layout is chosen at the robot (tcp) or the cell has no nominal \
             features for it",
            dim,
        ))],
    }
}

/// Draws the plan panel of the method screen for `method`.
pub fn render(model: &Model, method: &str, frame: &mut Frame, area: Rect) {
    frame.render_widget(
        Paragraph::new(lines(model, method))
            .block(panel("What the plan promises"))
            .wrap(Wrap { trim: false }),
        area,
    );
}
