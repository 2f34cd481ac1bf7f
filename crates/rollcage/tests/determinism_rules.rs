//! The simulation keeps platform-dependent math out: no std transcendental functions and
//! no fused multiply-add in the core's code (tests excluded). They differ between
//! platforms' libm and between native and wasm; `rollcage::math` routes through the
//! pure-Rust `libm` crate instead.

use std::fs;
use std::path::Path;

// Every f64 method std forwards to the platform's libm (or to an fma instruction).
// sqrt, abs, floor and the like are exact (IEEE 754 correctly rounded) and allowed.
const FORBIDDEN: [&str; 29] = [
    ".sin(",
    ".cos(",
    ".tan(",
    ".asin(",
    ".acos(",
    ".atan(",
    ".atan2(",
    ".exp(",
    ".ln(",
    ".log(",
    ".log10(",
    ".powf(",
    ".powi(",
    ".mul_add(",
    ".sinh(",
    ".tanh(",
    ".cosh(",
    ".asinh(",
    ".acosh(",
    ".atanh(",
    ".sin_cos(",
    ".hypot(",
    ".cbrt(",
    ".exp2(",
    ".exp_m1(",
    ".ln_1p(",
    ".log2(",
    ".gamma(",
    ".ln_gamma(",
];

fn scan(dir: &Path, hits: &mut Vec<String>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            scan(&path, hits);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let text = fs::read_to_string(&path).unwrap();
            // Unit tests may use std math to compute expected values: skip the test
            // module, not everything after the first `#[cfg(test)]` (a test-only
            // function mid-file hid the rest of its file from the scan).
            let code = text.split("#[cfg(test)]\nmod ").next().unwrap();
            for (n, line) in code.lines().enumerate() {
                let line = line.split("//").next().unwrap();
                for f in FORBIDDEN {
                    if line.contains(f) {
                        hits.push(format!("{}:{}: {}", path.display(), n + 1, line.trim()));
                    }
                }
            }
        }
    }
}

#[test]
fn the_core_uses_no_platform_dependent_math() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut hits = Vec::new();
    scan(&src, &mut hits);
    assert!(
        hits.is_empty(),
        "platform-dependent math in the core:\n{}",
        hits.join("\n")
    );
}

#[test]
fn the_rule_catches_a_forbidden_call() {
    // The scanner itself must be able to fail: feed it a file with a forbidden call.
    let dir = std::env::temp_dir().join(format!("rollcage-rule-{}", std::process::id()));
    fs::create_dir_all(&dir).unwrap();
    fs::write(
        dir.join("bad.rs"),
        "fn f(x: f64) -> f64 { x.sin() }\n\
         fn g(x: f64) -> f64 { x.hypot(1.0) }\n\
         fn h(x: f64) -> f64 { x.sin_cos().0 }\n\
         // x.cos() in a comment is fine\n\
         fn k(x: f64) -> f64 { x.sqrt() }\n\
         #[cfg(test)]\n\
         fn only_in_tests() {}\n\
         fn after(x: f64) -> f64 { x.exp() }\n\
         #[cfg(test)]\n\
         mod tests { fn t(x: f64) -> f64 { x.tan() } }\n",
    )
    .unwrap();
    let mut hits = Vec::new();
    scan(&dir, &mut hits);
    fs::remove_dir_all(&dir).unwrap();
    // The four calls outside the test module, not the comment, not sqrt (correctly
    // rounded everywhere), not the test module's tan.
    assert_eq!(hits.len(), 4, "{hits:?}");
}
