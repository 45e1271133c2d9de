//! Numerical stability on stiff and extreme cases (bench/src/stability.rs lists them with their
//! mitigations): every case in every mode has no NaN or Inf anywhere in the float target,
//! covers what the reference covers, and agrees with the f64 reference within
//! `stability::BOUND` (1/1024: the agreement bound of reference_agreement.rs, since a
//! stable formulation loses nothing measurable here). Far-from-origin cases also match the
//! same scene at the origin within that bound.

mod common;

// The stability cases are the benchmark's (`bench --stability` reports them); the test runs
// the same module.
use vkshade_bench::stability;

#[test]
fn stiff_and_extreme_cases_are_finite_and_agree_with_the_reference() {
    let ctx = common::context();
    let mut failures = Vec::new();
    let cases = stability::cases();
    assert!(cases.len() >= 40, "{} cases", cases.len());
    for case in &cases {
        let outcomes = stability::run(&ctx, case).unwrap_or_else(|e| panic!("{}: {e}", case.name));
        for o in &outcomes {
            eprintln!(
                "{:>58} {:>8}: {:>5} px, max error {:.1e}, non-finite {}, twin {:?}",
                case.name,
                o.mode.name(),
                o.compared,
                o.max_error,
                o.non_finite,
                o.twin_difference
            );
            if !o.passes(stability::BOUND) {
                failures.push(format!("{} / {}: {o:?}", case.name, o.mode.name()));
            }
        }
        // A case must look at something. Images under 8 pixels on a side are the exception:
        // there the ±0.5-pixel interior test rejects every pixel of some modes.
        if case.scene.width.min(case.scene.height) >= 8 {
            assert!(
                outcomes.iter().all(|o| o.compared > 0),
                "{}: no pixel compared",
                case.name
            );
        }
    }
    common::assert_validation_clean(&ctx);
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
