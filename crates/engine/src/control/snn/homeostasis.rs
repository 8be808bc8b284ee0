//! Optional duty-cycle homeostasis (docs/control.md §10), an extension: the paper mentions
//! trying it without giving a rule and the published code has none. Off in both presets.

use serde::{Deserialize, Serialize};

/// How the rule reacts to a duty outside the band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HomeostasisMode {
    /// Too busy: weights shrink and the threshold rises; too quiet: the reverse.
    Homeostatic,
    /// The paper's wording: scale weights and threshold together by (1 ± rate).
    PaperLiteral,
}

/// Parameters of the duty-cycle rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Homeostasis {
    /// Off by default; when off nothing below has any effect.
    pub enabled: bool,
    /// Control updates between checks.
    pub window: usize,
    /// Target duty band `[low, high]`; inside it nothing changes.
    pub band: [f64; 2],
    /// The adjustment rate eta.
    pub rate: f64,
    /// Which rule to apply.
    pub mode: HomeostasisMode,
}

impl Default for Homeostasis {
    fn default() -> Self {
        Self {
            enabled: false,
            window: 10,
            band: [0.1, 0.5],
            rate: 0.05,
            mode: HomeostasisMode::Homeostatic,
        }
    }
}

impl Homeostasis {
    /// True if the rule is to be applied after the control update with 0-based index `update`
    /// (never with a zero window).
    pub fn checks_after(&self, update: usize) -> bool {
        self.enabled && (update + 1).is_multiple_of(self.window)
    }
}
