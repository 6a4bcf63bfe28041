//! Measured data: the shipped Pontelagoscuro measurements read back exactly; bad input named by
//! file, line and field; data that do not fit the declared bridge refused.
use vbi_update::measured::{pontelagoscuro, Direction, ModalData};
use vbi_update::UpdateError;

#[test]
fn shipped_pontelagoscuro_modes_read_back_exactly() {
    let d = pontelagoscuro();
    assert_eq!(d.frequency_hz, vec![2.143, 3.857, 4.307, 4.700]);
    assert_eq!(d.damping_ratio, vec![0.0065, 0.0087, 0.0054, 0.0190]);
    assert_eq!(d.sensors.len(), 11);
    let b3a = d.sensors.iter().position(|s| s.name == "B3a_y").unwrap();
    assert_eq!(d.sensors[b3a].direction, Direction::Vertical);
    assert_eq!(d.shapes[b3a], vec![-6.32, 14.4, 8.14, 1.04], "seed Table 5.2, with the stray 'E' removed");
    // the values equal the project copy of the seed table (data/, from shared/data)
    let shared = include_str!("../../../data/pontelagoscuro_measured_modes.csv");
    for line in shared.lines().filter(|l| l.starts_with('B')) {
        let cols: Vec<&str> = line.split(',').collect();
        let name = cols[0].replace("(", "_").replace(")", "");
        let k = d.sensors.iter().position(|s| s.name == name).unwrap_or_else(|| panic!("no sensor {name}"));
        let v: Vec<f64> = cols[1..].iter().map(|c| c.parse().unwrap()).collect();
        assert_eq!(d.shapes[k], v, "{name}");
    }
    // text round trip
    assert_eq!(ModalData::parse(&d.to_text(), "again").unwrap(), d);
}

fn err(text: &str) -> (usize, String) {
    match ModalData::parse(text, "m.modes.csv").unwrap_err() {
        UpdateError::File(f) => {
            assert_eq!(f.file, "m.modes.csv");
            (f.line, f.field)
        }
        e => panic!("expected a file error, got {e}"),
    }
}

#[test]
fn bad_files_are_named_by_line_and_field() {
    let ok = "vbi-modes,1\nfrequency_hz,2.0,5.0\ndamping_ratio,0.01,0.01\npoint,A,10,0,vertical\nshape,A,1.0,0.5\n";
    assert!(ModalData::parse(ok, "m").is_ok());
    assert_eq!(err(&ok.replace("2.0,5.0", "2.0,NaN")), (2, "frequency_hz[2]".into()));
    assert_eq!(err(&ok.replace("2.0,5.0", "2.0,-5")), (2, "frequency_hz[2]".into()));
    assert_eq!(err(&ok.replace("vertical", "upward")), (4, "point.direction".into()));
    assert_eq!(err(&ok.replace("shape,A,1.0,0.5", "shape,B,1.0,0.5")), (5, "shape".into()));
    assert_eq!(err(&ok.replace("shape,A,1.0,0.5", "shape,A,1.0")), (5, "shape".into()));
    assert_eq!(err(&ok.replace("vbi-modes,1", "modes")), (1, "format".into()));
}

#[test]
fn sensors_off_the_bridge_and_modes_without_vertical_shape_are_refused() {
    use vbi_update::effects::library;
    use vbi_update::explain::{explain_modes, Options};
    let base = vbi_fe::reference::pontelagoscuro();
    let off = ModalData::parse("vbi-modes,1\nfrequency_hz,3.8\ndamping_ratio,0.01\npoint,A,80,0,vertical\nshape,A,1.0\n", "m").unwrap();
    assert!(
        matches!(explain_modes(&off, &base, &library(), &Options::default()), Err(UpdateError::SensorOutside { ref sensor, .. }) if sensor == "A")
    );
    let lateral = ModalData::parse("vbi-modes,1\nfrequency_hz,3.8\ndamping_ratio,0.01\npoint,A,20,0,lateral\nshape,A,1.0\n", "m").unwrap();
    assert!(matches!(explain_modes(&lateral, &base, &library(), &Options::default()), Err(UpdateError::Mode { mode: 1, .. })));
    assert!(matches!(vbi_update::effects::by_name("moon-phase"), Err(UpdateError::UnknownEffect { ref name, .. }) if name == "moon-phase"));
    assert!(matches!(pontelagoscuro().select_modes(&[5]), Err(UpdateError::Mode { mode: 5, .. })));
}
