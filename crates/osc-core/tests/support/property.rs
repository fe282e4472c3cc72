//! A property-test driver that reports the worst error observed over a run.

use std::cell::RefCell;

use proptest::strategy::Strategy;
use proptest::test_runner::{Config, TestCaseError, TestRunner};

/// Named error ratios observed in one case.
pub type Errors = Vec<(&'static str, f64)>;

/// What one case of [`run_property`] returns: a single error ratio (`f64`) or several named
/// ones ([`Errors`]).
pub trait ObservedErrors {
    /// The ratios with their labels; a single ratio has the empty label.
    fn into_errors(self) -> Errors;
}

impl ObservedErrors for f64 {
    fn into_errors(self) -> Errors {
        vec![("", self)]
    }
}

impl ObservedErrors for Errors {
    fn into_errors(self) -> Errors {
        self
    }
}

/// Runs `test` on `cases` values of `strategy` (no failure persistence); `test` returns the
/// error ratios it observed (error / tolerance scale), each reported on stderr as the worst
/// over the run. Panics with the failing case if a case fails.
pub fn run_property<S: Strategy, E: ObservedErrors>(
    name: &str,
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<E, TestCaseError>,
) {
    let worst: RefCell<Errors> = RefCell::new(Vec::new());
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let result = runner.run(&strategy, |value| {
        let errors = test(value)?.into_errors();
        let mut worst = worst.borrow_mut();
        for (label, e) in errors {
            match worst.iter_mut().find(|(l, _)| *l == label) {
                Some((_, w)) => *w = w.max(e),
                None => worst.push((label, e)),
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    for (label, e) in worst.borrow().iter() {
        if label.is_empty() {
            eprintln!("{name}: worst relative error {e:.3e}");
        } else {
            eprintln!("{name} [{label}]: worst relative error {e:.3e}");
        }
    }
}

/// `Ok(())` when `ok`, else a failed case with `message()`.
pub fn ensure(ok: bool, message: impl FnOnce() -> String) -> Result<(), TestCaseError> {
    if ok {
        Ok(())
    } else {
        Err(TestCaseError::fail(message()))
    }
}
