//! Fuzz every generated decoder: the input as a whole message, and behind the
//! type's correct fingerprint (so mutations reach the fields). Decoding must not
//! panic, and whatever decodes must re-encode to a message that decodes and
//! encodes to the same bytes.
#![no_main]

use lcmtypes::Message;
use libfuzzer_sys::fuzz_target;

fn check<T: Message>(data: &[u8]) {
    let mut with_fingerprint = T::FINGERPRINT.to_be_bytes().to_vec();
    with_fingerprint.extend_from_slice(data);
    for buf in [data, &with_fingerprint[..]] {
        if let Ok(m) = T::decode(buf) {
            let again = m.encode();
            let m2 = T::decode(&again).unwrap_or_else(|e| panic!("re-decoding a decoded {}: {e}", T::NAME));
            assert_eq!(m2.encode(), again, "{} re-encodes differently", T::NAME);
        }
    }
}

fuzz_target!(|data: &[u8]| {
    macro_rules! each {
        ($t:ty) => {
            check::<$t>(data);
        };
    }
    lcmtypes::for_each_chairlift_type!(each);
    lcmtypes::for_each_chairlift_fixture_type!(each);
});
