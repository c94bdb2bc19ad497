//! `quadrotor-fmu`: the command-line tool (`quadrotor-fmu --help`).
//!
//! - `package [--out DIR] [--linux64 PATH] [--win64 PATH|none]`: write every FMU to DIR (default
//!   `target/fmu`) with those binaries (default: the dist builds of scripts/build-binaries.sh);
//! - `paper [options]`: the paper scenario through the packaged FMUs, with the report;
//! - `fly --plant PATH.fmu --map MAP.toml [options]`: our trajectory and controller against a
//!   plant FMU someone else wrote, with the same report;
//! - `ssp --plant PATH.fmu --map MAP.toml --out system.ssp`: that system as an SSP package;
//! - `study [options]`: the three methods over the flight-condition matrix of issue 14.
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use quadrotor::control::Method;
use quadrotor_fmu_cli::package;
use quadrotor_fmu_cli::paper::{run_case, PlantCase};
use quadrotor_fmu_cli::report::paper::{
    metrics_csv, metrics_markdown, metrics_of, write_figures, write_run_csv, Run, RunMetrics,
};

/// Where `package` writes and `paper` packages by default: the build's own folder.
const DEFAULT_FMU_DIR: &str = "target/fmu";

/// FMI 2.0 Co-Simulation FMUs of the improved-BP sliding-mode quadrotor controller: package
/// them, and run the paper scenario through them.
#[derive(Parser, Debug)]
#[command(name = "quadrotor-fmu", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Build the .fmu files (one per model, all sharing the one shared library).
    Package {
        /// Output folder. An existing .fmu there that quadrotor-fmu did not make is never
        /// replaced.
        #[arg(long, value_name = "DIR", default_value = DEFAULT_FMU_DIR)]
        out: PathBuf,
        /// binaries/linux64/<id>.so [default: the dist build of scripts/build-binaries.sh if
        /// current, else target/release/libquadrotor_fmu.so (not portable)].
        #[arg(long, value_name = "PATH")]
        linux64: Option<PathBuf>,
        /// binaries/win64/<id>.dll, or `none` [default: the dist build if current, else none].
        #[arg(long, value_name = "PATH|none")]
        win64: Option<String>,
    },
    /// Run the paper scenario through the FMUs (trajectory -> controller -> plant, wired by name,
    /// fmi importer) and write CSVs, metrics.csv, metrics.md and SVG figures.
    Paper(PaperArgs),
    /// Fly our trajectory and controller against a plant FMU someone else wrote, connected by a
    /// map file (docs/own-plant.md), and write the report of `paper`. The plant FMU and its
    /// folder are only read.
    Fly(FlyArgs),
    /// Write the system of `fly` (trajectory, controller, your plant, the map's connections and
    /// parameters) as an SSP 1.0 package for libcosim, fmpy.ssp and other SSP hosts.
    Ssp(SspArgs),
    /// The three methods over a matrix of flight conditions (sample period, delay, motor lag,
    /// noise, drag, wind, inertia, mass, all combined), several seeds each: study.csv,
    /// summary.csv, summary.md (with a verdict on each of the paper's claims per condition) and
    /// SVG figures (docs/metrics.md, "Study").
    Study(StudyArgs),
}

#[derive(Args, Debug)]
struct StudyArgs {
    /// Output folder: new, empty, or a previous study's (any other folder is refused).
    #[arg(long, value_name = "DIR", default_value = "results/study")]
    out: PathBuf,
    /// Seeds per (condition, method): seed indices 0..N.
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    seeds: u32,
    /// Flight duration [s].
    #[arg(long, value_name = "S", default_value_t = 60.0, value_parser = positive)]
    duration: f64,
    /// Comma-separated condition names, or all.
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "all")]
    conditions: Vec<String>,
    /// Worker threads.
    #[arg(long, value_name = "N", default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=256))]
    jobs: u32,
    /// Who flies: `fmu`, QuadrotorClosedLoop.fmu through the importer, or `domain`, the plain Rust
    /// loop it is built on (quadrotor::flight; the same numbers bit for bit, tested).
    #[arg(long, value_name = "fmu|domain", default_value = "fmu")]
    runner: String,
    /// QuadrotorClosedLoop.fmu for `--runner fmu` (only read) [default: target/fmu, packaged
    /// when stale].
    #[arg(long, value_name = "PATH")]
    fmu: Option<PathBuf>,
    /// No progress on stderr.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Args, Debug)]
struct FlyArgs {
    /// The plant FMU (FMI 2.0 Co-Simulation).
    #[arg(long, value_name = "PATH.fmu")]
    plant: PathBuf,
    /// The map file (TOML): connections both ways, parameters, waypoints.
    #[arg(long, value_name = "MAP.toml")]
    map: PathBuf,
    /// Comma-separated: two_smc, standard_bp, improved_bp (or 1, 2, 3, or all).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "all")]
    methods: Vec<String>,
    /// Communication step [s].
    #[arg(long, value_name = "H", default_value_t = 1e-3, value_parser = positive)]
    step: f64,
    /// End time [s].
    #[arg(long, value_name = "T", default_value_t = 60.0, value_parser = positive)]
    duration: f64,
    /// Output folder (never the plant's folder).
    #[arg(long, value_name = "DIR", default_value = "results/fly")]
    out: PathBuf,
    /// The plant's name in file names and the report (default: the plant file's stem).
    #[arg(long, value_name = "LABEL")]
    name: Option<String>,
    /// Read ReferenceTrajectory.fmu and SmcBpController.fmu from this folder (only read). Without
    /// it, the FMUs are packaged into target/fmu when missing or older than the build.
    #[arg(long, value_name = "DIR")]
    fmu_dir: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct SspArgs {
    /// The plant FMU (FMI 2.0 Co-Simulation); copied into the package.
    #[arg(long, value_name = "PATH.fmu")]
    plant: PathBuf,
    /// The map file (TOML).
    #[arg(long, value_name = "MAP.toml")]
    map: PathBuf,
    /// The .ssp file to write.
    #[arg(long, value_name = "system.ssp")]
    out: PathBuf,
    /// The DefaultExperiment's step (the OSP FixedStepAlgorithm baseStepSize) [s].
    #[arg(long, value_name = "H", default_value_t = 1e-3, value_parser = positive)]
    step: f64,
    /// The DefaultExperiment's stop time [s].
    #[arg(long, value_name = "T", default_value_t = 60.0, value_parser = positive)]
    duration: f64,
    /// Read ReferenceTrajectory.fmu and SmcBpController.fmu from this folder (only read).
    #[arg(long, value_name = "DIR")]
    fmu_dir: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct PaperArgs {
    /// Comma-separated: two_smc, standard_bp, improved_bp (or 1, 2, 3, or all).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "all")]
    methods: Vec<String>,
    /// Comma-separated: nominal, heavy, light, or NAME=MASS,IXY,IZ with factors on Table 1
    /// (e.g. heavy2=1.5,1.5,0.7).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "nominal,heavy,light")]
    plants: Vec<String>,
    /// Communication step [s].
    #[arg(long, value_name = "H", default_value_t = 1e-3, value_parser = positive)]
    step: f64,
    /// End time [s].
    #[arg(long, value_name = "T", default_value_t = 60.0, value_parser = positive)]
    duration: f64,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "results/paper")]
    out: PathBuf,
    /// Read the .fmu files from this folder (only read, never written). Without it, the FMUs
    /// are packaged into target/fmu when missing or older than the build.
    #[arg(long, value_name = "DIR")]
    fmu_dir: Option<PathBuf>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Package { out, linux64, win64 } => package_into(&out, linux64, win64),
        Command::Paper(args) => paper(args),
        Command::Fly(args) => fly(args),
        Command::Ssp(args) => ssp(args),
        Command::Study(args) => study(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
    }
}

fn package_into(out: &Path, linux64: Option<PathBuf>, win64: Option<String>) -> Result<(), String> {
    let bins = binaries(linux64, win64)?;
    for p in package::package_all(&bins, out).map_err(|e| e.to_string())? {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// Make sure `out_dir` (our own build folder) holds a current `.fmu` for every model of the
/// registry, packaging them all if any is missing or older than the shared library (or this
/// executable, which carries the modelDescriptions). Returns the `.fmu` paths in registry
/// order.
fn ensure_packaged(out_dir: &Path) -> Result<Vec<PathBuf>, String> {
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified());
    let bins = binaries(None, None)?;
    let mut built = std::time::SystemTime::UNIX_EPOCH;
    for (_, _, lib) in bins.entries() {
        built = built.max(modified(lib).map_err(|e| format!("{}: {e}", lib.display()))?);
    }
    if let Ok(t) = std::env::current_exe().and_then(|exe| modified(&exe)) {
        built = built.max(t);
    }
    let paths = fmu_paths(out_dir);
    if paths.iter().any(|p| modified(p).map_or(true, |t| t < built)) {
        package::package_all(&bins, out_dir).map_err(|e| format!("packaging into {}: {e}", out_dir.display()))?;
    }
    Ok(paths)
}

/// The binaries to package: the named ones, the rest by default (see
/// `quadrotor_fmu_cli::package::binaries`); says on stderr what was chosen and what is missing.
fn binaries(linux64: Option<PathBuf>, win64: Option<String>) -> Result<package::Binaries, String> {
    let (mut bins, notes) = match (&linux64, &win64) {
        (Some(l), Some(_)) => (package::Binaries { linux64: l.clone(), win64: None }, vec![]),
        _ => package::binaries::default_binaries().map_err(|e| e.to_string())?,
    };
    for n in &notes {
        let explicit = (n.starts_with("WARNING: linux64") && linux64.is_some())
            || (n.starts_with("WARNING: win64") && win64.is_some());
        if !explicit {
            eprintln!("package: {n}");
        }
    }
    if let Some(l) = linux64 {
        bins.linux64 = l;
    }
    match win64.as_deref() {
        Some("none") => {
            eprintln!("package: WARNING: win64: --win64 none: the FMUs get NO win64 binary");
            bins.win64 = None;
        }
        Some(w) => bins.win64 = Some(PathBuf::from(w)),
        None => {}
    }
    for (platform, _, path) in bins.entries() {
        let size = std::fs::metadata(path).map_err(|e| format!("{platform} binary {}: {e}", path.display()))?.len();
        eprintln!("package: {platform}: {} ({size} bytes)", path.display());
    }
    Ok(bins)
}

/// The `.fmu` path of every model of the registry in `dir`, in registry order.
fn fmu_paths(dir: &Path) -> Vec<PathBuf> {
    quadrotor_fmu::fmus::REGISTRY.iter().map(|k| dir.join(format!("{}.fmu", k.model_name))).collect()
}

/// The FMUs of a folder the user named: every one must be there; none is written.
fn fmus_in(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let paths = fmu_paths(dir);
    let missing: Vec<String> = paths.iter().filter(|p| !p.is_file()).map(|p| p.display().to_string()).collect();
    if !missing.is_empty() {
        return Err(format!(
            "--fmu-dir {}: missing {} (this folder is only read; package the FMUs with `quadrotor-fmu package --out DIR`)",
            dir.display(),
            missing.join(", ")
        ));
    }
    Ok(paths)
}

fn parse_method(s: &str) -> Result<Method, String> {
    match s {
        "1" | "two_smc" | "2-smc" | "2smc" => Ok(Method::TwoSmc),
        "2" | "standard_bp" => Ok(Method::StandardBp),
        "3" | "improved_bp" => Ok(Method::ImprovedBp),
        other => Err(format!("unknown method '{other}' (use two_smc, standard_bp, improved_bp, 1, 2, 3 or all)")),
    }
}

fn positive(v: &str) -> Result<f64, String> {
    match v.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("{v}: expected a positive number")),
    }
}

fn parse_methods(methods: &[String]) -> Result<Vec<Method>, String> {
    if methods.iter().any(|m| m == "all") {
        Ok(vec![Method::TwoSmc, Method::StandardBp, Method::ImprovedBp])
    } else {
        methods.iter().map(|m| parse_method(m)).collect()
    }
}

/// The folder of our own FMUs: `--fmu-dir` (only read) or target/fmu (packaged when stale).
fn our_fmu_dir(fmu_dir: Option<PathBuf>) -> Result<PathBuf, String> {
    match fmu_dir {
        Some(dir) => {
            fmus_in(&dir)?;
            Ok(dir)
        }
        None => {
            let dir = PathBuf::from(DEFAULT_FMU_DIR);
            ensure_packaged(&dir)?;
            Ok(dir)
        }
    }
}

fn fly_fmus(fmu_dir: &Path, plant: PathBuf) -> quadrotor_fmu_cli::fly::FlyFmus {
    quadrotor_fmu_cli::fly::FlyFmus {
        trajectory: fmu_dir.join("ReferenceTrajectory.fmu"),
        controller: fmu_dir.join("SmcBpController.fmu"),
        plant,
    }
}

/// `fly`: a foreign plant through a map file.
fn fly(args: FlyArgs) -> Result<(), String> {
    let FlyArgs { plant, map, methods, step, duration, out, name, fmu_dir } = args;
    let methods = parse_methods(&methods)?;
    quadrotor_fmu_host::steps_between(0.0, duration, step)
        .map_err(|e| format!("--step {step} / --duration {duration}: {e}"))?;
    let label = match name {
        Some(n) => n,
        None => plant.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "plant".into()),
    };
    if label.is_empty() || !label.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c)) {
        return Err(format!("plant name '{label}': use letters, digits, '_', '-' or '.' (--name LABEL)"));
    }
    let dir = our_fmu_dir(fmu_dir)?;
    let cmd = quadrotor_fmu_cli::fly::FlyCommand {
        fmus: fly_fmus(&dir, plant),
        map,
        methods,
        h_s: step,
        t_end_s: duration,
        out,
        label,
    };
    quadrotor_fmu_cli::fly::run_command(&cmd)
}

/// `ssp`: the system of `fly` as an SSP package.
fn ssp(args: SspArgs) -> Result<(), String> {
    let SspArgs { plant, map, out, step, duration, fmu_dir } = args;
    quadrotor_fmu_host::steps_between(0.0, duration, step)
        .map_err(|e| format!("--step {step} / --duration {duration}: {e}"))?;
    let dir = our_fmu_dir(fmu_dir)?;
    let fmus = fly_fmus(&dir, plant);
    let written = quadrotor_fmu_cli::ssp::write_ssp(&fmus, &map, &out, step, duration)?;
    println!("wrote {}", written.display());
    Ok(())
}

/// `paper`: the paper scenario for every (plant, method) through the packaged FMUs.
fn paper(args: PaperArgs) -> Result<(), String> {
    let PaperArgs { methods, plants, step: h, duration: t_end, out, fmu_dir } = args;
    let methods = parse_methods(&methods)?;
    let plants: Vec<PlantCase> = plants.iter().map(|p| PlantCase::parse(p)).collect::<Result<_, _>>()?;
    quadrotor_fmu_host::steps_between(0.0, t_end, h).map_err(|e| format!("--step {h} / --duration {t_end}: {e}"))?;
    let mut names = std::collections::BTreeSet::new();
    for p in &plants {
        if !names.insert(p.name.clone()) {
            return Err(format!("plant name '{}' given twice", p.name));
        }
    }
    let fmu_dir = match fmu_dir {
        // A folder the user names is only read: its FMUs are never replaced or repackaged.
        Some(dir) => {
            for p in fmus_in(&dir)? {
                println!("FMU {} (read only)", p.display());
            }
            dir
        }
        None => {
            let dir = PathBuf::from(DEFAULT_FMU_DIR);
            for p in ensure_packaged(&dir)? {
                println!("FMU {}", p.display());
            }
            dir
        }
    };
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut runs = Vec::new();
    for plant in &plants {
        for &method in &methods {
            let label = format!("{} / {}", plant.name, method.name());
            let started = std::time::Instant::now();
            print!("run {label:28} t =");
            let _ = std::io::stdout().flush();
            let run = run_case(&fmu_dir, method, plant, h, t_end, |t| {
                if (t.round() as i64) % 10 == 0 {
                    print!(" {t:.0}");
                    let _ = std::io::stdout().flush();
                }
            })
            .map_err(|e| format!("{label}: {e}"))?;
            let csv = out.join(format!("{}_{}.csv", plant.name, method.name()));
            write_run_csv(&run, &csv).map_err(|e| format!("{}: {e}", csv.display()))?;
            match &run.outcome {
                Ok(()) => println!("  done in {:.2} s -> {}", started.elapsed().as_secs_f64(), csv.display()),
                Err(e) => println!("  STOPPED: {e}"),
            }
            runs.push(run);
        }
    }
    let metrics: Vec<RunMetrics> = runs.iter().map(metrics_of).collect();
    let write = |name: &str, text: String| -> Result<(), String> {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    write("metrics.csv", metrics_csv(&metrics))?;
    let md = metrics_markdown(&metrics);
    write(
        "metrics.md",
        format!(
            "# Paper scenario: measured metrics\n\nh = {h} s, 0 <= t <= {t_end} s, through the packaged FMUs \
             (quadrotor-fmu paper). RMS over all samples; metric definitions in docs/metrics.md.\n\n{md}"
        ),
    )?;
    for plant in &plants {
        let of_plant: Vec<&Run> = runs.iter().filter(|r| r.plant == plant.name).collect();
        let figs = write_figures(&plant.name, &of_plant, &out).map_err(|e| format!("figures: {e}"))?;
        println!("figures {}", figs.join(" "));
    }
    println!("\n{md}");
    println!("wrote {}", out.display());
    Ok(())
}

/// `study`: the condition matrix.
fn study(args: StudyArgs) -> Result<(), String> {
    use quadrotor_fmu_cli::study::{self, runner};
    let StudyArgs { out, seeds, duration, conditions, jobs, runner: who, fmu, quiet } = args;
    let opts = study::StudyOptions {
        conditions: study::conditions::select(&conditions)?,
        seeds,
        duration_s: duration,
        jobs: jobs as usize,
        progress: !quiet,
    };
    study::check_out(&out)?;
    let runner: Box<dyn runner::Runner> = match who.as_str() {
        "domain" => Box::new(runner::DomainRunner),
        "fmu" => {
            let fmu = match fmu {
                Some(p) if p.is_file() => p,
                Some(p) => return Err(format!("--fmu {}: no such file", p.display())),
                None => {
                    let dir = PathBuf::from(DEFAULT_FMU_DIR);
                    ensure_packaged(&dir)?;
                    dir.join("QuadrotorClosedLoop.fmu")
                }
            };
            Box::new(runner::FmuRunner::open(fmu)?)
        }
        other => return Err(format!("--runner {other}: use fmu or domain")),
    };
    let started = std::time::Instant::now();
    let rows = study::run_study(&opts, runner.as_ref())?;
    let summary = study::write_outputs(&out, &opts, &rows, &runner.name())?;
    let diverged = summary.iter().map(|r| r.diverged).sum::<usize>();
    println!(
        "{} runs ({diverged} diverged) in {:.1} s by the {}",
        rows.len(),
        started.elapsed().as_secs_f64(),
        runner.name()
    );
    println!("wrote {}", out.display());
    Ok(())
}
