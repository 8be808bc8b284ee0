//! The `unordered_set<int>` iteration-order model (docs/physics.md §2.4.5) against the real
//! container.

use spikewalk_physics::world::uset::UnorderedSet;

#[test]
fn set_model_reproduces_every_measured_libstdcxx_sequence() {
    let cases = crate::support::read_json(&crate::support::reference("unordered_set_cases.json"));
    let cases = cases["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 50);
    for (c, case) in cases.iter().enumerate() {
        let what = format!("case {c} ({})", case["description"].as_str().unwrap_or(""));
        let ops = case["ops"].as_array().unwrap();
        let buckets = case["bucket_count_after_each_op"].as_array().unwrap();
        let checkpoints = case["checkpoints"].as_array().unwrap();
        let mut set = UnorderedSet::new();
        let mut next_checkpoint = checkpoints.iter().peekable();
        for (i, op) in ops.iter().enumerate() {
            let key = op[1].as_i64().unwrap();
            match op[0].as_str().unwrap() {
                "i" => set.insert(key),
                "e" => {
                    set.erase(key);
                }
                other => panic!("{what}: unknown op {other}"),
            }
            assert_eq!(
                set.bucket_count(),
                buckets[i].as_u64().unwrap(),
                "{what}: bucket count after op {i}"
            );
            if let Some(cp) =
                next_checkpoint.next_if(|cp| cp["after_ops"].as_u64() == Some(i as u64 + 1))
            {
                let order: Vec<i64> = cp["order"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_i64().unwrap())
                    .collect();
                assert_eq!(
                    set.as_slice(),
                    order.as_slice(),
                    "{what}: order after op {i}"
                );
            }
        }
        assert!(
            next_checkpoint.next().is_none(),
            "{what}: all checkpoints seen"
        );
        let order: Vec<i64> = case["final_order"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_i64().unwrap())
            .collect();
        assert_eq!(set.as_slice(), order.as_slice(), "{what}: final order");
        assert_eq!(
            set.bucket_count(),
            case["final_bucket_count"].as_u64().unwrap(),
            "{what}: final bucket count"
        );
    }
}
