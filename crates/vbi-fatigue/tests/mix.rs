//! Traffic mixes: the seed's A–D grouping is the standard mix regrouped; mix files read back and
//! bad ones are refused naming file, line and field.
use vbi_fatigue::damage::TrafficMix;
use vbi_fatigue::FatigueError;

#[test]
fn the_seed_grouping_carries_the_standard_mix_trains_per_day() {
    let (std, abcd) = (TrafficMix::standard(), TrafficMix::seed_abcd());
    assert_eq!(abcd.per_day(), std.per_day());
    let n = |m: &TrafficMix, t: &str| m.trains.iter().find(|x| x.0 == t).unwrap().1;
    // A ← 1, 2; B ← 3, 4; C ← 5, 6; D ← 7, 8
    for (g, types) in [("train-a", [1, 2]), ("train-b", [3, 4]), ("train-c", [5, 6]), ("train-d", [7, 8])] {
        assert_eq!(n(&abcd, g), types.iter().map(|k| n(&std, &format!("ec1-{k}"))).sum::<f64>(), "{g}");
    }
}

#[test]
fn mix_files_read_back_and_bad_ones_are_named() {
    let m = TrafficMix::parse("vbi-mix,1\n# a line\nname,my line\ntrain,ec1-5,7\ntrain,etr500y,3.5\n", "m.mix").unwrap();
    assert_eq!(m.name, "my line");
    assert_eq!(m.trains, vec![("ec1-5".to_string(), 7.0), ("etr500y".to_string(), 3.5)]);
    for (text, line, field) in [
        ("vbi-mix,2\n", 1, "header"),
        ("vbi-mix,1\ntrain,ec1-5,-1\n", 2, "per_day"),
        ("vbi-mix,1\ntrain,ec1-5,lots\n", 2, "per_day"),
        ("vbi-mix,1\ntrain,ec1-5,1\ntrain,ec1-5,2\n", 3, "name"),
        ("vbi-mix,1\ntrain,ec1-5\n", 2, "train"),
        ("vbi-mix,1\ntrains,ec1-5,1\n", 2, "keyword"),
        ("vbi-mix,1\nname,empty\n", 0, "train"),
    ] {
        match TrafficMix::parse(text, "m.mix") {
            Err(FatigueError::File { file, line: l, field: f, .. }) => {
                assert_eq!((file.as_str(), l, f.as_str()), ("m.mix", line, field), "{text:?}");
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
}
