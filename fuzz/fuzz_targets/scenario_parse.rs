//! Scenario parsing and validation on arbitrary bytes: never a panic; a scenario that is
//! accepted is valid and survives a round trip through our own writer.
#![no_main]

use libfuzzer_sys::fuzz_target;
use world::Scenario;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = Scenario::from_json(&text) {
        assert!(s.validate().is_ok());
        let again = Scenario::from_json(&s.to_json_pretty()).expect("our own output reads back");
        assert_eq!(again, s);
    }
});
