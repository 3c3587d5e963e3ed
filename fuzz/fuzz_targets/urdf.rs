//! Any bytes as URDF: the importer must return a robot or an error naming the element, never
//! panic; a robot it returns (of at most 12 joints) must export and import again, and strict mode must refuse exactly
//! the documents that load with warnings.
#![no_main]

use codegen::model::{LoadOptions, Purpose, Robot, to_urdf};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for tip in [None, Some("tool0")] {
        let strict = Robot::from_urdf_str_with(text, tip, &LoadOptions { strict: true });
        if let Ok(loaded) = Robot::from_urdf_str(text, tip) {
            assert_eq!(strict.is_ok(), loaded.warnings.is_empty(), "strict and lenient disagree");
            // A robot too large to use may export beyond the input limits: round trips are for
            // the robots the toolkit takes.
            if loaded.robot.check_size(Purpose::Numeric).is_err() {
                continue;
            }
            let again = to_urdf(&loaded.robot);
            // What we write, we read.
            assert!(Robot::from_urdf_str(&again, None).is_ok(), "export of an imported URDF does not import:\n{again}");
        } else {
            assert!(strict.is_err(), "strict accepts what lenient refuses");
        }
    }
});
