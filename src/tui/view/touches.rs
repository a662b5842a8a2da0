//! The touch list: every touch taken or asked for, its residual, the one to do now.

use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::widgets::{Cell, Row, Table, TableState};

use super::panel;
use crate::session::Target;
use crate::tui::model::Model;

/// Draws the touch list.
pub fn render(model: &Model, frame: &mut Frame, area: Rect) {
    let Some(session) = &model.session else {
        return;
    };
    let state = session.state();
    let now = session.target();
    let rows: Vec<Row> = model
        .rows()
        .into_iter()
        .map(|(r, slot)| {
            let role = &state.plan().roles[r];
            let touch = state.touches()[r].get(slot).and_then(Option::as_ref);
            let is_now = now
                == Target::Touch {
                    role: r,
                    index: slot,
                };
            let (mark, style) = match (touch, is_now) {
                (_, true) => (
                    "▶",
                    Style::new().fg(Color::Cyan).add_modifier(Modifier::BOLD),
                ),
                (Some(_), false) => ("✓", Style::new().fg(Color::Green)),
                (None, false) => ("·", Style::new().fg(Color::DarkGray)),
            };
            let residual = state
                .residual(r, slot)
                .map_or(String::new(), |e| format!("{e:.3}"));
            let status = match touch {
                Some(t) => format!("seq {}", t.seq),
                None if is_now => "now".to_string(),
                None => "to do".to_string(),
            };
            Row::new(vec![
                Cell::from(mark),
                Cell::from(format!("{} #{}", role.name, slot + 1)),
                Cell::from(status),
                Cell::from(residual),
            ])
            .style(style)
        })
        .collect();
    let table = Table::new(
        rows,
        [
            Constraint::Length(1),
            Constraint::Min(16),
            Constraint::Length(10),
            Constraint::Length(9),
        ],
    )
    .header(
        Row::new(vec!["", "touch", "status", "resid mm"])
            .style(Style::new().add_modifier(Modifier::UNDERLINED)),
    )
    .block(panel(format!(
        "Touches {} taken, {} needed (Tab selects)",
        state.total_touches(),
        state.plan().roles.iter().map(|r| r.min).sum::<usize>()
    )))
    .row_highlight_style(Style::new().bg(Color::DarkGray));
    let mut table_state = TableState::default().with_selected(
        model
            .selected_row()
            .map(|_| model.selected.min(model.rows().len().saturating_sub(1))),
    );
    frame.render_stateful_widget(table, area, &mut table_state);
}
