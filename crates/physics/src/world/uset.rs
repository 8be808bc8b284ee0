//! A model of the iteration order of libstdc++'s `std::unordered_set<int>`
//! (docs/physics.md §2.4.5).
//!
//! EvoGym walks several such sets, and their order decides the leaf order of the
//! bounding-box trees and ties in the tree construction, hence the order in which
//! contact forces are summed. Reproducing it is part of being bit-identical.

/// Bucket counts of libstdc++'s prime table for small requests (index = request).
const SMALL_BUCKETS: [u64; 14] = [1, 2, 2, 3, 5, 5, 7, 7, 11, 11, 11, 11, 13, 13];

/// The chain of bucket counts a growing set passes through with max load factor 1.
const GROWTH_CHAIN: [u64; 19] = [
    13, 29, 59, 127, 257, 541, 1109, 2357, 5087, 10273, 20753, 42043, 85229, 172933, 351061,
    712697, 1447153, 2938679, 5967347,
];

/// Insertion-ordered integer set that iterates exactly like EvoGym's `unordered_set<int>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnorderedSet {
    buckets: u64,
    threshold: u64,
    order: Vec<i64>,
}

impl Default for UnorderedSet {
    fn default() -> Self {
        Self::new()
    }
}

impl UnorderedSet {
    /// An empty set, as default-constructed (one bucket).
    pub fn new() -> Self {
        Self {
            buckets: 1,
            threshold: 0,
            order: Vec::new(),
        }
    }

    /// Current bucket count.
    pub fn bucket_count(&self) -> u64 {
        self.buckets
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// True when the set holds nothing.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// True if `key` is present.
    pub fn contains(&self, key: i64) -> bool {
        self.order.contains(&key)
    }

    /// The elements in iteration order (begin to end).
    pub fn iter(&self) -> impl Iterator<Item = i64> + '_ {
        self.order.iter().copied()
    }

    /// The elements in iteration order, as a slice.
    pub fn as_slice(&self) -> &[i64] {
        &self.order
    }

    /// Inserts `key` (a no-op when present), growing the table as libstdc++ does.
    pub fn insert(&mut self, key: i64) {
        if self.contains(key) {
            return;
        }
        let n = self.order.len() as u64;
        if n + 1 > self.threshold {
            let wanted = (n + 1).max(if self.threshold == 0 { 11 } else { 0 });
            if wanted >= self.buckets {
                let new_buckets = next_bucket_count((wanted + 1).max(2 * self.buckets));
                let mut rehashed = Vec::with_capacity(self.order.len() + 1);
                for &element in &self.order {
                    place(&mut rehashed, element, new_buckets);
                }
                self.order = rehashed;
                self.buckets = new_buckets;
                self.threshold = new_buckets;
            } else {
                self.threshold = self.buckets;
            }
        }
        place(&mut self.order, key, self.buckets);
    }

    /// Removes `key`; returns whether it was present. A set never shrinks its table.
    pub fn erase(&mut self, key: i64) -> bool {
        match self.order.iter().position(|&x| x == key) {
            Some(i) => {
                self.order.remove(i);
                true
            }
            None => false,
        }
    }
}

fn bucket_of(key: i64, buckets: u64) -> u64 {
    (key as u64) % buckets
}

/// Puts `key` at the head of its bucket's run, or at the front when its bucket is empty.
fn place(order: &mut Vec<i64>, key: i64, buckets: u64) {
    let bucket = bucket_of(key, buckets);
    match order.iter().position(|&x| bucket_of(x, buckets) == bucket) {
        Some(i) => order.insert(i, key),
        None => order.insert(0, key),
    }
}

/// Smallest bucket count of libstdc++'s table that is at least `request`.
fn next_bucket_count(request: u64) -> u64 {
    if request < SMALL_BUCKETS.len() as u64 {
        return SMALL_BUCKETS[request as usize];
    }
    // Requests beyond the small table only ever come from the growth rule, which always
    // asks for twice the previous chain entry plus at most one; the chain lists the answers.
    GROWTH_CHAIN
        .iter()
        .copied()
        .find(|&b| b >= request)
        .unwrap_or_else(|| large_prime_at_least(request))
}

/// Fallback for sets beyond six million elements: the next prime (libstdc++'s table is
/// denser than the chain there, but EvoGym objects never come close).
fn large_prime_at_least(request: u64) -> u64 {
    let mut candidate = request | 1;
    loop {
        if (3..)
            .step_by(2)
            .take_while(|d| d * d <= candidate)
            .all(|d| !candidate.is_multiple_of(d))
        {
            return candidate;
        }
        candidate += 2;
    }
}
