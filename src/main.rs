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
