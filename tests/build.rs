include!("../build/source_id.rs");

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let crates = all_crates(&root);
    let crates: Vec<&str> = crates.iter().map(String::as_str).collect();
    println!("cargo:rustc-env=VBI_SOURCE_ID={:016x}", source_id(&root, &crates));
}
