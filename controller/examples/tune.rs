use controller::scenario::{force, motion, robustness, RunOptions};
fn main() {
    let o = RunOptions::default();
    let m = motion::run(&motion::MotionScenario::default(), &o).unwrap();
    println!("motion max {:.4e} rms {:.4e} rot {:.3e} peak {:?} sat {} faults {} finite {}", m.max_error, m.rms_error, m.max_orientation_error, m.peak_torque, m.saturated_cycles, m.fault_cycles, m.is_finite());
    println!("{}", m.timing);
    let r = robustness::run(&o).unwrap();
    println!("{r}");
    let f = force::run(&force::ForceScenario::default(), &o).unwrap();
    println!("impact {:?} nerr {:.3e} peak {:.3} transient {:?} max after {:.3} settle {:?} sse {:.4} pen {:.3e} maxpen {:.3e} drift {:.3e} sat {} faults {}", f.impact, f.normal_error, f.peak_force, f.transient_end, f.max_force_after_transient, f.settle_time, f.steady_state_error, f.steady_state_penetration, f.max_penetration, f.tangential_drift, f.saturated_cycles, f.fault_cycles);
    println!("{}", f.timing);
    f.log.write_csv(std::path::Path::new("/tmp/js/force.csv")).unwrap();
    m.log.write_csv(std::path::Path::new("/tmp/js/motion.csv")).unwrap();
}
