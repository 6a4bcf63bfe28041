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

#[test]
fn vehicle_data_files_round_trip_and_bad_ones_are_named() {
    use vbi_core::vehicle::Suspensions;
    let shipped = Suspensions::parse(include_str!("../data/vehicles.toml"), "vehicles.toml").unwrap();
    assert_eq!(shipped, Suspensions::default(), "the shipped file is the built-in default");
    assert_eq!(Suspensions::parse(&shipped.to_text(), "again").unwrap(), shipped);
    // a negative mass: named by table.field and line
    let bad = include_str!("../data/vehicles.toml").replace("bogie_mass = 2000.0", "bogie_mass = -2000.0");
    let e = Suspensions::parse(&bad, "v.toml").unwrap_err().to_string();
    let line = bad.lines().position(|l| l.contains("-2000.0")).unwrap() + 1;
    assert!(e.contains(&format!("v.toml:{line}")) && e.contains("wagon.bogie_mass"), "{e}");
    // a missing field
    let bad = include_str!("../data/vehicles.toml").replace("cs = 16250.0\n", "");
    let e = Suspensions::parse(&bad, "v.toml").unwrap_err().to_string();
    assert!(e.contains("v.toml") && e.contains("missing field `cs`"), "{e}");
    // an unknown field
    let bad = include_str!("../data/vehicles.toml").replace("kp = 808740.0", "kp = 808740.0\nkq = 1.0");
    let e = Suspensions::parse(&bad, "v.toml").unwrap_err().to_string();
    assert!(e.contains("unknown field `kq`"), "{e}");
    // freight wagons take the wagon set, the seed's rule the locomotive's
    use vbi_core::train::VehicleRole;
    assert_eq!(Suspensions::default().for_role(VehicleRole::FreightWagon), &Suspensions::default().wagon);
    assert_eq!(Suspensions::seed().for_role(VehicleRole::FreightWagon), &Suspensions::seed().locomotive);
}
