include!("../../build/source_id.rs");

fn main() {
    // every crate a passage's result can depend on (the master, the FMUs, the packager, this one)
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    println!("cargo:rustc-env=VBI_ASSESS_SOURCE_ID={:016x}", workspace_source_id(&root, &["harness"]));
}
