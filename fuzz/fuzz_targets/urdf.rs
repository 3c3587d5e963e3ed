//! Any bytes as URDF: the importer must return a robot or an error naming the element, never
//! panic; a robot it returns must export and import again.
#![no_main]

use codegen::model::{Robot, to_urdf};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for tip in [None, Some("tool0")] {
        if let Ok(loaded) = Robot::from_urdf_str(text, tip) {
            let again = to_urdf(&loaded.robot);
            // What we write, we read.
            assert!(Robot::from_urdf_str(&again, None).is_ok(), "export of an imported URDF does not import:\n{again}");
        }
    }
});
