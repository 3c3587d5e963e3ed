//! Any bytes as a joint log, read for 1, 2 and 6 joints: reading must return a log or an
//! error, never panic, hang or allocate without bound; a log that reads must write and read
//! back to the same values, and preparing it (filter, derivatives, trim) must return samples
//! or an error.
#![no_main]

use js10_identify::filter::prepare;
use js10_identify::log::{DEFAULT_RATE_TOLERANCE, JointLog};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for dof in [1, 2, 6] {
        if let Ok(log) = JointLog::from_bytes(data, dof) {
            exercise(&log);
        }
    }
});

/// What a log that was read must survive.
pub fn exercise(log: &JointLog) {
    let mut written = Vec::new();
    if let Err(e) = log.write_csv(&mut written) {
        panic!("a log that was read does not write: {e}");
    }
    match JointLog::from_bytes(&written, log.dof()) {
        Ok(again) => {
            assert_eq!((again.t(), again.q(), again.tau()), (log.t(), log.q(), log.tau()));
            assert_eq!((again.qd(), again.qdd()), (log.qd(), log.qdd()));
        }
        Err(e) => panic!("a written log does not read back: {e}"),
    }
    if let Ok(period) = log.sample_period(DEFAULT_RATE_TOLERANCE) {
        // A fifth of the Nyquist frequency: a short edge, so short logs get filtered too.
        let _ = prepare(log, 0.1 / period);
    }
}
