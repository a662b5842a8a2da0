//! The bottom lines: the last message, and the keys that work now (always on screen).

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

use crate::tui::keys::legend;
use crate::tui::model::{Level, Model};

fn key_spans(model: &Model) -> Vec<Span<'static>> {
    let mut spans = Vec::new();
    for k in legend(model) {
        spans.push(Span::styled(
            format!(" {} ", k.keys),
            Style::new().fg(Color::Black).bg(Color::Cyan),
        ));
        spans.push(Span::raw(format!(" {}  ", k.what)));
    }
    spans
}

/// How many lines the footer takes at this width: the message and the wrapped key line.
pub fn height(model: &Model, width: u16) -> u16 {
    let len: usize = key_spans(model).iter().map(|s| s.width()).sum();
    let width = usize::from(width.max(1));
    1 + len.div_ceil(width).max(1) as u16
}

/// Draws the footer.
pub fn render(model: &Model, frame: &mut Frame, area: Rect) {
    let [message_area, keys_area] =
        Layout::vertical([Constraint::Length(1), Constraint::Min(1)]).areas(area);
    if let Some((level, text)) = &model.message {
        let style = match level {
            Level::Done => Style::new().fg(Color::Green),
            Level::Info => Style::new(),
            Level::Error => Style::new().fg(Color::Red).add_modifier(Modifier::BOLD),
        };
        frame.render_widget(Paragraph::new(text.as_str()).style(style), message_area);
    }
    frame.render_widget(
        Paragraph::new(Line::from(key_spans(model))).wrap(Wrap { trim: false }),
        keys_area,
    );
}
