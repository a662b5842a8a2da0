//! The help overlay (`?`): every key of the screen, and how the session keeps its touches.

use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Wrap};

use super::panel;
use crate::tui::keys::{CONFIRM_KEYS, METHOD_KEYS, TEACH_KEYS};
use crate::tui::model::{Model, Screen};

/// Draws the help overlay.
pub fn render(model: &Model, frame: &mut Frame, area: Rect) {
    let keys = match model.screen {
        Screen::Method { .. } => METHOD_KEYS,
        Screen::Teach => TEACH_KEYS,
    };
    let bold = Style::new().add_modifier(Modifier::BOLD);
    let mut lines: Vec<Line> = keys
        .iter()
        .chain(CONFIRM_KEYS)
        .map(|k| {
            Line::from(vec![
                Span::styled(format!("{:>16}  ", k.keys), bold),
                Span::raw(k.detail),
            ])
        })
        .collect();
    lines.push(Line::from(""));
    lines.push(Line::from(
        "Every touch is written to the journal and synced to disk before it shows as captured.",
    ));
    lines.push(Line::from(
        "A session ended any way at all continues with `teach-station tui --resume JOURNAL`.",
    ));
    let height = (lines.len() as u16 + 2).min(area.height);
    let popup = area.centered(Constraint::Percentage(90), Constraint::Length(height));
    frame.render_widget(Clear, popup);
    frame.render_widget(
        Paragraph::new(lines)
            .block(panel("Help (any key closes)"))
            .wrap(Wrap { trim: false }),
        popup,
    );
}
