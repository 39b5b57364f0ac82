//! The `*_into` entry points of the reference allocate nothing after `Oracle::new`: counted
//! by a global allocator wrapper in this test binary.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::DMatrix;
use sdem_num::fixtures::{random_coupled_tree, random_tree_with_loops, SplitMix64};
use sdem_num::{Alignment, Oracle, PARAMETERS_PER_BODY};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn calls_into_buffers_do_not_allocate() {
    for mut robot in [random_tree_with_loops(3, 8), random_coupled_tree(4, 8)] {
        if robot.loops.is_empty() {
            robot.loops = random_tree_with_loops(4, 8).loops;
        }
        let mut oracle = Oracle::new(&robot).unwrap();
        let n = oracle.dof();
        let mut rng = SplitMix64::new(1);
        let q = rng.vector(n, -1.0, 1.0);
        let qd = rng.vector(n, -1.0, 1.0);
        let qdd = rng.vector(n, -1.0, 1.0);
        let frame = robot.frames[2].name.clone();
        let m_eq = oracle.loop_equations();
        let mut tau = vec![0.0; n];
        let mut m = DMatrix::zeros(n, n);
        let mut j = DMatrix::zeros(6, n);
        let mut phi = vec![0.0; m_eq];
        let mut phi_q = DMatrix::zeros(m_eq, n);
        let mut gamma = vec![0.0; m_eq];
        let mut y = DMatrix::zeros(n, PARAMETERS_PER_BODY * robot.joints.len());
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        for _ in 0..10 {
            oracle
                .inverse_dynamics_into(&q, &qd, &qdd, &mut tau)
                .unwrap();
            oracle.mass_matrix_into(&q, &mut m).unwrap();
            oracle
                .frame_jacobian_into(&q, &frame, Alignment::World, &mut j)
                .unwrap();
            oracle
                .frame_jacobian_into(&q, &frame, Alignment::Body, &mut j)
                .unwrap();
            oracle.loop_residual_into(&q, &mut phi).unwrap();
            oracle.loop_jacobian_into(&q, &mut phi_q).unwrap();
            oracle.loop_gamma_into(&q, &qd, &mut gamma).unwrap();
            oracle.regressor_into(&q, &qd, &qdd, &mut y).unwrap();
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(
            after - before,
            0,
            "{}: allocations during calls",
            robot.name
        );
        assert!(m.cholesky().is_some());
    }
}
