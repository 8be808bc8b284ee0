//! Which steps of an episode something happened in, as compact runs (`5-29, 40`): how the
//! steps that EvoGym's self-collision test aborted are reported.

use std::fmt;

use crate::limits::MAX_LISTED_STEP_RANGES;

/// Steps, pushed in increasing order, kept as inclusive runs of consecutive steps. At most
/// [`MAX_LISTED_STEP_RANGES`] runs are kept; later steps are only counted, so an episode's
/// memory stays bounded however often it happens.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct StepRanges {
    ranges: Vec<(usize, usize)>,
    count: usize,
}

impl StepRanges {
    /// No steps.
    pub const fn new() -> Self {
        Self {
            ranges: Vec::new(),
            count: 0,
        }
    }

    /// Adds `step`, which must come after every step added before.
    pub fn push(&mut self, step: usize) {
        debug_assert!(self.ranges.last().is_none_or(|&(_, last)| last < step));
        self.count += 1;
        let listed = self.ranges.len();
        match self.ranges.last_mut() {
            Some((_, last)) if *last + 1 == step => *last = step,
            _ if listed < MAX_LISTED_STEP_RANGES => self.ranges.push((step, step)),
            _ => {}
        }
    }

    /// How many steps were added.
    pub fn count(&self) -> usize {
        self.count
    }

    /// True when no step was added.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The listed runs `(first, last)`, inclusive, in order.
    pub fn ranges(&self) -> &[(usize, usize)] {
        &self.ranges
    }

    /// Every listed step, in order.
    pub fn listed_steps(&self) -> impl Iterator<Item = usize> + '_ {
        self.ranges.iter().flat_map(|&(first, last)| first..=last)
    }
}

/// `5-29, 40, 52-60`, and `and N more steps` when not all are listed.
impl fmt::Display for StepRanges {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (index, &(first, last)) in self.ranges.iter().enumerate() {
            if index > 0 {
                f.write_str(", ")?;
            }
            if first == last {
                write!(f, "{first}")?;
            } else {
                write!(f, "{first}-{last}")?;
            }
        }
        let listed: usize = self.ranges.iter().map(|&(a, b)| b - a + 1).sum();
        if listed < self.count {
            write!(f, " and {} more steps", self.count - listed)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consecutive_steps_merge_into_runs() {
        let mut steps = StepRanges::new();
        for step in [5, 6, 7, 10, 12, 13] {
            steps.push(step);
        }
        assert_eq!(steps.count(), 6);
        assert_eq!(steps.ranges(), &[(5, 7), (10, 10), (12, 13)]);
        assert_eq!(steps.to_string(), "5-7, 10, 12-13");
        assert_eq!(
            steps.listed_steps().collect::<Vec<_>>(),
            [5, 6, 7, 10, 12, 13]
        );
    }

    #[test]
    fn runs_beyond_the_limit_are_counted_not_listed() {
        let mut steps = StepRanges::new();
        for run in 0..MAX_LISTED_STEP_RANGES + 3 {
            steps.push(run * 10);
        }
        assert_eq!(steps.ranges().len(), MAX_LISTED_STEP_RANGES);
        assert_eq!(steps.count(), MAX_LISTED_STEP_RANGES + 3);
        assert!(steps.to_string().ends_with(" and 3 more steps"), "{steps}");
    }
}
