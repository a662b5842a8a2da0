//! The TUI's screens drawn into ratatui's `TestBackend`: what the operator sees at each step.

use std::collections::BTreeMap;
use std::path::Path;

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use teach_station::session::event::{CellRef, Stillness};
use teach_station::session::{MethodSetup, Sample, Setup};
use teach_station::tui::model::{CellInfo, Model, Screen};
use teach_station::tui::{Msg, update, view};

fn setup() -> Setup {
    let mut methods = BTreeMap::new();
    for m in ["three-point", "circle-datum", "tcp"] {
        methods.insert(m.to_string(), MethodSetup::default());
    }
    Setup {
        cell: CellRef {
            name: "test cell".into(),
            path: "cells/test.toml".into(),
            hash: "0123456789abcdef0123".into(),
        },
        stillness: Stillness {
            tolerance_deg: 0.01,
            hold_s: 0.2,
        },
        frame_number: 3,
        methods,
    }
}

fn model(journal: &Path) -> Model {
    let cell = CellInfo {
        name: "test cell".into(),
        link: "modbus-tcp 127.0.0.1:1502 unit 1".into(),
        joint_names: (1..=6).map(|i| format!("joint_{i}")).collect(),
        simulated: true,
        hidden: None,
    };
    Model::new(cell, setup(), Some(journal.to_path_buf()), 1_700_000_000)
}

fn sample(seq: u64, at: f64) -> Sample {
    let pose = Isometry3::from_parts(
        Translation3::new(812.5, -120.25, 433.0),
        UnitQuaternion::from_euler_angles(3.1, 0.0, 0.5),
    );
    Sample {
        seq,
        at,
        joints: vec![10.0, -20.0, 30.0, 0.0, 45.0, 90.0],
        base_T_flange: pose,
        base_T_tcp: pose,
    }
}

fn key(model: &mut Model, code: KeyCode) {
    update(model, Msg::Key(KeyEvent::new(code, KeyModifiers::NONE)));
}

fn screen(model: &Model, width: u16, height: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
    terminal.draw(|f| view(model, f)).unwrap();
    let buffer = terminal.backend().buffer();
    (0..height)
        .map(|y| {
            (0..width)
                .map(|x| buffer[(x, y)].symbol().to_string())
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn method_screen_lists_methods_cell_and_keys() {
    let dir = tempfile::tempdir().unwrap();
    let model = model(&dir.path().join("j.jsonl"));
    let text = screen(&model, 160, 50);
    for needle in [
        "Choose the method",
        "three-point",
        "circle-datum",
        "tcp",
        "test cell",
        "modbus-tcp 127.0.0.1:1502",
        "joint_1",
        "user frame 3",
        "Enter",
        "quit",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    assert!(text.contains("▶ three-point"), "{text}");
}

#[test]
fn choosing_a_method_opens_the_teach_screen() {
    let dir = tempfile::tempdir().unwrap();
    let journal = dir.path().join("j.jsonl");
    let mut model = model(&journal);
    key(&mut model, KeyCode::Down);
    assert_eq!(model.screen, Screen::Method { choice: 1 });
    key(&mut model, KeyCode::Enter);
    assert_eq!(model.screen, Screen::Teach);
    assert!(journal.exists());
    update(&mut model, Msg::Sample(sample(1, 0.0)));
    let text = screen(&model, 160, 50);
    for needle in [
        "method circle-datum",
        "Touch circle #1 (of 3+)",
        "around the circle's edge",
        "circle #3",
        "feature #1",
        "arm: moving",
        "joint_6",
        "TCP X   812.500",
        "no result yet",
        "capture",
        "redo",
        "upload",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    update(&mut model, Msg::Sample(sample(2, 0.3)));
    let text = screen(&model, 160, 50);
    assert!(text.contains("arm: STILL"), "{text}");
}

#[test]
fn help_overlay_and_any_key_closes_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut model = model(&dir.path().join("j.jsonl"));
    key(&mut model, KeyCode::Enter);
    key(&mut model, KeyCode::Char('?'));
    let text = screen(&model, 160, 50);
    assert!(text.contains("Help (any key closes)"), "{text}");
    assert!(text.contains("--resume JOURNAL"), "{text}");
    assert!(text.contains("close help"), "{text}");
    key(&mut model, KeyCode::Char('x'));
    assert!(!screen(&model, 160, 50).contains("Help (any key closes)"));
}

#[test]
fn every_size_draws_and_small_ones_say_so() {
    let dir = tempfile::tempdir().unwrap();
    let mut model = model(&dir.path().join("j.jsonl"));
    key(&mut model, KeyCode::Enter);
    update(&mut model, Msg::Sample(sample(1, 0.0)));
    for (w, h) in [
        (1, 1),
        (20, 5),
        (79, 23),
        (80, 24),
        (100, 30),
        (160, 50),
        (300, 90),
    ] {
        let text = screen(&model, w, h);
        if w < 80 || h < 24 {
            assert!(text.contains("teach") || w < 30, "{w}x{h}:\n{text}");
        } else {
            assert!(
                text.contains("Touch three-point") || text.contains("Touch origin"),
                "{w}x{h}:\n{text}"
            );
        }
    }
    let text = screen(&model, 60, 20);
    assert!(text.contains("needs 80x24"), "{text}");
    assert!(text.contains("quit"), "keys always on screen:\n{text}");
}

#[test]
#[ignore = "prints the screen for a look"]
fn print_teach_screen() {
    let dir = tempfile::tempdir().unwrap();
    let mut model = model(&dir.path().join("j.jsonl"));
    key(&mut model, KeyCode::Down);
    key(&mut model, KeyCode::Enter);
    update(&mut model, Msg::Sample(sample(1, 0.0)));
    update(&mut model, Msg::Sample(sample(2, 1.0)));
    println!("{}", screen(&model, 160, 50));
    println!("{}", screen(&model, 80, 24));
}
