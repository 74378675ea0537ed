//! Comparing against golden files with a stated numeric tolerance.
//!
//! The synthesis runs on tract, whose kernels follow the CPU (AVX-512, FMA,
//! AVX or generic), so the last bits of every number the networks produce
//! differ from one machine to another. A golden comparison therefore never
//! compares floats exactly: numbers match within a tolerance, everything
//! else (keys, strings, array lengths, integers' presence) exactly.

use serde_json::Value;

/// Numbers in golden JSON (glTF `extras`, accessor bounds, session files)
/// match within this, in the value's own unit (metres, radians, seconds,
/// pad units): tight enough that a real change shows, loose enough for
/// another CPU's kernels (measured: a few 1e-6 between kernel families).
pub const JSON_TOLERANCE: f64 = 1e-5;

/// Where `now` differs from `want` beyond `tol` (empty when they match):
/// numbers compared as `|a - b| <= tol`, objects key by key, arrays
/// element by element, everything else exactly. Each entry names its JSON
/// path (`animations[0].extras.travel_m[0]`).
pub fn json_differences(now: &Value, want: &Value, tol: f64) -> Vec<String> {
    let mut out = Vec::new();
    walk(now, want, tol, &mut String::new(), &mut out);
    out
}

/// Panics with every difference listed when `now` and `want` differ beyond
/// `tol` ([`json_differences`]); `what` names the file in the message.
pub fn assert_json_close(now: &Value, want: &Value, tol: f64, what: &str) {
    let d = json_differences(now, want, tol);
    assert!(
        d.is_empty(),
        "{what}: {} difference(s) beyond {tol:e} from the golden file (UPDATE_GOLDEN=1 rewrites it, say why in the commit):\n  {}",
        d.len(),
        d.iter().take(20).cloned().collect::<Vec<_>>().join("\n  ")
    );
}

fn walk(now: &Value, want: &Value, tol: f64, path: &mut String, out: &mut Vec<String>) {
    let here = |p: &String| {
        if p.is_empty() {
            "(root)".to_string()
        } else {
            p.clone()
        }
    };
    match (now, want) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (
                a.as_f64().unwrap_or(f64::NAN),
                b.as_f64().unwrap_or(f64::NAN),
            );
            // A NaN on either side is a difference.
            let close = (a - b).abs() <= tol;
            if !close || a.is_nan() || b.is_nan() {
                out.push(format!("{}: {a} vs golden {b}", here(path)));
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            for key in a.keys().filter(|k| !b.contains_key(*k)) {
                out.push(format!("{}.{key}: not in the golden file", here(path)));
            }
            for key in b.keys().filter(|k| !a.contains_key(*k)) {
                out.push(format!("{}.{key}: missing", here(path)));
            }
            for (key, va) in a {
                if let Some(vb) = b.get(key) {
                    let len = path.len();
                    if !path.is_empty() {
                        path.push('.');
                    }
                    path.push_str(key);
                    walk(va, vb, tol, path, out);
                    path.truncate(len);
                }
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                out.push(format!(
                    "{}: {} elements vs golden {}",
                    here(path),
                    a.len(),
                    b.len()
                ));
                return;
            }
            for (i, (va, vb)) in a.iter().zip(b).enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                walk(va, vb, tol, path, out);
                path.truncate(len);
            }
        }
        (a, b) if a == b => {}
        (a, b) => out.push(format!("{}: {a} vs golden {b}", here(path))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn numbers_match_within_the_tolerance_only() {
        let want = json!({"travel_m": [0.0049046, 0.0, 1.41216], "turn_rad": 0.0049147, "n": 3});
        let near = json!({"travel_m": [0.0049032, 0.0, 1.41216], "turn_rad": 0.0049117, "n": 3});
        assert!(json_differences(&near, &want, 1e-5).is_empty());
        let far = json!({"travel_m": [0.0049032, 0.0, 1.41316], "turn_rad": 0.0049117, "n": 3});
        let d = json_differences(&far, &want, 1e-5);
        assert_eq!(d.len(), 1, "{d:?}");
        assert!(d[0].starts_with("travel_m[2]"), "{d:?}");
    }

    #[test]
    fn structure_and_strings_compare_exactly() {
        let want = json!({"name": "walk_loop", "keys": [1, 2]});
        assert!(!json_differences(&json!({"name": "walk", "keys": [1, 2]}), &want, 1.0).is_empty());
        assert!(
            !json_differences(&json!({"name": "walk_loop", "keys": [1]}), &want, 1.0).is_empty()
        );
        assert!(!json_differences(&json!({"name": "walk_loop"}), &want, 1.0).is_empty());
        assert!(
            !json_differences(
                &json!({"name": "walk_loop", "keys": [1, 2], "x": 1}),
                &want,
                1.0
            )
            .is_empty()
        );
        assert!(!json_differences(&json!({"name": null, "keys": [1, 2]}), &want, 1.0).is_empty());
    }
}
