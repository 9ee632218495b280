//! A stress history: the staircase of load stages that every evaluation and fit runs over
//! (constant stress is its one-stage case). The formulas that use it are in
//! [`crate::creep_law::graded`].

use crate::error::{Error, Result};

/// One load stage: `stress` acts from `start` on.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stage {
    /// Stress of the stage (user's units; compression positive).
    pub stress: f64,
    /// Time at which the stage begins.
    pub start: f64,
}

/// A stress history: stages with strictly increasing start times, the first at t = 0.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StressHistory {
    stages: Vec<Stage>,
}

impl StressHistory {
    /// Constant stress applied at t = 0.
    pub fn constant(stress: f64) -> Result<StressHistory> {
        StressHistory::staged(&[(stress, 0.0)])
    }

    /// Constant stress applied at t = 0, unchecked (for [`crate::creep_law::models::strain`]).
    pub(crate) fn constant_unchecked(stress: f64) -> StressHistory {
        StressHistory {
            stages: vec![Stage { stress, start: 0.0 }],
        }
    }

    /// Stages as `(stress, start)` pairs; the first must start at 0, starts strictly
    /// increasing, stresses finite.
    pub fn staged(stages: &[(f64, f64)]) -> Result<StressHistory> {
        if stages.is_empty() {
            return Err(Error::argument(
                "stages",
                "at least one stage S@T is needed",
            ));
        }
        for (i, &(s, t)) in stages.iter().enumerate() {
            if !s.is_finite() {
                return Err(Error::argument(
                    "stress",
                    format!("stage {}: stress must be finite, got {s}", i + 1),
                ));
            }
            if !t.is_finite() {
                return Err(Error::argument(
                    "stages",
                    format!("stage {}: start time must be finite, got {t}", i + 1),
                ));
            }
            if i == 0 && t != 0.0 {
                return Err(Error::argument(
                    "stages",
                    format!("the first stage must start at T1 = 0, got {t}"),
                ));
            }
            if i > 0 && t <= stages[i - 1].1 {
                return Err(Error::argument(
                    "stages",
                    format!(
                        "stage start times must be strictly increasing: stage {} starts at {t}, \
                         not after {}",
                        i + 1,
                        stages[i - 1].1
                    ),
                ));
            }
        }
        Ok(StressHistory {
            stages: stages
                .iter()
                .map(|&(stress, start)| Stage { stress, start })
                .collect(),
        })
    }

    /// The stages.
    pub fn stages(&self) -> &[Stage] {
        &self.stages
    }

    /// Stress acting at time `t` (stage `i` acts from its start on).
    pub fn stress_at(&self, t: f64) -> f64 {
        self.stages
            .iter()
            .rev()
            .find(|s| s.start <= t)
            .map_or(0.0, |s| s.stress)
    }

    /// The distinct stress levels, in order of appearance.
    pub fn levels(&self) -> Vec<f64> {
        let mut v: Vec<f64> = Vec::new();
        for s in &self.stages {
            if !v.contains(&s.stress) {
                v.push(s.stress);
            }
        }
        v
    }
}

/// A time must be finite and non-negative.
pub(crate) fn check_time(t: f64) -> Result<()> {
    if t.is_finite() && t >= 0.0 {
        Ok(())
    } else {
        Err(Error::argument(
            "times",
            format!("times must be finite and non-negative, got {t}"),
        ))
    }
}

/// Times must be finite, non-negative and strictly increasing.
pub fn check_times(times: &[f64]) -> Result<()> {
    if times.is_empty() {
        return Err(Error::argument("times", "at least one time is needed"));
    }
    for (i, &t) in times.iter().enumerate() {
        check_time(t)?;
        if i > 0 && t <= times[i - 1] {
            return Err(Error::argument(
                "times",
                format!(
                    "times must be strictly increasing: {t} (position {}) follows {}",
                    i + 1,
                    times[i - 1]
                ),
            ));
        }
    }
    Ok(())
}
