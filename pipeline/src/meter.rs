//! Wall time, CPU time and peak resident memory of each stage. The peak is the kernel's VmHWM
//! (high-water mark of resident memory) read from /proc/self/status; before each stage it is reset by
//! writing 5 to /proc/self/clear_refs (Linux 4.0+), so each stage's figure is its own peak, not the
//! run's so far. CPU time (all threads, user + system, from /proc/self/stat) tells what a stage costs
//! when the machine is shared and wall time mostly measures the wait for a core.

use serde::Serialize;
use std::time::Instant;

/// One stage's cost.
#[derive(Clone, Debug, Serialize)]
pub struct StageTiming {
    pub stage: String,
    /// Wall-clock time.
    pub seconds: f64,
    /// CPU time of all the process's threads during the stage, user + system. None without /proc.
    pub cpu_seconds: Option<f64>,
    /// Peak resident memory of the whole process during the stage. None where /proc is unavailable.
    pub peak_memory_bytes: Option<u64>,
    /// False where the peak could not be reset before the stage: then it is the peak since the process
    /// started, an upper bound.
    pub peak_is_per_stage: bool,
}

/// Collects [`StageTiming`]s in the order stages ran.
#[derive(Default)]
pub struct Meter {
    pub stages: Vec<StageTiming>,
}

impl Meter {
    /// Runs `work` as stage `name`, recording its wall time and peak memory.
    pub fn stage<T>(&mut self, name: &str, work: impl FnOnce() -> T) -> T {
        let reset = reset_peak_memory();
        let cpu_start = cpu_seconds();
        let start = Instant::now();
        let result = work();
        self.stages.push(StageTiming {
            stage: name.to_string(),
            seconds: start.elapsed().as_secs_f64(),
            cpu_seconds: cpu_seconds().zip(cpu_start).map(|(end, start)| end - start),
            peak_memory_bytes: peak_memory_bytes(),
            peak_is_per_stage: reset,
        });
        result
    }

    pub fn total_seconds(&self) -> f64 {
        self.stages.iter().map(|s| s.seconds).sum()
    }

    /// CPU time over all stages; None if any stage lacks it.
    pub fn cpu_seconds(&self) -> Option<f64> {
        self.stages.iter().map(|s| s.cpu_seconds).sum()
    }

    /// The largest per-stage peak: the run's peak memory.
    pub fn peak_memory_bytes(&self) -> Option<u64> {
        self.stages.iter().filter_map(|s| s.peak_memory_bytes).max()
    }
}

/// Peak resident memory of this process (VmHWM), bytes.
pub fn peak_memory_bytes() -> Option<u64> {
    proc_bytes("/proc/self/status", "VmHWM")
}

/// A memory field (in kB there) of a /proc file, bytes: `VmHWM` or `VmRSS` of /proc/PID/status,
/// `MemTotal` of /proc/meminfo.
pub fn proc_bytes(file: &str, field: &str) -> Option<u64> {
    let status = std::fs::read_to_string(file).ok()?;
    let line = status.lines().find_map(|l| l.strip_prefix(field)?.strip_prefix(':'))?;
    let kib: u64 = line.trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kib * 1024)
}

/// User + system CPU time of the whole process so far (fields 14 and 15 of /proc/self/stat, in
/// USER_HZ ticks: 100 per second on every Linux architecture's ABI).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) may hold spaces: count fields after its closing parenthesis.
    let mut fields = stat.rsplit_once(')')?.1.split_whitespace();
    let utime: u64 = fields.nth(11)?.parse().ok()?;
    let stime: u64 = fields.next()?.parse().ok()?;
    Some((utime + stime) as f64 / 100.0)
}

/// Resets VmHWM to the current resident size. Returns whether it worked.
fn reset_peak_memory() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stage_that_touches_64_mib_peaks_above_it() {
        let mut meter = Meter::default();
        let sum = meter.stage("touch", || {
            let v = vec![1u8; 64 << 20];
            v.iter().map(|&b| b as u64).sum::<u64>()
        });
        assert_eq!(sum, 64 << 20);
        // Busy until the process has used 100 ms more CPU (however long a shared machine makes that):
        // the stage's CPU time must include them.
        if let Some(before) = cpu_seconds() {
            meter.stage("spin", || {
                let start = std::time::Instant::now();
                while cpu_seconds().unwrap() < before + 0.1 && start.elapsed().as_secs() < 20 {}
            });
            let cpu = meter.stages[1].cpu_seconds.unwrap();
            // CPU time is counted in clock ticks (10 ms): the stage's own readings may miss one tick.
            assert!(cpu >= 0.085, "cpu {cpu}");
        }
        meter.stages.truncate(1);
        let stage = &meter.stages[0];
        assert_eq!(stage.stage, "touch");
        assert!(stage.seconds > 0.0);
        if let Some(peak) = stage.peak_memory_bytes {
            assert!(peak >= 64 << 20, "peak {peak}");
        }
        // A later small stage sees a lower peak only when the reset works.
        meter.stage("small", || ());
        if let (Some(big), Some(small), true) = (
            meter.stages[0].peak_memory_bytes,
            meter.stages[1].peak_memory_bytes,
            meter.stages[1].peak_is_per_stage,
        ) {
            assert!(small + (32 << 20) < big, "small {small} big {big}");
        }
        assert_eq!(meter.peak_memory_bytes(), meter.stages[0].peak_memory_bytes);
    }
}
