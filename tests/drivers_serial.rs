//! The ASCII serial link against a controller peer on a real pseudo-terminal, with faults.

use std::time::Duration;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use teach_station::drivers::line_settings::Framing;
use teach_station::drivers::peer::serial_ascii::{SerialFault, SerialPeer};
use teach_station::drivers::serial::{SerialLink, SerialProtocol, SerialUpload};
use teach_station::drivers::{
    ControllerLink, DriverError, FrameFormat, JointUnit, UserFrame, upload_and_verify,
};

const TIMEOUT: Duration = Duration::from_millis(150);
const Q: [f64; 6] = [0.1, -0.7, 1.2, 0.0, -1.5, 3.0];

fn fanuc() -> SerialProtocol {
    SerialProtocol {
        request: "GETJ\r".into(),
        reply_prefix: "J ".into(),
        separator: " ".into(),
        terminator: "\r".into(),
        unit: JointUnit::Deg,
        joints: 6,
        joint_decimals: 4,
        upload: Some(SerialUpload {
            format: FrameFormat::Fanuc,
            command: "SETUF {n} {values}\r".into(),
            ok: "OK".into(),
            error_prefix: "ERR ".into(),
            read_back: "GETUF {n}\r".into(),
            read_back_prefix: "UF {n} ".into(),
            decimals: 3,
        }),
    }
}

fn setup() -> (SerialPeer, SerialLink) {
    let peer = SerialPeer::start(fanuc(), Q.to_vec(), 4).unwrap();
    let link = SerialLink::new(
        peer.port().to_string(),
        115_200,
        Framing::EIGHT_N_ONE,
        TIMEOUT,
        fanuc(),
    )
    .unwrap();
    (peer, link)
}

fn assert_joints(got: &[f64]) {
    for (a, b) in got.iter().zip(Q) {
        assert!((a - b).abs() <= 0.00005f64.to_radians() + 1e-12, "{got:?}");
    }
}

#[test]
fn reads_snapshots_and_uploads_with_read_back() {
    let (peer, mut link) = setup();
    let s = link.read_snapshot().unwrap();
    assert_eq!(s.seq, 1);
    assert_joints(&s.joints);
    let frame = UserFrame::new(Isometry3::from_parts(
        Translation3::new(1200.125, -33.5, 410.0),
        UnitQuaternion::from_euler_angles(0.01, 0.02, -0.6),
    ));
    let (report, _) = upload_and_verify(&mut link, 3, &frame).unwrap();
    assert!(report.difference.position_mm <= 0.001);
    assert!(peer.state().frames.contains_key(&3));
    assert!(link.describe().contains("115200 8N1"));
}

#[test]
fn faults_are_reported_and_recovered() {
    let (peer, mut link) = setup();
    link.read_snapshot().unwrap();

    peer.inject(SerialFault::NoReply);
    assert!(matches!(
        link.read_snapshot(),
        Err(DriverError::Timeout { .. })
    ));
    assert_joints(&link.read_snapshot().unwrap().joints);

    peer.inject(SerialFault::Late(TIMEOUT + TIMEOUT / 2));
    assert!(matches!(
        link.read_snapshot(),
        Err(DriverError::Timeout { .. })
    ));
    // The late reply is drained, not taken for the next one.
    assert_eq!(link.read_snapshot().unwrap().seq, 3);
    assert!(link.read_snapshot().is_ok());

    peer.inject(SerialFault::Garble);
    let err = link.read_snapshot().unwrap_err();
    assert!(matches!(err, DriverError::Protocol { .. }), "{err}");
    assert_joints(&link.read_snapshot().unwrap().joints);

    peer.inject(SerialFault::Nan);
    let err = link.read_snapshot().unwrap_err();
    assert!(err.to_string().contains("joint 2"), "{err}");
    assert_joints(&link.read_snapshot().unwrap().joints);

    peer.inject(SerialFault::Refuse("frame locked".into()));
    let err = link
        .write_user_frame(1, &UserFrame::new(Isometry3::identity()))
        .unwrap_err();
    assert!(err.to_string().contains("frame locked"), "{err}");

    peer.inject(SerialFault::Hangup);
    let err = link.read_snapshot().unwrap_err();
    assert!(matches!(err, DriverError::Disconnected { .. }), "{err}");
    let err = link.read_snapshot().unwrap_err();
    assert!(matches!(err, DriverError::Disconnected { .. }), "{err}");
}

#[test]
fn a_missing_device_is_a_clear_error() {
    let mut link = SerialLink::new(
        "/dev/does-not-exist".into(),
        115_200,
        Framing::EIGHT_N_ONE,
        TIMEOUT,
        fanuc(),
    )
    .unwrap();
    let err = link.read_snapshot().unwrap_err().to_string();
    assert!(err.contains("/dev/does-not-exist"), "{err}");
}
