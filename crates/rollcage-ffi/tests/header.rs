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

/// The header compiles as C99 (warnings as errors) and defines the constants the ABI
/// documents, `RC_DEFAULT_MESH_THICKNESS` among them, with the library's values. Needs a
/// C compiler (`cc`, or `$CC`); without one the test says so and passes.
#[test]
fn the_header_compiles_as_c_and_defines_the_documented_constants() {
    use std::process::Command;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    if Command::new(&cc).arg("--version").output().is_err() {
        eprintln!("no C compiler `{cc}`: the header's C compile check is skipped");
        return;
    }
    let out = std::env::temp_dir().join(format!("rollcage-header-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let src = out.join("constants.c");
    let c = format!(
        "#include \"rollcage.h\"\n\
         _Static_assert(RC_DEFAULT_MESH_THICKNESS == {:?}, \"RC_DEFAULT_MESH_THICKNESS\");\n\
         _Static_assert(RC_POSE_DOUBLES == {}, \"RC_POSE_DOUBLES\");\n\
         _Static_assert(RC_ABI_VERSION == {}, \"RC_ABI_VERSION\");\n\
         _Static_assert(sizeof(RcControls) == {}, \"RcControls\");\n\
         _Static_assert(sizeof(RcParams) == {}, \"RcParams\");\n\
         _Static_assert(sizeof(RcRayHit) == {}, \"RcRayHit\");\n\
         double thickness(void) {{ return RC_DEFAULT_MESH_THICKNESS; }}\n",
        rollcage_ffi::RC_DEFAULT_MESH_THICKNESS,
        rollcage_ffi::RC_POSE_DOUBLES,
        rollcage_ffi::RC_ABI_VERSION,
        std::mem::size_of::<rollcage_ffi::RcControls>(),
        std::mem::size_of::<rollcage_ffi::RcParams>(),
        std::mem::size_of::<rollcage_ffi::RcRayHit>(),
    );
    std::fs::write(&src, c).unwrap();
    // C11 for _Static_assert; the example (make ffi-test) builds as C99 with the same
    // header.
    let result = Command::new(&cc)
        .args([
            "-std=c11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-fsyntax-only",
            "-I",
        ])
        .arg(dir.join("include"))
        .arg(&src)
        .output()
        .expect("the C compiler runs");
    assert!(
        result.status.success(),
        "the header does not compile with the documented constants:\n{}",
        String::from_utf8_lossy(&result.stderr)
    );
}

/// Every name the header defines is in the library's own namespace (`RC_` macros,
/// `Rc` types, `rc_` functions; the include guard `ROLLCAGE_H`), so including it never
/// clashes with a host's own macros: an unprefixed `MAX_STEPS_PER_FRAME` once leaked in
/// from the crate's internals and broke a host that defines its own under `-Werror`.
#[test]
fn every_name_the_header_defines_is_prefixed() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let header = std::fs::read_to_string(dir.join("include/rollcage.h")).unwrap();
    let mut bad = Vec::new();
    for line in header.lines().map(str::trim) {
        let name = if let Some(rest) = line.strip_prefix("#define ") {
            rest.split_whitespace().next()
        } else if let Some(rest) = line.strip_prefix("} ") {
            rest.strip_suffix(';')
        } else if line.starts_with("typedef ") && line.ends_with(';') {
            line.trim_end_matches(';').split_whitespace().last()
        } else {
            None
        };
        let Some(name) = name else { continue };
        let own = name == "ROLLCAGE_H"
            || name.starts_with("RC_")
            || name.starts_with("Rc")
            || name.starts_with("rc_");
        if !own {
            bad.push(name.to_string());
        }
    }
    // Function declarations: `type *?rc_name(`.
    for line in header.lines() {
        if let Some(open) = line.find('(') {
            let before = &line[..open];
            if !line.starts_with("//") && !line.starts_with(' ') && !before.contains('#') {
                let name = before.rsplit([' ', '*']).next().unwrap_or("");
                if !name.is_empty() && !name.starts_with("rc_") {
                    bad.push(name.to_string());
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "unprefixed names in include/rollcage.h: {bad:?}"
    );
}
