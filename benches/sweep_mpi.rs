//! Benchmark of sweeps over MPI ranks (issue 11): the speed-up of 2 ranks over 1 (one
//! thread a rank, so the ranks are the parallelism) on the small grid of tests/sweeps.rs
//! made longer, and the scheduling overhead per work unit on a sweep of cheap units (5-min
//! observations, every simulation its own unit): the time a rank waits from asking for a
//! unit to having it (MPI round trip plus rank 0's polling), and the wall-clock cost of the
//! MPI path against one process.
//!
//! `cargo bench --features mpi --bench sweep_mpi` (needs Open MPI's `mpirun`);
//! `ARIS_BENCH_HOURS` (default 2) sets the observation length of the speed-up grid. Figures,
//! not assertions: these machines are shared and noisy.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The small grid of tests/sweeps.rs (32 simulations, 4 reuse groups); its 30-min
/// observations are made `ARIS_BENCH_HOURS` long.
const SMALL: &str = include_str!("../tests/sweep-files/small.toml");

/// What one run took.
struct Took {
    /// Wall clock of the whole command (MPI start-up included), s.
    wall_s: f64,
    /// CPU time of the command and every process it started (user + system), s: unlike
    /// the wall clock, next to blind to other loads on the machine.
    cpu_s: f64,
    /// timing.json.
    timing: serde_json::Value,
}

/// User + system CPU seconds of the children waited for so far (/proc/self/stat fields
/// cutime and cstime, in clock ticks), or NaN where unreadable.
fn children_cpu_s(tick_hz: f64) -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which may hold spaces) start at field 3.
    let after = stat.rsplit_once(')').map_or("", |(_, a)| a);
    let fields: Vec<f64> = after
        .split_whitespace()
        .map(|f| f.parse().unwrap_or(f64::NAN))
        .collect();
    match (fields.get(16 - 3), fields.get(17 - 3)) {
        (Some(u), Some(s)) => (u + s) / tick_hz,
        _ => f64::NAN,
    }
}

/// Clock ticks per second (`getconf CLK_TCK`; 100 on Linux).
fn tick_hz() -> f64 {
    Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|o| String::from_utf8_lossy(&o.stdout).trim().parse().ok())
        .unwrap_or(100.0)
}

fn die(what: &str) -> ! {
    eprintln!("sweep_mpi: {what}");
    std::process::exit(1)
}

/// Run `aris sweep --quiet --threads <threads> --config <file> <extra>` under `mpirun -n
/// <ranks>`, or directly with no ranks.
fn sweep(file: &Path, ranks: Option<usize>, threads: usize, extra: &[&str]) -> Took {
    let dir = std::env::temp_dir().join(format!(
        "aris-bench-mpi-{}-{}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos())
    ));
    let aris = env!("CARGO_BIN_EXE_aris");
    let mut cmd = match ranks {
        Some(n) => {
            let mut c = Command::new("mpirun");
            c.args(["-n", &n.to_string(), "--oversubscribe", "--bind-to", "none"])
                .arg(aris)
                .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
                .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
            c
        }
        None => Command::new(aris),
    };
    cmd.args([
        "sweep",
        "--quiet",
        "--threads",
        &threads.to_string(),
        "--config",
    ])
    .arg(file)
    .arg("--out")
    .arg(&dir)
    .args(extra);
    let hz = tick_hz();
    let cpu0 = children_cpu_s(hz);
    let t = Instant::now();
    let out = cmd
        .output()
        .unwrap_or_else(|e| die(&format!("{cmd:?}: {e}")));
    let wall_s = t.elapsed().as_secs_f64();
    let cpu_s = children_cpu_s(hz) - cpu0;
    if !out.status.success() {
        die(&format!(
            "{cmd:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let timing = std::fs::read_to_string(dir.join("timing.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_else(|| die("no timing.json"));
    let _ = std::fs::remove_dir_all(&dir);
    Took {
        wall_s,
        cpu_s,
        timing,
    }
}

fn write(name: &str, text: &str) -> PathBuf {
    let f = std::env::temp_dir().join(format!("aris-bench-mpi-{}-{name}", std::process::id()));
    std::fs::write(&f, text).unwrap_or_else(|e| die(&format!("{}: {e}", f.display())));
    f
}

fn f(v: &serde_json::Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or(f64::NAN)
}

fn main() {
    if !Command::new("mpirun")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
    {
        die("needs Open MPI's mpirun (apt-get install openmpi-bin libopenmpi-dev)");
    }
    let hours: f64 = std::env::var("ARIS_BENCH_HOURS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2.0);
    let small = write(
        "small.toml",
        &SMALL.replace("\"30 min\"", &format!("\"{hours} h\"")),
    );
    println!("small grid ({hours} h, 32 simulations in 4 units), one thread a rank:");
    let one = sweep(&small, None, 1, &[]);
    println!(
        "  one process, 1 thread:  {:6.2} s, {:6.2} s CPU",
        f(&one.timing, "wall_s"),
        one.cpu_s
    );
    let two_threads = sweep(&small, None, 2, &[]);
    println!(
        "  one process, 2 threads: {:6.2} s, {:6.2} s CPU",
        f(&two_threads.timing, "wall_s"),
        two_threads.cpu_s
    );
    let r1 = sweep(&small, Some(1), 1, &[]);
    let r2 = sweep(&small, Some(2), 1, &[]);
    for (n, r) in [(1, &r1), (2, &r2)] {
        println!(
            "  mpirun -n {n}:            {:6.2} s sweep, {:6.2} s with MPI start-up, {:6.2} s CPU",
            f(&r.timing, "wall_s"),
            r.wall_s,
            r.cpu_s
        );
    }
    println!(
        "  speed-up of 2 ranks over 1: {:.2} (sweep), {:.2} (with start-up); 2 threads over 1 in one process: {:.2}",
        f(&r1.timing, "wall_s") / f(&r2.timing, "wall_s"),
        r1.wall_s / r2.wall_s,
        f(&one.timing, "wall_s") / f(&two_threads.timing, "wall_s")
    );

    // Cheap units: 40 five-minute simulations, each planned alone.
    let seps: Vec<String> = (0..40)
        .map(|i| format!("\"{:.2} deg\"", 1.0 + 0.05 * i as f64))
        .collect();
    let cheap = write(
        "cheap.toml",
        &format!(
            "[sweep]\nname = \"cheap\"\nposition_angles = 1\nseeds = [1]\n\n[config]\nobservation.duration = \"5 min\"\n\n[[axis]]\nname = \"separation\"\nkey = \"sources.separation\"\nvalues = [{}]\n",
            seps.join(", ")
        ),
    );
    println!("cheap units (40 simulations of 5 min, --no-reuse: 40 units):");
    let local = sweep(&cheap, None, 1, &["--no-reuse"]);
    let per_unit = f(&local.timing, "wall_s") / 40.0;
    println!(
        "  one process, 1 thread: {:.2} s = {:.1} ms a unit; {:.2} s CPU",
        f(&local.timing, "wall_s"),
        per_unit * 1e3,
        local.cpu_s
    );
    for n in [1, 2, 3] {
        let r = sweep(&cheap, Some(n), 1, &["--no-reuse"]);
        let units = f(&r.timing, "units");
        println!(
            "  mpirun -n {n}: {:.2} s sweep ({:.2} s with start-up), {:.2} s CPU: {:+.1} ms CPU a unit over one process (MPI start-up included); a rank waited {:.3} ms for a unit on average",
            f(&r.timing, "wall_s"),
            r.wall_s,
            r.cpu_s,
            (r.cpu_s - local.cpu_s) / units * 1e3,
            f(&r.timing, "waited_for_units_s") / units * 1e3,
        );
    }
}
