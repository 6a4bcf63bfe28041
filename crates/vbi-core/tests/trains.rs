#[test]
fn the_seed_trains_a_to_d_are_their_ec1_types_at_the_seed_speeds() {
    use vbi_core::train::Train;
    for (name, base, kmh) in
        [("train-a", "ec1-2", 160.0), ("train-b", "etr500y", 250.0), ("train-c", "ec1-5", 80.0), ("train-d", "ec1-7", 120.0)]
    {
        let t = Train::catalogue(name).unwrap();
        let b = Train::catalogue(base).unwrap();
        assert_eq!(t.axles, b.axles, "{name}");
        assert!((t.speed * 3.6 - kmh).abs() < 1e-9, "{name}: {} km/h", t.speed * 3.6);
        assert_eq!(t.name, name);
    }
    assert!(Train::catalogue_names().contains(&"train-d".to_string()));
}
