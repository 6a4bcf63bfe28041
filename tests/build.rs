include!("../build/source_id.rs");

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    println!("cargo:rustc-env=VBI_SOURCE_ID={:016x}", workspace_source_id(&root, &[]));
}
