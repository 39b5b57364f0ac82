//! Emits the link directive for the system OpenBLAS (Debian: `libopenblas-dev`).
//! `OPENBLAS_LIB_DIR` adds a search directory for a library outside the default paths.

fn main() {
    println!("cargo:rerun-if-env-changed=OPENBLAS_LIB_DIR");
    if let Ok(dir) = std::env::var("OPENBLAS_LIB_DIR") {
        println!("cargo:rustc-link-search=native={dir}");
    }
    println!("cargo:rustc-link-lib=dylib=openblas");
}
