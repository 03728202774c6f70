//! Byte edits the fuzz tests apply to a valid input.

/// `base` with each edit `(at, op, value)` applied in turn at `at` (modulo the length): `op`
/// modulo 4 replaces, inserts or removes a byte, or truncates there.
pub fn mutate(base: &[u8], edits: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut bytes = base.to_vec();
    for &(at, op, value) in edits {
        if bytes.is_empty() {
            bytes.push(value);
            continue;
        }
        let at = at % bytes.len();
        match op % 4 {
            0 => bytes[at] = value,
            1 => bytes.insert(at, value),
            2 => {
                bytes.remove(at);
            }
            _ => bytes.truncate(at),
        }
    }
    bytes
}
