//! The hot path allocates nothing: after a warm-up, N communication steps of every FMU through
//! the C ABI (set inputs, doStep, get outputs, Integer and Boolean gets/sets) make no heap
//! allocation. A counting `#[global_allocator]` counts the allocations of the test's own
//! thread while a measurement is on (other threads of the test harness are not counted).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use fmi2_slave::model::{Causality, VarInfo, VarType};
use quadrotor_fmu::generated::{
    quadrotor_closed_loop as cl, quadrotor_plant as qp, reference_trajectory as rt, smc_bp_controller as sc,
};

#[path = "../benches/support/capi.rs"]
mod capi;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

#[inline]
fn note() {
    // `const` thread-locals without destructors: no allocation, no registration.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: forwards every call unchanged to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations_in(f: impl FnOnce()) -> u64 {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|on| on.set(true));
    f();
    COUNTING.with(|on| on.set(false));
    COUNT.with(|c| c.get())
}

const WARM_UP: u64 = 20;
const N: u64 = 2_000;

fn vrs(vars: &[VarInfo], causality: Causality, ty: VarType) -> Vec<u32> {
    vars.iter().filter(|v| v.causality == causality && v.ty == ty).map(|v| v.vr).collect()
}

/// One communication step of a host: set the inputs, doStep, read every output (Real and
/// Integer), touch the Boolean functions (no Boolean variables: empty calls).
struct Loop {
    fmu: capi::Instance,
    inputs: Vec<u32>,
    input_values: Vec<f64>,
    real_out: Vec<u32>,
    int_out: Vec<u32>,
    h: f64,
    k: u64,
    reals: Vec<f64>,
    ints: Vec<i32>,
}

impl Loop {
    fn new(guid: &str, name: &str, vars: &[VarInfo], input_values: Vec<f64>, h: f64) -> Loop {
        let mut fmu = capi::Instance::new(guid, name);
        fmu.initialize();
        let inputs = vrs(vars, Causality::Input, VarType::Real);
        assert_eq!(inputs.len(), input_values.len());
        let real_out = vrs(vars, Causality::Output, VarType::Real);
        let mut int_out = vrs(vars, Causality::Output, VarType::Integer);
        int_out.extend(vrs(vars, Causality::Parameter, VarType::Integer)); // Integer/Enumeration parameters
        let (nr, ni) = (real_out.len(), int_out.len());
        Loop { fmu, inputs, input_values, real_out, int_out, h, k: 0, reals: vec![0.0; nr], ints: vec![0; ni] }
    }

    fn step(&mut self) {
        let f = &mut self.fmu;
        f.set_real(&self.inputs, &self.input_values);
        f.get_real(&self.real_out, &mut self.reals);
        f.get_integer(&self.int_out, &mut self.ints);
        f.get_boolean(&[], &mut []);
        f.set_boolean(&[], &[]);
        f.set_integer(&[], &[]);
        f.do_step_at(self.k as f64 * self.h, self.h);
        self.k += 1;
        // Once more after the step: the lazily computed outputs at the new time.
        f.get_real(&self.real_out, &mut self.reals);
    }

    fn assert_no_allocation(mut self, what: &str) {
        for _ in 0..WARM_UP {
            self.step();
        }
        let n = allocations_in(|| {
            for _ in 0..N {
                self.step();
            }
        });
        assert_eq!(n, 0, "{what}: {n} heap allocations in {N} communication steps after warm-up");
        assert!(self.reals.iter().all(|v| v.is_finite()), "{what}: outputs {:?}", self.reals);
    }
}

#[test]
fn the_counter_counts() {
    let n = allocations_in(|| drop(std::hint::black_box(vec![1u8; 16])));
    assert_eq!(n, 1);
}

#[test]
fn plant_steps_allocate_nothing() {
    // U1..U4, then the rotor speed commands w1..w4 and the wind (unused with the defaults).
    let mut u = vec![1.1 * 9.8, 0.0, 0.0, 0.0];
    u.extend([0.0; 7]);
    Loop::new(qp::GUID, "plant", &qp::VARIABLES, u, 1e-3).assert_no_allocation("QuadrotorPlant");
}

#[test]
fn controller_steps_allocate_nothing() {
    // Hovering 1 m below a reference at rest at z = 1 m (all other inputs 0).
    // Every Real input: the 12 states, the 18 references and the body rates p, q, r.
    let mut inputs = vec![0.0; sc::VARIABLES.iter().filter(|v| v.causality == Causality::Input).count()];
    let z_d = sc::VARIABLES.iter().filter(|v| v.causality == Causality::Input).position(|v| v.name == "z_d").unwrap();
    inputs[z_d] = 1.0;
    Loop::new(sc::GUID, "controller", &sc::VARIABLES, inputs, 1e-3).assert_no_allocation("SmcBpController");
}

#[test]
fn trajectory_steps_allocate_nothing() {
    Loop::new(rt::GUID, "trajectory", &rt::VARIABLES, vec![], 1e-3).assert_no_allocation("ReferenceTrajectory");
}

#[test]
fn closed_loop_steps_allocate_nothing() {
    // The inputs: the host wind wind_x, wind_y, wind_z.
    Loop::new(cl::GUID, "closed_loop", &cl::VARIABLES, vec![0.5, -0.2, 0.0], 1e-2)
        .assert_no_allocation("QuadrotorClosedLoop");
}

#[test]
fn empty_boolean_calls_allocate_nothing() {
    // No model declares a Boolean, so only empty calls can succeed; the shims convert through a
    // stack buffer (up to 64 values) rather than a Vec.
    let mut fmu = capi::Instance::new(qp::GUID, "plant_bool");
    fmu.initialize();
    let n = allocations_in(|| {
        for _ in 0..100 {
            fmu.get_boolean(&[], &mut []);
            fmu.set_boolean(&[], &[]);
        }
    });
    assert_eq!(n, 0);
}
