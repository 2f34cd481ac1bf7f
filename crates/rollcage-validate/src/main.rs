//! `rollcage-validate`: runs the validation manoeuvres and writes their results.
//!
//! ```text
//! rollcage-validate [--out DIR] [--commonroad INPUT.json]
//! ```
//!
//! Always runs the closed-form checks for the project's and the paper's readings,
//! prints their table and writes `DIR/closed_form.json` and `DIR/series/*.csv`. With
//! `--commonroad`, also maps the CommonRoad parameter set in INPUT.json onto rollcage,
//! runs its manoeuvres and writes `DIR/commonroad/mapping.json` and
//! `DIR/commonroad/*.csv` (compared by `validation/validate.py`). Exits 1 when a
//! closed-form check of the project's readings fails (the paper's readings are reported,
//! not required to pass), 2 on bad arguments or input.

use std::path::PathBuf;
use std::process::ExitCode;

use rollcage_validate::commonroad::{map_parameters, mapping_json, run, Manoeuvre};
use rollcage_validate::{closed_form, fmt_num, Variant};
use serde_json::{json, Value};

fn main() -> ExitCode {
    let mut out = PathBuf::from("target/validation");
    let mut commonroad: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = args.next().map(PathBuf::from).unwrap_or(out),
            "--commonroad" => commonroad = args.next().map(PathBuf::from),
            "-h" | "--help" => {
                println!("usage: rollcage-validate [--out DIR] [--commonroad INPUT.json]");
                return ExitCode::SUCCESS;
            }
            other => {
                eprintln!("rollcage-validate: unknown argument `{other}`");
                return ExitCode::from(2);
            }
        }
    }
    match main_inner(&out, commonroad.as_ref()) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("rollcage-validate: {e}");
            ExitCode::from(2)
        }
    }
}

fn write(path: &std::path::Path, text: &str) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn main_inner(out: &std::path::Path, commonroad: Option<&PathBuf>) -> Result<bool, String> {
    let mut all = Vec::new();
    let mut ok = true;
    println!(
        "{:<34} {:>8} {:>12} {:>12} {:>9} {:>18}  pass",
        "check", "variant", "reference", "rollcage", "error %", "tolerance"
    );
    for variant in Variant::BOTH {
        let outcome = closed_form::run(variant);
        for c in &outcome.checks {
            let rel = if c.reference != 0.0 {
                fmt_num(100.0 * (c.value - c.reference) / c.reference.abs())
            } else {
                "-".into()
            };
            println!(
                "{:<34} {:>8} {:>12} {:>12} {:>9} {:>18}  {}",
                c.id,
                variant.name(),
                fmt_num(c.reference),
                fmt_num(c.value),
                rel,
                c.tolerance.describe(c.unit),
                if c.pass() { "yes" } else { "NO" }
            );
            if variant == Variant::Project && !c.pass() {
                ok = false;
            }
            all.push(c.to_json(variant));
        }
        for s in &outcome.series {
            write(
                &out.join("series").join(format!("{}.csv", s.name)),
                &s.to_csv(),
            )?;
        }
    }
    write(
        &out.join("closed_form.json"),
        &serde_json::to_string_pretty(&json!({ "dt_s": closed_form::DT, "checks": all }))
            .expect("JSON"),
    )?;
    if let Some(input) = commonroad {
        let text =
            std::fs::read_to_string(input).map_err(|e| format!("{}: {e}", input.display()))?;
        let v: Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", input.display()))?;
        let v_ref = v["v_ref"].as_f64().ok_or("missing number `v_ref`")?;
        let map = map_parameters(&v["vehicle"], v_ref)?;
        let dir = out.join("commonroad");
        write(
            &dir.join("mapping.json"),
            &serde_json::to_string_pretty(&mapping_json(&map)).expect("JSON"),
        )?;
        let list = v["manoeuvres"]
            .as_array()
            .ok_or("missing list `manoeuvres`")?;
        for entry in list {
            let name = entry["name"].as_str().ok_or("manoeuvre without `name`")?;
            let m = Manoeuvre::from_json(entry)?;
            for variant in Variant::BOTH {
                let s = run(&map, variant, name, &m);
                write(&dir.join(format!("{}.csv", s.name)), &s.to_csv())?;
            }
        }
        println!(
            "commonroad: {} manoeuvres written to {}",
            list.len(),
            dir.display()
        );
    }
    let failed = all
        .iter()
        .filter(|c| c["variant"] == "project" && c["pass"] == false)
        .count();
    println!(
        "closed form, project readings: {} passed, {} failed",
        all.iter().filter(|c| c["variant"] == "project").count() - failed,
        failed
    );
    Ok(ok)
}
