//! Security: the station listens on nothing but 127.0.0.1 unless told; an upload writes only
//! the registers its cell names, and only after the operator confirmed it; nothing else
//! writes at all.

mod hardening_support;

use hardening_support::{cell, cell_path, listening, modbus_peer, run, text};
use nalgebra::{Isometry3, Vector3};
use teach_station::drivers::UserFrame;
use teach_station::drivers::simulated::SimulatedController;
use teach_station::pose::matrix_rows;

const Q: [f64; 6] = [0.2, -0.3, 0.4, 0.1, 0.6, -0.5];

#[test]
fn the_simulated_controller_listens_on_loopback_only() {
    let pid = std::process::id();
    let sim = SimulatedController::start(&cell("plc-modbus-f32")).unwrap();
    assert!(sim.address().ip().is_loopback(), "{}", sim.address());
    let now = listening(pid);
    assert!(now.contains(&sim.address()), "{now:?}");
    for address in &now {
        assert!(
            address.ip().is_loopback(),
            "listening on {address}: {now:?}"
        );
    }
}

/// A frame far from zero in every number, written to a result file as `solve --json` does.
fn result_file(dir: &std::path::Path) -> (std::path::PathBuf, Isometry3<f64>) {
    let frame = Isometry3::new(
        Vector3::new(812.5, -243.25, 157.0),
        Vector3::new(0.01, -0.02, 0.5),
    );
    let json = serde_json::json!({ "measured_frame": { "matrix": matrix_rows(&frame) } });
    let path = dir.join("result.json");
    std::fs::write(&path, json.to_string()).unwrap();
    (path, frame)
}

#[test]
fn upload_writes_only_the_cells_frame_registers_and_only_when_confirmed() {
    let dir = tempfile::tempdir().unwrap();
    let (result, frame) = result_file(dir.path());
    let result = result.display().to_string();
    for name in ["ur-modbus", "plc-modbus-f32", "plc-modbus-rtu"] {
        let cell = cell(name);
        let map = cell.file.driver.register_map().unwrap().frame.unwrap();
        let (bank, _peer, over) = modbus_peer(&cell, &Q);
        let config = cell_path(name).display().to_string();
        let link = ["--config", &config, &over[0], &over[1]];
        let upload = [&["upload"][..], &link, &["--frame", &result]].concat();
        let (input_before, holding_before) = {
            let state = bank.lock();
            (state.input.clone(), state.holding.clone())
        };

        // Reading, a dry run and every answer but yes write nothing.
        let read = run(&[&["read"][..], &link].concat(), "");
        assert!(read.status.success(), "{name}: {}", text(&read));
        let dry = run(&[&upload[..], &["--dry-run"]].concat(), "");
        assert!(dry.status.success(), "{name}: {}", text(&dry));
        for answer in ["n\n", "", "\n", "yes please\n", "Y E S\n"] {
            let out = run(&upload, answer);
            assert_eq!(
                out.status.code(),
                Some(1),
                "{name} {answer:?}: {}",
                text(&out)
            );
        }
        assert!(
            bank.lock().writes.is_empty(),
            "{name}: {:?}",
            bank.lock().writes
        );

        // Confirmed: the frame's registers in one request, then the commit register.
        let out = run(&upload, "y\n");
        assert!(out.status.success(), "{name}: {}", text(&out));
        let words = map
            .encode(&map.format.to_wire(&UserFrame::new(frame)))
            .unwrap();
        let mut expected = vec![(map.start, words)];
        if let Some(commit) = map.commit {
            expected.push((commit.register, vec![commit.value]));
        }
        let state = bank.lock();
        assert_eq!(state.writes, expected, "{name}");
        assert_eq!(state.input, input_before, "{name}: input registers written");
        let named = |r: usize| {
            let frame = usize::from(map.start)..usize::from(map.start) + map.registers();
            frame.contains(&r) || map.commit.is_some_and(|c| usize::from(c.register) == r)
        };
        let changed: Vec<usize> = (0..state.holding.len())
            .filter(|&r| state.holding[r] != holding_before[r])
            .collect();
        assert!(changed.iter().all(|&r| named(r)), "{name}: {changed:?}");
    }
}
