//! `UnifiedController::step` must not touch the heap: a counting global allocator sees every
//! allocation the test's own thread makes while it is watching (the test harness allocates on
//! other threads now and then, e.g. for its timers, which is not the controller's doing).

use controller::{Config, ForceGains, Measurement, RobotDynamics, Selection, Setpoint, UnifiedController};
use nalgebra::{SVector, Vector3, Vector6};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

// The JS-10 from the dev-dependency, so that the test does not need the `js10` feature.
controller::generated_robot!(struct Js10 for js10_dynamics);

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Set on the thread under test while it is watched (a const initializer: no allocation).
    static WATCHED: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if WATCHED.try_with(Cell::get).unwrap_or(false) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_does_not_allocate() {
    let mut config = Config::new(1e-3);
    config.force = ForceGains::uniform(0.1, 1.0, 150.0, 5.0);
    config.torque_limits = SVector::repeat(50.0);
    let mut controller = UnifiedController::new(Js10::default(), config).unwrap();
    let q = SVector::<f64, 6>::from([0.0f64, -100.0, -150.0, 0.0, 70.0, 0.0].map(f64::to_radians));
    let qd = SVector::<f64, 6>::from([0.3, -0.2, 0.5, -0.1, 0.4, -0.6]);
    let state = Js10::default().cycle(&q, &qd);
    let mut setpoint = Setpoint::hold(state.position + Vector3::new(0.01, 0.0, 0.0), state.rotation);
    setpoint.wrench = Vector6::new(5.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let measurement = Measurement::new(q, qd, Vector6::new(4.0, 0.1, 0.0, 0.0, 0.0, 0.0));
    let singular = Measurement { q: SVector::zeros(), ..measurement };
    let blind = Measurement { q: SVector::repeat(f64::NAN), ..measurement };
    let selection = Selection::force_along(&Vector3::new(-1.0, 0.2, 0.0)).unwrap();

    let before = ALLOCATIONS.load(Ordering::SeqCst);
    WATCHED.with(|w| w.set(true));
    let mut torque = 0.0;
    for k in 0..1000 {
        if k == 500 {
            controller.set_selection(selection);
        }
        for m in [&measurement, &singular, &blind] {
            torque += controller.step(&setpoint, m).torque[1];
        }
    }
    WATCHED.with(|w| w.set(false));
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(torque.is_finite());
    assert_eq!(after - before, 0, "step() allocated {} times", after - before);
}
