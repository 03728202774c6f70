//! Random and mutated bytes into the `dump custom` text reader: errors, never panics.

mod fuzz_support;

use fuzz_support::mutate;
use proptest::prelude::*;
use std::path::Path;
use wetdem::post::text::read_bytes;

const SAMPLE: &str = "ITEM: TIMESTEP\n500\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n-0.03 0.03\n-0.03 0.03\n-0.005 0.12\n\
ITEM: ATOMS id type x y z radius mass f_lb[1] v_inbin\n1 1 0.01 0.02 0.05 0.0015 3.5e-05 1e-10 0\n2 3 -0.01 0.0 0.02 0.0025 1.6e-04 3e-10 1\n";

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let _ = read_bytes(&bytes, Path::new("random.txt"));
    }

    #[test]
    fn mutated_dumps_never_panic(edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..8), copies in 1usize..3) {
        let base = SAMPLE.repeat(copies);
        let bytes = mutate(base.as_bytes(), &edits);
        if let Err(e) = read_bytes(&bytes, Path::new("mutated.txt")) {
            prop_assert!(e.to_string().starts_with("mutated.txt"));
        }
    }

    #[test]
    fn mutated_gzip_never_panics(edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..4)) {
        use std::io::Write;
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(SAMPLE.as_bytes()).unwrap();
        let bytes = mutate(&enc.finish().unwrap(), &edits);
        let _ = read_bytes(&bytes, Path::new("mutated.txt.gz"));
    }
}

#[test]
fn the_sample_itself_reads() {
    let s = read_bytes(SAMPLE.as_bytes(), Path::new("s.txt")).unwrap();
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].step, 500);
    assert_eq!(s[0].particles.column("f_lb[1]").unwrap(), &[1e-10, 3e-10]);
    assert_eq!(s[0].particles.column("inbin").unwrap(), &[0.0, 1.0]);
}
