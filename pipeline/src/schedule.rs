//! Runs jobs as child processes, at most `jobs` at a time and, as far as their estimates tell, within a
//! memory budget: a job starts only when the estimated peaks of the running jobs and its own fit under
//! the budget. A job whose estimate alone is over the budget starts when nothing else runs.
//!
//! In: [`Job`]s (a command, the bytes for its standard input, an estimated peak) in the order to start
//! them, and a [`Budget`]. Out: a [`Finished`] per job that ran, told to an [`Events`] as each
//! finishes, and the largest summed resident memory sampled.
//!
//! A child process per job: one job's crash, abort or out-of-memory kill is that job's failure, not the
//! batch's, and its memory can be measured alone. Resident memory is sampled from /proc/PID/status
//! (VmRSS) every [`SAMPLE_INTERVAL`]: the peak of a job is the largest sample (a spike between two
//! samples is missed), and the kernel's own high-water marks are no use here because each stage of a
//! run resets its process's (see `meter`).

use std::io::{Read, Write};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// How often running jobs are polled and their memory sampled.
pub const SAMPLE_INTERVAL: Duration = Duration::from_millis(20);

/// One process to run.
pub struct Job {
    /// The caller's number for the job (an index into its own list).
    pub id: usize,
    pub command: Command,
    /// Written to the child's standard input, which is then closed.
    pub stdin: Vec<u8>,
    /// The peak resident memory the job is expected to reach, bytes.
    pub estimate: u64,
}

/// How much may run at once.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    pub jobs: usize,
    pub max_memory: u64,
}

/// A job that ran to its end.
#[derive(Debug)]
pub struct Finished {
    pub id: usize,
    pub status: ExitStatus,
    /// The child's standard error, whole.
    pub stderr: String,
    pub seconds: f64,
    /// The largest resident memory sampled; None if the child ended before the first sample or
    /// /proc is not there.
    pub peak_rss: Option<u64>,
}

/// What a caller hears while the jobs run (a progress display, a log).
pub trait Events {
    fn started(&mut self, id: usize, estimate: u64);
    /// A memory sample of a running job.
    fn sampled(&mut self, id: usize, rss: u64);
    /// A job ended. Returning false stops new jobs from starting (the running ones finish).
    fn finished(&mut self, finished: Finished) -> bool;
}

struct Running {
    id: usize,
    child: Child,
    estimate: u64,
    start: Instant,
    peak: Option<u64>,
    stderr: std::thread::JoinHandle<String>,
}

/// Runs `jobs` in order under `budget`; returns the largest sum of the running jobs' resident memory
/// over the samples (None without /proc). A job that cannot be started is a finished failure.
pub fn run(jobs: Vec<Job>, budget: Budget, events: &mut dyn Events) -> Option<u64> {
    let mut pending = jobs.into_iter().peekable();
    let mut running: Vec<Running> = Vec::new();
    let mut go_on = true;
    let mut peak_sum: Option<u64> = None;
    loop {
        while go_on && running.len() < budget.jobs.max(1) {
            let Some(next) = pending.peek() else { break };
            let committed: u64 = running.iter().map(|r| r.estimate).sum();
            if !running.is_empty() && committed + next.estimate > budget.max_memory {
                break;
            }
            let job = pending.next().expect("peeked");
            let (id, estimate) = (job.id, job.estimate);
            match spawn(job) {
                Ok(r) => {
                    events.started(id, estimate);
                    running.push(r);
                }
                Err(e) => {
                    let finished = Finished {
                        id,
                        status: failed_status(),
                        stderr: format!("lodbake: error: cannot start a worker process: {e}\n"),
                        seconds: 0.0,
                        peak_rss: None,
                    };
                    go_on &= events.finished(finished);
                }
            }
        }
        if running.is_empty() {
            return peak_sum;
        }
        std::thread::sleep(SAMPLE_INTERVAL);
        let mut sum = None;
        let mut i = 0;
        while i < running.len() {
            let r = &mut running[i];
            if let Some(rss) = crate::meter::proc_bytes(&format!("/proc/{}/status", r.child.id()), "VmRSS") {
                r.peak = r.peak.max(Some(rss));
                sum = Some(sum.unwrap_or(0) + rss);
                events.sampled(r.id, rss);
            }
            match r.child.try_wait() {
                Ok(None) => i += 1,
                result => {
                    let r = running.remove(i);
                    let status = match result {
                        Ok(Some(status)) => status,
                        _ => r.child.wait_with_output().map(|o| o.status).unwrap_or_else(|_| failed_status()),
                    };
                    let stderr = r.stderr.join().unwrap_or_default();
                    let finished = Finished {
                        id: r.id,
                        status,
                        stderr,
                        seconds: r.start.elapsed().as_secs_f64(),
                        peak_rss: r.peak,
                    };
                    go_on &= events.finished(finished);
                }
            }
        }
        peak_sum = peak_sum.max(sum);
    }
}

fn spawn(mut job: Job) -> std::io::Result<Running> {
    let mut child = job.command.stdin(Stdio::piped()).stdout(Stdio::null()).stderr(Stdio::piped()).spawn()?;
    // A recipe is a few hundred bytes: it fits the pipe, so this write cannot wait on the child. A child
    // that dies before reading fails the write (EPIPE); its exit status tells why, as for any failure.
    if let Some(mut stdin) = child.stdin.take() {
        let _ = stdin.write_all(&job.stdin);
    }
    let mut stderr = child.stderr.take();
    // Read on a thread: a child that fills its stderr pipe must not block while we wait for it.
    let stderr = std::thread::spawn(move || {
        let mut text = String::new();
        if let Some(pipe) = stderr.as_mut() {
            let _ = pipe.read_to_string(&mut text);
        }
        text
    });
    Ok(Running { id: job.id, child, estimate: job.estimate, start: Instant::now(), peak: None, stderr })
}

/// The status of a job that could not be run or waited for.
fn failed_status() -> ExitStatus {
    use std::os::unix::process::ExitStatusExt;
    ExitStatus::from_raw(1 << 8)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Log {
        started: Vec<usize>,
        running: usize,
        most_running: usize,
        finished: Vec<(usize, i32)>,
        stop_after_failure: bool,
    }

    impl Events for Log {
        fn started(&mut self, id: usize, _: u64) {
            self.started.push(id);
            self.running += 1;
            self.most_running = self.most_running.max(self.running);
        }
        fn sampled(&mut self, _: usize, _: u64) {}
        fn finished(&mut self, f: Finished) -> bool {
            self.running -= 1;
            let code = f.status.code().unwrap_or(-1);
            self.finished.push((f.id, code));
            !(self.stop_after_failure && code != 0)
        }
    }

    fn sh(id: usize, script: &str, estimate: u64) -> Job {
        let mut command = Command::new("sh");
        command.args(["-c", script]);
        Job { id, command, stdin: Vec::new(), estimate }
    }

    fn log(stop_after_failure: bool) -> Log {
        Log { started: vec![], running: 0, most_running: 0, finished: vec![], stop_after_failure }
    }

    #[test]
    fn the_memory_budget_and_the_job_count_bound_what_runs_at_once() {
        let jobs = (0..4).map(|i| sh(i, "sleep 0.1", 600)).collect();
        let mut events = log(false);
        run(jobs, Budget { jobs: 4, max_memory: 1000 }, &mut events);
        assert_eq!(events.most_running, 1, "two estimates of 600 do not fit in 1000");
        let jobs = (0..4).map(|i| sh(i, "sleep 0.1", 1)).collect();
        let mut events = log(false);
        run(jobs, Budget { jobs: 2, max_memory: 1000 }, &mut events);
        assert_eq!(events.most_running, 2);
        assert_eq!(events.started, [0, 1, 2, 3], "started in order");
        // One job larger than the budget still runs, alone.
        let mut events = log(false);
        run(vec![sh(0, "true", 5000), sh(1, "true", 1)], Budget { jobs: 2, max_memory: 1000 }, &mut events);
        assert_eq!(events.most_running, 1);
        assert_eq!(events.finished.len(), 2);
    }

    #[test]
    fn a_failure_stops_new_jobs_when_asked_and_stderr_comes_back() {
        let jobs = vec![sh(0, "echo oops >&2; exit 2", 1), sh(1, "true", 1)];
        let mut events = log(true);
        run(jobs, Budget { jobs: 1, max_memory: 10 }, &mut events);
        assert_eq!(events.finished, [(0, 2)], "job 1 never started");
        let mut stderr = String::new();
        struct Keep<'a>(&'a mut String);
        impl Events for Keep<'_> {
            fn started(&mut self, _: usize, _: u64) {}
            fn sampled(&mut self, _: usize, _: u64) {}
            fn finished(&mut self, f: Finished) -> bool {
                *self.0 = f.stderr;
                true
            }
        }
        run(vec![sh(0, "echo oops >&2", 1)], Budget { jobs: 1, max_memory: 10 }, &mut Keep(&mut stderr));
        assert_eq!(stderr, "oops\n");
    }
}
