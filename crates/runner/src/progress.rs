//! Progress for a program: the calibration's [`Progress`] as bars on a terminal ([`Bars`],
//! indicatif) or plain lines in a log ([`Lines`]); [`for_stdout`] picks one.

use std::collections::HashMap;
use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::Instant;

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use mesodem_calibration::{NoProgress, Progress};

/// One indicatif bar per stage, stacked.
#[derive(Debug, Default)]
pub struct Bars {
    multi: MultiProgress,
    bars: Mutex<HashMap<String, ProgressBar>>,
}

impl Bars {
    /// No bars yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    fn with<F: FnOnce(&ProgressBar)>(&self, stage: &str, f: F) {
        if let Ok(map) = self.bars.lock()
            && let Some(b) = map.get(stage)
        {
            f(b);
        }
    }
}

impl Progress for Bars {
    fn begin(&self, stage: &str, total: u64) {
        let bar = self.multi.add(ProgressBar::new(total));
        let style = ProgressStyle::with_template(
            "{prefix:<32} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        bar.set_prefix(stage.to_string());
        bar.tick();
        if let Ok(mut map) = self.bars.lock() {
            map.insert(stage.to_string(), bar);
        }
    }

    fn advance(&self, stage: &str, message: &str) {
        self.with(stage, |b| {
            b.set_message(message.to_string());
            b.inc(1);
        });
    }

    fn end(&self, stage: &str) {
        self.with(stage, ProgressBar::finish);
    }
}

/// One plain line per stage start, per finished unit and per stage end, for logs (indicatif
/// hides its bars when the output is not a terminal): what runs, its index of n, the stage's
/// elapsed time and the estimated time left (mean time per unit so far × units left), e.g.
/// `[  41.2 s] M20L30 flexure grid 3/20 (10.0 MPa): 12.0 s elapsed, ETA 68 s`.
pub struct Lines {
    start: Instant,
    out: Mutex<Box<dyn Write + Send>>,
    stages: Mutex<HashMap<String, (u64, u64, Instant)>>,
}

impl std::fmt::Debug for Lines {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Lines").finish_non_exhaustive()
    }
}

impl Lines {
    /// Lines to standard output.
    #[must_use]
    pub fn stdout() -> Self {
        Self::to(Box::new(std::io::stdout()))
    }

    /// Lines to `out` (flushed after each line).
    #[must_use]
    pub fn to(out: Box<dyn Write + Send>) -> Self {
        Self {
            start: Instant::now(),
            out: Mutex::new(out),
            stages: Mutex::new(HashMap::new()),
        }
    }

    fn line(&self, text: &str) {
        if let Ok(mut out) = self.out.lock() {
            let t = self.start.elapsed().as_secs_f64();
            // a log that cannot be written must not stop the computation
            let _ = writeln!(out, "[{t:7.1} s] {text}");
            let _ = out.flush();
        }
    }
}

/// `seconds` as `12.3 s`, `4 min 05 s` or `1 h 02 min`.
#[must_use]
pub fn duration_text(seconds: f64) -> String {
    let s = seconds.max(0.0);
    if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        format!("{} min {:02} s", (s / 60.0) as u64, (s % 60.0) as u64)
    } else {
        format!(
            "{} h {:02} min",
            (s / 3600.0) as u64,
            ((s % 3600.0) / 60.0) as u64
        )
    }
}

impl Progress for Lines {
    fn begin(&self, stage: &str, total: u64) {
        if let Ok(mut map) = self.stages.lock() {
            map.insert(stage.to_string(), (total, 0, Instant::now()));
        }
        self.line(&format!("{stage}: start, {total} to run"));
    }

    fn advance(&self, stage: &str, message: &str) {
        let state = self.stages.lock().ok().and_then(|mut map| {
            map.get_mut(stage).map(|e| {
                e.1 += 1;
                *e
            })
        });
        let Some((total, done, since)) = state else {
            self.line(&format!("{stage}: {message}"));
            return;
        };
        let elapsed = since.elapsed().as_secs_f64();
        let left = total.saturating_sub(done);
        let eta = if done > 0 && left > 0 {
            format!(
                ", ETA {}",
                duration_text(elapsed / done as f64 * left as f64)
            )
        } else {
            String::new()
        };
        let what = if message.is_empty() {
            String::new()
        } else {
            format!(" ({message})")
        };
        self.line(&format!(
            "{stage} {done}/{total}{what}: {} elapsed{eta}",
            duration_text(elapsed)
        ));
    }

    fn end(&self, stage: &str) {
        let state = self
            .stages
            .lock()
            .ok()
            .and_then(|mut map| map.remove(stage));
        match state {
            Some((total, done, since)) => self.line(&format!(
                "{stage}: done, {done}/{total} in {}",
                duration_text(since.elapsed().as_secs_f64())
            )),
            None => self.line(&format!("{stage}: done")),
        }
    }
}

/// The reporter for a program: nothing when `quiet`, [`Bars`] when standard output is a
/// terminal, [`Lines`] on standard output otherwise (a log file, a pipe).
#[must_use]
pub fn for_stdout(quiet: bool) -> Box<dyn Progress> {
    if quiet {
        Box::new(NoProgress)
    } else if std::io::stdout().is_terminal() {
        Box::new(Bars::new())
    } else {
        Box::new(Lines::stdout())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);

    impl Write for Shared {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0
                .lock()
                .map_err(|_| std::io::ErrorKind::Other)?
                .extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn lines_give_index_elapsed_and_eta() {
        let buf = Shared::default();
        let p = Lines::to(Box::new(buf.clone()));
        p.begin("grid", 3);
        p.advance("grid", "10 MPa");
        p.advance("grid", "");
        p.advance("grid", "");
        p.end("grid");
        p.advance("unknown", "x");
        let text = String::from_utf8(buf.0.lock().unwrap().clone()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 6, "{text}");
        assert!(lines[0].ends_with("grid: start, 3 to run"));
        assert!(lines[1].contains("grid 1/3 (10 MPa): ") && lines[1].contains("ETA"));
        assert!(lines[3].contains("grid 3/3: ") && !lines[3].contains("ETA"));
        assert!(lines[4].contains("grid: done, 3/3 in "));
        assert!(lines[5].ends_with("unknown: x"));
    }

    #[test]
    fn durations_read_naturally() {
        assert_eq!(duration_text(12.34), "12.3 s");
        assert_eq!(duration_text(245.0), "4 min 05 s");
        assert_eq!(duration_text(3720.0), "1 h 02 min");
    }
}
