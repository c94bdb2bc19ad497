//! `quadrotor-fmu` command-line tool.
//!
//! - `package [--out DIR]`: write every FMU to DIR (default `target/fmu`).
use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "usage: quadrotor-fmu <command> [options]

commands:
  package [--out DIR]     build the .fmu files (default DIR: target/fmu)
";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}

fn run(args: &[String]) -> Result<(), String> {
    match args.first().map(String::as_str) {
        Some("package") => {
            let mut out = PathBuf::from("target/fmu");
            let mut it = args[1..].iter();
            while let Some(a) = it.next() {
                match a.as_str() {
                    "--out" => out = PathBuf::from(it.next().ok_or("--out needs a folder")?),
                    other => return Err(format!("package: unknown option '{other}'\n{USAGE}")),
                }
            }
            let lib = quadrotor_fmu::package::library_beside_exe().map_err(|e| e.to_string())?;
            for p in quadrotor_fmu::package::package_all(&lib, &out).map_err(|e| e.to_string())? {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        Some("-h") | Some("--help") | Some("help") => {
            print!("{USAGE}");
            Ok(())
        }
        Some(other) => Err(format!("unknown command '{other}'\n{USAGE}")),
        None => Err(format!("no command given\n{USAGE}")),
    }
}

/// Make sure `out_dir` holds a current `.fmu` for every model of the registry, packaging them
/// all if any is missing or older than the shared library (or this executable, which carries
/// the modelDescriptions). Returns the `.fmu` paths in registry order. For commands that run
/// the packaged FMUs through the importer (`quadrotor_fmu_host`), e.g. `paper`.
#[allow(dead_code)]
fn ensure_packaged(out_dir: &std::path::Path) -> Result<Vec<PathBuf>, String> {
    let modified = |p: &std::path::Path| std::fs::metadata(p).and_then(|m| m.modified());
    let lib = quadrotor_fmu::package::library_beside_exe().map_err(|e| e.to_string())?;
    let mut built = modified(&lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    if let Ok(t) = std::env::current_exe().and_then(|exe| modified(&exe)) {
        built = built.max(t);
    }
    let paths: Vec<PathBuf> = quadrotor_fmu::fmus::REGISTRY
        .iter()
        .map(|k| out_dir.join(format!("{}.fmu", k.model_name)))
        .collect();
    if paths.iter().any(|p| modified(p).map_or(true, |t| t < built)) {
        quadrotor_fmu::package::package_all(&lib, out_dir).map_err(|e| format!("packaging into {}: {e}", out_dir.display()))?;
    }
    Ok(paths)
}
