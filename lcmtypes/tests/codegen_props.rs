//! Property tests of the generated code, for every type (chairlift and the
//! codegen fixture): round trip, strict prefixes fail, mutated buffers decode to
//! an error or to a valid message, never a panic.

use lcmtypes::fill::Fill;
use lcmtypes::Message;
use proptest::prelude::*;

/// Re-encoding a decoded message reproduces its bytes (compares bytes, so NaN
/// payloads from mutated buffers are fine).
fn check_valid<T: Message>(m: &T) -> Result<(), TestCaseError> {
    let b = m.encode();
    let again = T::decode(&b).map_err(|e| TestCaseError::fail(format!("re-decode of a decoded message failed: {e}")))?;
    prop_assert_eq!(again.encode(), b);
    Ok(())
}

fn round_trip<T: Message + Fill + PartialEq + std::fmt::Debug>(seed: u64) -> Result<(), TestCaseError> {
    let m = T::filled(seed);
    let b = m.encode();
    prop_assert_eq!(&b[..8], &T::FINGERPRINT.to_be_bytes()[..]);
    let d = T::decode(&b).map_err(|e| TestCaseError::fail(format!("{}: {e}", T::NAME)))?;
    prop_assert_eq!(d, m);
    Ok(())
}

fn prefixes_fail<T: Message + Fill>(seed: u64, cut: prop::sample::Index) -> Result<(), TestCaseError> {
    let b = T::filled(seed).encode();
    let n = cut.index(b.len());
    let e = T::decode(&b[..n]);
    prop_assert!(e.is_err(), "{}: a {n}-byte prefix of a {}-byte message decoded", T::NAME, b.len());
    Ok(())
}

fn mutations_are_safe<T: Message + Fill>(
    seed: u64,
    edits: Vec<(prop::sample::Index, u8)>,
    cut: Option<prop::sample::Index>,
    extra: Vec<u8>,
) -> Result<(), TestCaseError> {
    let mut b = T::filled(seed).encode();
    for (at, v) in edits {
        // Keep the fingerprint most of the time, so mutations reach the fields.
        let i = 8 + at.index(b.len().saturating_sub(8).max(1));
        if i < b.len() {
            b[i] = v;
        }
    }
    if let Some(c) = cut {
        b.truncate(c.index(b.len() + 1));
    }
    b.extend_from_slice(&extra);
    match T::decode(&b) {
        Ok(m) => check_valid(&m),
        Err(e) => {
            prop_assert_eq!(e.type_name, T::NAME);
            prop_assert!(!e.field.is_empty());
            Ok(())
        }
    }
}

fn wrong_fingerprint_is_named<T: Message + Fill>(seed: u64, bit: u8) -> Result<(), TestCaseError> {
    let mut b = T::filled(seed).encode();
    b[(bit / 8) as usize % 8] ^= 1 << (bit % 8);
    let e = T::decode(&b).err().ok_or_else(|| TestCaseError::fail("decoded with a wrong fingerprint"))?;
    prop_assert_eq!(e.field.as_str(), "(fingerprint)");
    Ok(())
}

// All four properties for one type; failures name the type.
macro_rules! props_for {
    ($t:ty) => {{
        let mut runner = proptest::test_runner::TestRunner::new(proptest::test_runner::Config {
            cases: 64,
            failure_persistence: None,
            ..Default::default()
        });
        let name = <$t as Message>::NAME;
        runner.run(&any::<u64>(), |s| round_trip::<$t>(s)).unwrap_or_else(|e| panic!("{name} round trip: {e}"));
        runner
            .run(&(any::<u64>(), any::<prop::sample::Index>()), |(s, c)| prefixes_fail::<$t>(s, c))
            .unwrap_or_else(|e| panic!("{name} prefixes: {e}"));
        runner
            .run(
                &(
                    any::<u64>(),
                    prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..6),
                    prop::option::of(any::<prop::sample::Index>()),
                    prop::collection::vec(any::<u8>(), 0..3),
                ),
                |(s, e, c, x)| mutations_are_safe::<$t>(s, e, c, x),
            )
            .unwrap_or_else(|e| panic!("{name} mutations: {e}"));
        runner
            .run(&(any::<u64>(), 0u8..64), |(s, bit)| wrong_fingerprint_is_named::<$t>(s, bit))
            .unwrap_or_else(|e| panic!("{name} fingerprint: {e}"));
        COUNT.with(|c| c.set(c.get() + 1));
    }};
}

thread_local! {
    static COUNT: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

#[test]
fn properties_hold_for_every_chairlift_type() {
    COUNT.with(|c| c.set(0));
    lcmtypes::for_each_chairlift_type!(props_for);
    assert_eq!(COUNT.with(|c| c.get()), lcmtypes::chairlift::TYPES.len());
}

#[test]
fn properties_hold_for_every_fixture_type() {
    COUNT.with(|c| c.set(0));
    lcmtypes::for_each_chairlift_fixture_type!(props_for);
    assert_eq!(COUNT.with(|c| c.get()), lcmtypes::chairlift_fixture::TYPES.len());
}

/// Arbitrary bytes behind a correct fingerprint: never a panic, and what decodes
/// is a valid message.
#[test]
fn random_bodies_never_panic() {
    macro_rules! random_body {
        ($t:ty) => {{
            let mut runner = proptest::test_runner::TestRunner::new(proptest::test_runner::Config {
                cases: 256,
                failure_persistence: None,
                ..Default::default()
            });
            runner
                .run(&prop::collection::vec(any::<u8>(), 0..200), |body| {
                    let mut b = <$t as Message>::FINGERPRINT.to_be_bytes().to_vec();
                    b.extend_from_slice(&body);
                    if let Ok(m) = <$t as Message>::decode(&b) {
                        check_valid(&m)?;
                    }
                    Ok(())
                })
                .unwrap_or_else(|e| panic!("{}: {e}", <$t as Message>::NAME));
        }};
    }
    lcmtypes::for_each_chairlift_type!(random_body);
    lcmtypes::for_each_chairlift_fixture_type!(random_body);
}
