//! The committed C header is what cbindgen makes of the current source. Run with
//! `RC_UPDATE_HEADER=1` to rewrite it after changing the ABI.

use std::path::Path;

#[test]
fn committed_header_matches_the_source() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let generated = String::from_utf8(generated).expect("UTF-8 header");
    let path = dir.join("include/rollcage.h");
    if std::env::var_os("RC_UPDATE_HEADER").is_some() {
        std::fs::write(&path, &generated).expect("write include/rollcage.h");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/rollcage.h is stale: run `RC_UPDATE_HEADER=1 cargo test -p rollcage-ffi --test header`"
    );
}
