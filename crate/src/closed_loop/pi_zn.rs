//! The Ziegler–Nichols PI ([`crate::control::pi_zn`], paper 5) as a configured run: its
//! relay-free ultimate-gain search refuses a run whose trials would exceed the work budget.

use crate::config::RunConfig;

/// 100 s trials at sim.dt = 1 µs would take hours: an error naming the field, at once.
#[test]
fn a_search_over_its_work_budget_is_an_error_naming_test_time() {
    let e = RunConfig::new("scara", "pi-zn", "step")
        .with("sim.dt", "1e-6")
        .build()
        .err()
        .expect("over the budget");
    assert_eq!(e.field, "controller.test_time", "{e}");
    // The default experiment is far inside it.
    assert!(RunConfig::new("scara", "pi-zn", "step").build().is_ok());
}
