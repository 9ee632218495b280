//! Progress reporting to the terminal (a bar on a terminal, log lines otherwise), and
//! to a caller's status slot.

use super::checkpoint::StatusSlot;
use crate::io::input::creep_scenario::Progress;
use crate::results::creep::HistoryRow;
use std::time::Instant;

/// Progress reporting to the terminal.
pub(super) struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    log: bool,
    last_log: Instant,
    start: Instant,
    /// Where every row is posted (a study's status lines), if anywhere.
    pub(super) status: Option<StatusSlot>,
}

impl Reporter {
    pub(super) fn new(mode: Progress) -> Self {
        use std::io::IsTerminal;
        let bar = (mode == Progress::Auto && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new_spinner();
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {msg} (ETA {eta})",
                )
                .expect("template is valid"),
            );
            b
        });
        Reporter {
            log: mode == Progress::Log || (mode == Progress::Auto && bar.is_none()),
            bar,
            last_log: Instant::now(),
            start: Instant::now(),
            status: None,
        }
    }
    pub(super) fn line(&mut self, text: &str) {
        let text = format!("[{:6.1} s] {text}", self.start.elapsed().as_secs_f64());
        if let Some(b) = &self.bar {
            b.println(text);
        } else if self.log {
            eprintln!("{text}");
        }
    }
    pub(super) fn update(&mut self, row: &HistoryRow, fraction: Option<f64>) {
        if let Some(slot) = &self.status {
            // A poisoned slot only loses a status line.
            if let Ok(mut s) = slot.lock() {
                *s = Some(row.clone());
            }
        }
        let msg = format!(
            "stage {} | PSC time {:.3e} s | strain {:.3e} | cracks {}+{}",
            row.stage, row.psc_time_s, row.axial_strain, row.cracks_tension, row.cracks_shear
        );
        if let Some(b) = &self.bar {
            if let Some(f) = fraction {
                if b.length().is_none() {
                    b.set_length(1000);
                }
                b.set_position((f.clamp(0.0, 1.0) * 1000.0) as u64);
            }
            b.set_message(msg);
            b.tick();
        } else if self.log && self.last_log.elapsed().as_secs_f64() > 2.0 {
            eprintln!("creep: {msg}");
            self.last_log = Instant::now();
        }
    }
    pub(super) fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
